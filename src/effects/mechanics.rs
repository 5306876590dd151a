//! The vehicle's rigid-body mechanics over its free dofs: inertia, and the sum of the
//! mechanical effects (gravity, added damping, trim, aerodynamic drag, propulsion).
//!
//! ```text
//! M_ff q̈_f = Q_f(q, q̇, s) + (magnetic forces)     T = ½ q̇_fᵀ M_ff q̇_f
//! ṡ = r(q̇, s)                                      (controller states: the speed loop's integral)
//! K = ∂Q_f/∂q_f,  D = ∂Q_f/∂q̇_f,  H = ∂Q_f/∂s,  G = ∂r/∂q̇_f
//! ```
//! (the linearised `M δq'' = ... + K δq + D δq' + H δs`, `δs' = G δq'`).
//!
//! `M_ff` is the mass matrix of the free dofs ([`crate::vehicle::Vehicle::mass_matrix`]:
//! diagonal unless the centre of mass is off the body origin).
//!
//! With a car body ([`CarBody`], `[suspension]`) the coordinates are `[bogie's free dofs |
//! car body's free dofs]` (`n_f` counts both): `M = diag(M_ff, M_body)`, and `K`, `D` add the
//! suspension elements' `-Jᵀ k J`, `-Jᵀ c J` over both bodies
//! ([`crate::effects::suspension`]); the magnetic forces act on the bogie's coordinates only.
//! With one bogie per magnet row (`suspension.bogies = "per_row"`, [`Mechanics::bogies`])
//! the coordinates are every bogie's free dofs in turn, then the car body's: `M` is
//! block-diagonal, one `M_ff` per bogie, and each bogie takes the effects' `K`, `D`.

use super::aero::AeroDrag;
use super::damper::Damper;
use super::gravity::Gravity;
use super::propulsion::Propulsion;
use super::suspension::CarBody;
use super::trim::Trim;
use super::{MechanicalEffect, Pose6};
use crate::geometry::Dof;
use crate::vehicle::Vehicle;
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

/// Inertia and mechanical effects of the free dofs.
#[derive(Clone, Debug)]
pub struct Mechanics {
    /// Free pose coordinates, in state order.
    pub free: Vec<Dof>,
    /// Mass matrix of the free dofs (kg, kg m, kg m²).
    pub mass: Mat<f64>,
    /// Its inverse (NaN where singular).
    pub mass_inv: Mat<f64>,
    /// Gravity.
    pub gravity: Gravity,
    /// Added vertical damping.
    pub damper: Damper,
    /// Trim forces.
    pub trim: Trim,
    /// Aerodynamic drag of a free surge.
    pub aero: AeroDrag,
    /// Thrust of a free surge and its controller; its operating point (`base`, `speed`) is set
    /// by the route ([`Mechanics::set_operating_point`]).
    pub propulsion: Propulsion,
    /// The car body on its secondary suspension, if any (its coordinates follow the bogies').
    pub body: Option<CarBody>,
    /// Number of bogies, each with the free dofs `free` and the effects above (1 unless
    /// `suspension.bogies = "per_row"`).
    pub bogies: usize,
}

impl Mechanics {
    /// The mechanics of `vehicle` with the free dofs `free` and trim forces `trim`.
    pub fn new(vehicle: &Vehicle, free: &[Dof], trim: Pose6) -> Mechanics {
        let full = vehicle.mass_matrix();
        let nb = free.len();
        let bogies = vehicle.n_bogies();
        let body = vehicle.body.clone();
        let body_free = body.as_ref().map_or(&[][..], |b| &b.free[..]);
        let nm = bogies * nb;
        let n = nm + body_free.len();
        // One block per bogie, then the car body's diagonal.
        let mass = Mat::from_fn(n, n, |a, b| match (a < nm, b < nm) {
            (true, true) if a / nb == b / nb => full[free[a % nb].index()][free[b % nb].index()],
            (false, false) if a == b => body
                .as_ref()
                .map_or(0.0, |c| c.generalised_mass(body_free[a - nm])),
            _ => 0.0,
        });
        let mass_inv = inverse(&mass);
        let surge = free.contains(&Dof::X);
        Mechanics {
            free: free.to_vec(),
            mass,
            mass_inv,
            gravity: Gravity {
                weight: vehicle.weight(),
                center_of_mass: vehicle.center_of_mass,
            },
            damper: Damper {
                rate: vehicle.added_damping,
            },
            trim: Trim { forces: trim },
            aero: AeroDrag {
                coefficient: if surge { vehicle.aero_drag } else { 0.0 },
            },
            propulsion: Propulsion {
                law: if surge {
                    vehicle.thrust_law
                } else {
                    super::propulsion::ThrustLaw::Held
                },
                base: 0.0,
                speed: 0.0,
            },
            body,
            bogies,
        }
    }

