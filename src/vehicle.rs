//! The vehicle: its superconducting magnets (as filament loops in the body frame) and its
//! rigid-body properties.
//!
//! Magnet `s` (s = 0..l-1) is centred at `x_s = (s - (l-1)/2) τ_p` in the body frame, in the plane
//! `z = 0` of the body, and carries the magnetomotive force `I_s = (-1)^s I` when poles alternate
//! (report Eq. 12), else `I`. With several magnet rows (`magnets.rows_y_m`) the row is repeated
//! at each lateral position `y_r`. The body origin lies in the magnet plane and the pose is
//! its pose; rotations are about it. The centre of mass sits at `c` (`vehicle.center_of_mass_m`,
//! default the origin); the small-angle kinetic energy is `½ m |ṫ + θ̇ × c|² + ½ Σ J_a θ̇_a²`
//! with the principal moments `J` about the centre of mass (body axes are principal axes), see
//! [`Vehicle::mass_matrix`]; gravity is exact ([`crate::effects::gravity`]).

use crate::case::Case;
use crate::effects::propulsion::ThrustLaw;
use crate::effects::suspension::CarBody;
use crate::geometry::{Dof, RectLoop};
use nalgebra::Point3;

/// One magnet: its loop in the body frame and its signed magnetomotive force (A-turns).
#[derive(Clone, Copy, Debug)]
pub struct Magnet {
    /// The filament loop, body frame.
    pub body_loop: RectLoop,
    /// Signed magnetomotive force (ampere-turns).
    pub mmf: f64,
}

/// Magnets and mass properties.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The magnets, rear to front, row by row (rows in the order of `magnets.rows_y_m`).
    pub magnets: Vec<Magnet>,
    /// Mass (kg).
    pub mass: f64,
    /// Principal moments of inertia (Jx, Jy, Jz) (kg m^2), zero when not given.
    pub inertia: [f64; 3],
    /// Degrees of freedom that move: `X` first when the propulsion frees the surge
    /// (`propulsion.model` not `held`), then the case's `vehicle.free_dofs` in its order.
    pub free_dofs: Vec<Dof>,
    /// How the thrust is set ([`crate::effects::propulsion`]).
    pub thrust_law: ThrustLaw,
    /// Aerodynamic drag coefficient `½ ρ C_d A` (N s²/m²).
    pub aero_drag: f64,
    /// Added vertical viscous damping (N s/m).
    pub added_damping: f64,
    /// Gravitational acceleration (m/s^2).
    pub gravity: f64,
    /// Centre of mass in the body frame (m).
    pub center_of_mass: [f64; 3],
    /// A car body on a secondary suspension above this vehicle (the bogie), if any.
    pub body: Option<CarBody>,
    /// Lateral position of each bogie's origin in the vehicle frame (m): `[0]` for one bogie
    /// carrying every row; the rows' `y_r` with `suspension.bogies = "per_row"`. Every bogie
    /// has the mass, inertia and free dofs above.
    pub bogie_y: Vec<f64>,
    /// The bogie carrying each magnet (index into `bogie_y`), in the order of `magnets`.
    pub magnet_bogie: Vec<usize>,
}

impl Vehicle {
    /// The names of the free dofs, in order (`x`, `z`, `roll`, ...: [`Dof::name`]).
    pub fn free_dof_names(&self) -> Vec<String> {
        self.free_dofs
            .iter()
            .map(|d| d.name().to_string())
            .collect()
    }

    /// The names of the modes the stability routes report, one per coordinate: the free
    /// dofs' (`z`), with a car body `bogie.z`, `body.z`, with several bogies their mirror
    /// pairs' `bogie1+2.z`, `bogie1-2.z` ([`crate::effects::StateLayout::mode_name`]).
    pub fn mode_names(&self) -> Vec<String> {
        let body = self.body.as_ref().map_or(&[][..], |b| &b.free[..]);
        let layout = crate::effects::StateLayout::new(0, &self.free_dofs, 0)
            .with_body(body)
            .with_bogies(self.n_bogies());
        (0..layout.nf()).map(|a| layout.mode_name(a)).collect()
    }

