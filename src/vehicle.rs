//! The vehicle: its superconducting magnets (as filament loops in the body frame) and its
//! rigid-body properties.
//!
//! Magnet `s` (s = 0..l-1) is centred at `x_s = (s - (l-1)/2) τ_p` in the body frame, in the plane
//! `z = 0` of the body, and carries the magnetomotive force `I_s = (-1)^s I` when poles alternate
//! (report Eq. 12), else `I`. With several magnet rows (`magnets.rows_y_m`) the row is repeated
//! at each lateral position `y_r`. The body origin is the centre of mass, in the magnet plane;
//! rotations are about it. Kinetic energy of small rotations: `½ Σ J_a θ̇_a²` with the principal
//! moments `J` (the axes of the body frame are principal axes).

use crate::case::Case;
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
    /// Degrees of freedom that move (never X: the speed is held).
    pub free_dofs: Vec<Dof>,
    /// Added vertical viscous damping (N s/m).
    pub added_damping: f64,
    /// Gravitational acceleration (m/s^2).
    pub gravity: f64,
}

impl Vehicle {
    /// Build from a validated case.
    pub fn from_case(case: &Case) -> Vehicle {
        let m = &case.magnets;
        let l = m.count;
        let rows: &[f64] = if m.rows_y_m.is_empty() {
            &[0.0]
        } else {
            &m.rows_y_m
        };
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
        let free_dofs = v
            .free_dofs
            .iter()
            .filter_map(|n| Dof::from_name(n))
            .collect();
        Vehicle {
            magnets,
            mass: v.mass_kg,
            inertia: v.inertia_kg_m2.unwrap_or([0.0; 3]),
            free_dofs,
            added_damping: v.added_damping_n_s_m,
            gravity: v.gravity_m_s2,
        }
    }

    /// Weight m g (N).
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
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