    /// Number of coordinates `n_f`: every bogie's free dofs and the car body's.
    pub fn nf(&self) -> usize {
        self.bogies * self.free.len() + self.body.as_ref().map_or(0, |b| b.free.len())
    }

    /// Set the propulsion's steady thrust `F_0` (N) and operating speed `v_0` (m/s).
    pub fn set_operating_point(&mut self, speed: f64, base_thrust: f64) {
        self.propulsion.speed = speed;
        self.propulsion.base = base_thrust;
    }

    /// Number of controller states.
    pub fn controller_states(&self) -> usize {
        self.propulsion.law.controller_states()
    }

    /// The effects with a force of the pose and its rates, for sums and tests (the
    /// propulsion, which also reads the controller states, is summed apart).
    pub fn effects(&self) -> [&dyn MechanicalEffect; 4] {
        [&self.gravity, &self.damper, &self.trim, &self.aero]
    }

    /// Sum of the effects' generalised forces (all six coordinates), the thrust with the
    /// controller states `s`.
    pub fn force(&self, q: &Pose6, qd: &Pose6, s: &[f64]) -> Pose6 {
        let mut f = [0.0; 6];
        for e in self.effects() {
            e.add_force(q, qd, &mut f);
        }
        self.propulsion.add_force(qd, s, &mut f);
        f
    }