    /// Build from a validated case.
    pub fn from_case(case: &Case) -> Vehicle {
        let m = &case.magnets;
        let l = m.count;
        let rows: &[f64] = if m.rows_y_m.is_empty() {
            &[0.0]
        } else {
            &m.rows_y_m
        };
        let per_row = case
            .suspension
            .as_ref()
            .is_some_and(|s| s.bogies == "per_row");
        let bogie_y = if per_row { rows.to_vec() } else { vec![0.0] };
        let magnet_bogie = (0..rows.len() * l)
            .map(|s| if per_row { s / l } else { 0 })
            .collect();
        let magnets = rows
            .iter()
            .flat_map(|&y| {
                (0..l).map(move |s| {
                    let x = (s as f64 - 0.5 * (l as f64 - 1.0)) * m.pole_pitch_m;
                    let sign = if m.alternating && s % 2 == 1 {
                        -1.0
                    } else {
                        1.0
                    };
                    Magnet {
                        body_loop: RectLoop::new(Point3::new(x, y, 0.0), m.length_m, m.width_m),
                        mmf: sign * m.mmf_a,
                    }
                })
            })
            .collect();
        let v = &case.vehicle;
        let thrust_law = ThrustLaw::from_spec(&case.propulsion, v.mass_kg);
        let surge = thrust_law.frees_surge().then_some(Dof::X);
        let free_dofs = surge
            .into_iter()
            .chain(v.free_dofs.iter().filter_map(|n| Dof::from_name(n)))
            .collect();
        Vehicle {
            magnets,
            mass: v.mass_kg,
            inertia: v.inertia_kg_m2.unwrap_or([0.0; 3]),
            free_dofs,
            thrust_law,
            aero_drag: case.propulsion.aero_drag_n_s2_m2,
            added_damping: v.added_damping_n_s_m,
            gravity: v.gravity_m_s2,
            center_of_mass: v.center_of_mass_m,
            body: case
                .suspension
                .as_ref()
                .map(|s| CarBody::from_spec(s, v.gravity_m_s2, &bogie_y)),
            bogie_y,
            magnet_bogie,
        }
    }

    /// The small-angle mass matrix of the pose coordinates `q = (x, y, z, θx, θy, θz)` of the
    /// body origin with the centre of mass at `c` (body frame): the kinetic energy is
    /// `½ m |ṫ + θ̇ × c|² + ½ Σ J_a θ̇_a²`, so
    /// `M = [[m I, -m [c]×], [m [c]×, J + m [c]×ᵀ [c]×]]` (`[c]× θ̇ = c × θ̇`). Diagonal with
    /// `c = 0` ([`Vehicle::generalised_mass`]).
    pub fn mass_matrix(&self) -> [[f64; 6]; 6] {
        let m = self.mass;
        let [cx, cy, cz] = self.center_of_mass;
        // [c]× (cross-product matrix).
        let cross = [[0.0, -cz, cy], [cz, 0.0, -cx], [-cy, cx, 0.0]];
        let mut out = [[0.0; 6]; 6];
        for i in 0..3 {
            out[i][i] = m;
            out[3 + i][3 + i] = self.inertia[i];
            for j in 0..3 {
                out[i][3 + j] = -m * cross[i][j];
                out[3 + j][i] = -m * cross[i][j];
                // m [c]×ᵀ [c]× = m (|c|² I - c cᵀ).
                let cc = if i == j {
                    cx * cx + cy * cy + cz * cz
                } else {
                    0.0
                };
                out[3 + i][3 + j] += m * (cc - self.center_of_mass[i] * self.center_of_mass[j]);
            }
        }
        out
    }

    /// True when the centre of mass is off the body origin.
    pub fn has_com_offset(&self) -> bool {
        self.center_of_mass != [0.0; 3]
    }

    /// Weight m g (N).
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }

    /// Weight the magnetic lift carries: every bogie's and the car body's (N); exactly
    /// [`Vehicle::weight`] without a car body.
    pub fn total_weight(&self) -> f64 {
        match &self.body {
            Some(b) => self.n_bogies() as f64 * self.weight() + b.weight(),
            None => self.weight(),
        }
    }

    /// Number of magnet-carrying bodies (1 unless `suspension.bogies = "per_row"`).
    pub fn n_bogies(&self) -> usize {
        self.bogie_y.len()
    }

    /// Bogie `g` alone in its own frame: its magnets moved by `-y_g` (origin at the bogie's),
    /// one bogie carrying them; the same vehicle when it is the only bogie.
    pub fn bogie(&self, g: usize) -> Vehicle {
        if self.n_bogies() == 1 {
            return self.clone();
        }
        let y = self.bogie_y[g];
        let mut v = self.clone();
        v.magnets = self
            .magnets
            .iter()
            .zip(&self.magnet_bogie)
            .filter(|(_, b)| **b == g)
            .map(|(m, _)| {
                let mut m = *m;
                m.body_loop.center.y -= y;
                m
            })
            .collect();
        v.magnet_bogie = vec![0; v.magnets.len()];
        v.bogie_y = vec![0.0];
        v.body = None;
        v
    }

    /// Generalised mass for a pose coordinate: m for translations, J for rotations.
    pub fn generalised_mass(&self, dof: Dof) -> f64 {
        match dof {
            Dof::X | Dof::Y | Dof::Z => self.mass,
            Dof::Roll => self.inertia[0],
            Dof::Pitch => self.inertia[1],
            Dof::Yaw => self.inertia[2],
        }
    }

    /// Half the length of the magnet row along x, from the body origin to the farthest magnet
    /// end (m).
    pub fn half_extent_x(&self) -> f64 {
        self.magnets
            .iter()
            .map(|m| m.body_loop.center.x.abs() + 0.5 * m.body_loop.length_x)
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offset_vehicle() -> Vehicle {
        let mut case = Case::default_case();
        case.vehicle.inertia_kg_m2 = Some([6760.0, 17000.0, 21760.0]);
        case.vehicle.center_of_mass_m = [0.12, -0.07, 0.45];
        Vehicle::from_case(&case)
    }

    /// The kinetic energy `½ q̇ᵀ M q̇` of a motion that leaves the centre of mass at rest
    /// (`ṫ = -θ̇ × c`) is the rotational energy `½ Σ J θ̇²` (to 1e-12 relative); of a pure
    /// translation, `½ m |ṫ|²`. With `c = 0`, `M` is the diagonal of generalised masses.
    #[test]
    fn mass_matrix_is_the_rigid_body_kinetic_energy() {
        let v = offset_vehicle();
        let m = v.mass_matrix();
        let w = [0.3, -0.2, 0.5];
        let c = v.center_of_mass;
        let wxc = [
            w[1] * c[2] - w[2] * c[1],
            w[2] * c[0] - w[0] * c[2],
            w[0] * c[1] - w[1] * c[0],
        ];
        let qd = [-wxc[0], -wxc[1], -wxc[2], w[0], w[1], w[2]];
        let ke = |qd: &[f64; 6]| -> f64 {
            (0..6)
                .flat_map(|a| (0..6).map(move |b| (a, b)))
                .map(|(a, b)| 0.5 * qd[a] * m[a][b] * qd[b])
                .sum()
        };
        let rot: f64 = (0..3).map(|i| 0.5 * v.inertia[i] * w[i] * w[i]).sum();
        assert!((ke(&qd) - rot).abs() < 1e-12 * rot);
        let tr = [0.4, 0.1, -0.2, 0.0, 0.0, 0.0];
        let want = 0.5 * v.mass * (0.16 + 0.01 + 0.04);
        assert!((ke(&tr) - want).abs() < 1e-12 * want);
        let plain = Vehicle::from_case(&Case::default_case());
        let mp = plain.mass_matrix();
        for (a, d) in Dof::ALL.iter().enumerate() {
            for (b, entry) in mp[a].iter().enumerate() {
                let want = if a == b {
                    plain.generalised_mass(*d)
                } else {
                    0.0
                };
                assert_eq!(*entry, want);
            }
        }
    }
}