    /// Rates of the controller states `ṡ` at `(q̇, s)`.
    pub fn controller_rate(&self, qd: &Pose6, s: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.controller_states()];
        self.propulsion
            .controller_rate(qd[Dof::X.index()], s, &mut out);
        out
    }

    /// `H = ∂Q_f/∂s` (`n_f x n_c`) and `G = ∂ṡ/∂q̇_f` (`n_c x n_f`) at the steady motion.
    pub fn controller_jacobian(&self) -> (Mat<f64>, Mat<f64>) {
        let (nf, nc) = (self.nf(), self.controller_states());
        let j = self.propulsion.jacobian();
        let x = self.free.iter().position(|d| *d == Dof::X);
        let h = Mat::from_fn(nf, nc, |a, _| if Some(a) == x { j.ds } else { 0.0 });
        let g = Mat::from_fn(nc, nf, |_, b| if Some(b) == x { j.rate_dv } else { 0.0 });
        (h, g)
    }

    /// `(K, D)` of the effects over the free dofs at `(q, q̇)` (the thrust linearised about
    /// the steady motion, [`Propulsion::jacobian`]).
    pub fn jacobian(&self, q: &Pose6, qd: &Pose6) -> (Mat<f64>, Mat<f64>) {
        let (mut k, mut d) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        for e in self.effects() {
            e.add_jacobian(q, qd, &mut k, &mut d);
        }
        if self.propulsion.law.frees_surge() {
            let x = Dof::X.index();
            d[x][x] += self.propulsion.jacobian().dv;
        }
        let n = self.free.len();
        let pick = |m: &[Pose6; 6]| {
            Mat::from_fn(n, n, |a, b| m[self.free[a].index()][self.free[b].index()])
        };
        let (k, d) = (pick(&k), pick(&d));
        match &self.body {
            // The elements are linear in both poses: their K, D are constant. Every bogie
            // takes the effects' K, D at (q, q̇) (the routes linearise each at the same pose).
            Some(body) => {
                let (ks, ds) = body.jacobian(&self.free);
                let nf = ks.nrows();
                let nm = self.bogies * n;
                let grow = |m: &Mat<f64>, s: &Mat<f64>| {
                    Mat::from_fn(nf, nf, |a, b| {
                        let same = a < nm && b < nm && a / n == b / n;
                        s[(a, b)] + if same { m[(a % n, b % n)] } else { 0.0 }
                    })
                };
                (grow(&k, &ks), grow(&d, &ds))
            }
            None => (k, d),
        }
    }

    /// `(K, D)` at the reference motion of the stability routes ([`reference_motion`]).
    pub fn reference_jacobian(&self, speed: f64, gap: f64) -> (Mat<f64>, Mat<f64>) {
        let (q, qd) = reference_motion(speed, gap);
        self.jacobian(&q, &qd)
    }

    /// Potential of the conservative effects (J).
    pub fn potential(&self, q: &Pose6) -> f64 {
        self.effects().iter().filter_map(|e| e.potential(q)).sum()
    }

    /// Power of the thrust `F_p ẋ` (W) with the controller states `s`.
    pub fn propulsion_power(&self, qd: &Pose6, s: &[f64]) -> f64 {
        self.propulsion.power(qd[Dof::X.index()], s)
    }

    /// Power of the non-conservative effects but the thrust (W; negative: dissipated).
    pub fn nonconservative_power(&self, q: &Pose6, qd: &Pose6) -> f64 {
        self.effects()
            .iter()
            .filter(|e| e.potential(q).is_none())
            .map(|e| e.power(q, qd))
            .sum()
    }

    /// Kinetic energy `½ q̇_fᵀ M_ff q̇_f` of the free dofs' rates (J).
    pub fn kinetic_energy(&self, qd: &Pose6) -> f64 {
        let n = self.free.len();
        let v = |a: usize| qd[self.free[a].index()];
        (0..n)
            .flat_map(|a| (0..n).map(move |b| (a, b)))
            .map(|(a, b)| 0.5 * v(a) * self.mass[(a, b)] * v(b))
            .sum()
    }

    /// Mechanical energy `T + V` (J).
    pub fn energy(&self, q: &Pose6, qd: &Pose6) -> f64 {
        self.kinetic_energy(qd) + self.potential(q)
    }

    /// Generalised forces of the suspension elements and of the car body's weight at the
    /// bogie pose `q` and the car body pose `p` (with their rates): `[on the bogie, on the
    /// body]` ([`CarBody::forces`]); zero without a car body.
    pub fn suspension_forces(&self, q: &Pose6, qd: &Pose6, p: &Pose6, pd: &Pose6) -> [Pose6; 2] {
        self.body
            .as_ref()
            .map_or([[0.0; 6]; 2], |b| b.forces(q, qd, p, pd))
    }

    /// Mechanical energy of the car body (J): its kinetic energy `½ Σ m_d ṗ_d²` over its
    /// free dofs and the potential of the springs and of its weight ([`CarBody::potential`]);
    /// zero without a car body.
    pub fn body_energy(&self, q: &Pose6, p: &Pose6, pd: &Pose6) -> f64 {
        self.body_energy_all(&[*q, *p], pd)
    }

    /// [`Mechanics::body_energy`] with the poses `q` of every bogie, then the car body.
    pub fn body_energy_all(&self, q: &[Pose6], pd: &Pose6) -> f64 {
        self.body.as_ref().map_or(0.0, |b| {
            let kinetic: f64 = b
                .free
                .iter()
                .map(|d| 0.5 * b.generalised_mass(*d) * pd[d.index()].powi(2))
                .sum();
            kinetic + b.potential_all(q)
        })
    }

    /// Power of the suspension dampers (W, negative: dissipated; [`CarBody::damper_power`]).
    pub fn suspension_power(&self, qd: &Pose6, pd: &Pose6) -> f64 {
        self.body.as_ref().map_or(0.0, |b| b.damper_power(qd, pd))
    }

    /// Accelerations of every coordinate (`n_f`: the bogie's free dofs, then the car body's)
    /// `M⁻¹ f` from the generalised forces `f` on the bogie and `fb` on the car body (all six
    /// each).
    pub fn accelerations(&self, f: &Pose6, fb: &Pose6) -> Vec<f64> {
        self.accelerations_all(std::slice::from_ref(f), fb)
    }

    /// [`Mechanics::accelerations`] with the generalised forces `f` on every bogie.
    pub fn accelerations_all(&self, f: &[Pose6], fb: &Pose6) -> Vec<f64> {
        let body_free = self.body.as_ref().map_or(&[][..], |b| &b.free[..]);
        let rhs: Vec<f64> = f
            .iter()
            .flat_map(|f| self.free.iter().map(|d| f[d.index()]))
            .chain(body_free.iter().map(|d| fb[d.index()]))
            .collect();
        let n = rhs.len();
        (0..n)
            .map(|a| (0..n).map(|b| self.mass_inv[(a, b)] * rhs[b]).sum())
            .collect()
    }

    /// Accelerations of the free dofs `M_ff⁻¹ f_f` from the generalised forces `f` (all six).
    pub fn acceleration(&self, f: &Pose6) -> Vec<f64> {
        let n = self.free.len();
        (0..n)
            .map(|a| {
                (0..n)
                    .map(|b| self.mass_inv[(a, b)] * f[self.free[b].index()])
                    .sum()
            })
            .collect()
    }
}

/// The steady motion the stability routes linearise about: `x = v t` (pose at `t = 0`), at
/// the gap `gap`, `y = 0`, no rotation. Returns the pose and its rates.
pub fn reference_motion(speed: f64, gap: f64) -> (Pose6, Pose6) {
    (
        [0.0, 0.0, gap, 0.0, 0.0, 0.0],
        [speed, 0.0, 0.0, 0.0, 0.0, 0.0],
    )
}

/// Inverse of a small dense matrix by faer's partial-pivot LU; NaN entries when it is
/// singular (the callers report a NaN result as a failed point).
pub fn inverse(m: &Mat<f64>) -> Mat<f64> {
    let n = m.nrows();
    let lu = m.partial_piv_lu();
    let inv = lu.inverse();
    if (0..n).any(|i| (0..n).any(|j| !inv[(i, j)].is_finite())) {
        return Mat::from_fn(n, n, |_, _| f64::NAN);
    }
    inv
}
