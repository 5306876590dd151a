//! A secondary suspension element: a spring and a damper per axis between point `a` of body
//! `A` and point `b` of body `B` (small-angle kinematics, every body's pose a [`Pose6`] of
//! displacements and rotations `q = (t, θ)` of its origin):
//!
//! ```text
//! u_p   = t + θ × r_p = J_p q,  J_p = [I | -[r_p]×]      displacement of a body point r_p
//! Δ     = u_b - u_a,  Δ̇ = J_b q̇_B - J_a q̇_A              relative displacement, rate
//! f     = -(k Δ + c Δ̇)   (k, c diagonal: one rate per axis x, y, z), the force on b
//! Q_B   = J_bᵀ f = (f, r_b × f),   Q_A = -J_aᵀ f = (-f, -r_a × f)
//! K     = ∂Q/∂q = -Jᵀ k J,   D = ∂Q/∂q̇ = -Jᵀ c J      over both bodies' 12 coordinates
//! V     = ½ Δᵀ k Δ,   power of the damper -Δ̇ᵀ c Δ̇ = -Σ c_i Δ̇_i² (dissipated)
//! ```
//! with `J = [-J_a | J_b]` (`3 x 12`, body `A`'s columns first when `A < B`). The element is
//! relaxed at `Δ = 0`; the bodies' coordinates are chosen so that this is the state where
//! every body sits at the same coordinates (the car body's coordinates are those of its
//! centre of mass relative to its design position above the bogie). The static deflection
//! under the body's weight follows from the equilibrium ([`crate::effects::Mechanics`]).
//! The kinematics is linear in `q`, so `K`, `D` are exact and constant and the force is
//! exactly `-∂V/∂q - (damper)`.

use super::Pose6;
use crate::case::SuspensionSpec;
use crate::geometry::Dof;
use faer::Mat;

/// One spring-damper element between two bodies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Body `A` (index into the poses) and its attachment point (m, body frame).
    pub a: (usize, [f64; 3]),
    /// Body `B` and its attachment point (m, body frame).
    pub b: (usize, [f64; 3]),
    /// Spring rates along x, y, z (N/m).
    pub spring: [f64; 3],
    /// Damper rates along x, y, z (N s/m).
    pub damper: [f64; 3],
}

/// `t + θ × r` of a pose (or its rates) `q`.
fn point_motion(q: &Pose6, r: &[f64; 3]) -> [f64; 3] {
    let (t, w) = ([q[0], q[1], q[2]], [q[3], q[4], q[5]]);
    [
        t[0] + w[1] * r[2] - w[2] * r[1],
        t[1] + w[2] * r[0] - w[0] * r[2],
        t[2] + w[0] * r[1] - w[1] * r[0],
    ]
}

/// `J_p` (`3 x 6`): the displacement of point `r` per pose coordinate, `[I | -[r]×]`.
fn point_jacobian(r: &[f64; 3]) -> [[f64; 6]; 3] {
    [
        [1.0, 0.0, 0.0, 0.0, r[2], -r[1]],
        [0.0, 1.0, 0.0, -r[2], 0.0, r[0]],
        [0.0, 0.0, 1.0, r[1], -r[0], 0.0],
    ]
}

impl Element {
    /// Relative displacement `Δ = u_b - u_a` (m) of the poses `q` (one per body); the same
    /// function of the rates gives `Δ̇`.
    pub fn relative(&self, q: &[Pose6]) -> [f64; 3] {
        let ua = point_motion(&q[self.a.0], &self.a.1);
        let ub = point_motion(&q[self.b.0], &self.b.1);
        std::array::from_fn(|i| ub[i] - ua[i])
    }

    /// The force on point `b`, `f = -(k Δ + c Δ̇)` (N).
    pub fn force_on_b(&self, q: &[Pose6], qd: &[Pose6]) -> [f64; 3] {
        let (d, dd) = (self.relative(q), self.relative(qd));
        std::array::from_fn(|i| -(self.spring[i] * d[i] + self.damper[i] * dd[i]))
    }

    /// Add the generalised forces `Q_B = J_bᵀ f`, `Q_A = -J_aᵀ f` to `out` (one per body).
    pub fn add_force(&self, q: &[Pose6], qd: &[Pose6], out: &mut [Pose6]) {
        let f = self.force_on_b(q, qd);
        for (body, r, sign) in [(self.a.0, self.a.1, -1.0), (self.b.0, self.b.1, 1.0)] {
            let j = point_jacobian(&r);
            for (c, o) in out[body].iter_mut().enumerate() {
                *o += sign * (0..3).map(|i| j[i][c] * f[i]).sum::<f64>();
            }
        }
    }

    /// `J = ∂Δ/∂q` (`3 x 6 n_b`, coordinate `6 body + dof`) for `n_b` bodies.
    fn jacobian_of_relative(&self, bodies: usize) -> Mat<f64> {
        let mut j = Mat::zeros(3, 6 * bodies);
        for (body, r, sign) in [(self.a.0, self.a.1, -1.0), (self.b.0, self.b.1, 1.0)] {
            let jp = point_jacobian(&r);
            for i in 0..3 {
                for c in 0..6 {
                    j[(i, 6 * body + c)] += sign * jp[i][c];
                }
            }
        }
        j
    }

    /// Add `K = -Jᵀ k J` and `D = -Jᵀ c J` (`6 n_b x 6 n_b`, coordinate `6 body + dof`).
    pub fn add_jacobian(&self, k: &mut Mat<f64>, d: &mut Mat<f64>) {
        let n = k.nrows();
        let j = self.jacobian_of_relative(n / 6);
        for p in 0..n {
            for q in 0..n {
                for i in 0..3 {
                    let jj = j[(i, p)] * j[(i, q)];
                    k[(p, q)] -= self.spring[i] * jj;
                    d[(p, q)] -= self.damper[i] * jj;
                }
            }
        }
    }

    /// Potential of the springs `½ Σ k_i Δ_i²` (J).
    pub fn potential(&self, q: &[Pose6]) -> f64 {
        let d = self.relative(q);
        (0..3).map(|i| 0.5 * self.spring[i] * d[i] * d[i]).sum()
    }

    /// Power of the dampers `-Σ c_i Δ̇_i²` (W, negative: dissipated).
    pub fn damper_power(&self, qd: &[Pose6]) -> f64 {
        let dd = self.relative(qd);
        -(0..3).map(|i| self.damper[i] * dd[i] * dd[i]).sum::<f64>()
    }
}

/// A car body on secondary suspension elements above the magnet-carrying vehicle (the
/// bogie, body 0 of the elements; the car body is body 1; with one bogie per magnet row the
/// bogies are bodies `0..bogies` and the car body is body `bogies`). Its coordinates are those of its
/// centre of mass relative to the position where every element is relaxed with the bogie at
/// the same coordinates ([`crate::case::SuspensionSpec`]); gravity `-m_b g` acts on its `z`
/// (no moment: the body origin is its centre of mass).
#[derive(Clone, Debug, PartialEq)]
pub struct CarBody {
    /// Mass (kg).
    pub mass: f64,
    /// Principal moments of inertia (kg m²), zero when not given.
    pub inertia: [f64; 3],
    /// Free dofs, in state order (after the bogie's).
    pub free: Vec<Dof>,
    /// The elements (bodies `0..bogies`: the bogies, body `bogies`: the car body).
    pub elements: Vec<Element>,
    /// Gravitational acceleration (m/s²).
    pub gravity: f64,
    /// Number of bogies under the body (1 unless `suspension.bogies = "per_row"`).
    pub bogies: usize,
}

impl CarBody {
    /// The car body of a validated `[suspension]` section under gravity `g` over bogies
    /// whose origins sit at `bogie_y` (vehicle frame): each bogie carries every element, at
    /// `y = 0` in its own frame and `y = y_g` in the body's.
    pub fn from_spec(s: &SuspensionSpec, g: f64, bogie_y: &[f64]) -> CarBody {
        let n = bogie_y.len();
        let element = |(b, y, x): (usize, f64, f64)| Element {
            a: (b, [x, 0.0, s.bogie_point_z_m]),
            b: (n, [x, y, s.body_point_z_m]),
            spring: s.spring_n_m,
            damper: s.damper_n_s_m,
        };
        let at = bogie_y
            .iter()
            .enumerate()
            .flat_map(|(b, &y)| s.elements_x_m.iter().map(move |&x| (b, y, x)));
        CarBody {
            mass: s.body_mass_kg,
            inertia: s.body_inertia_kg_m2.unwrap_or([0.0; 3]),
            free: s
                .body_free_dofs
                .iter()
                .filter_map(|n| Dof::from_name(n))
                .collect(),
            elements: at.map(element).collect(),
            gravity: g,
            bogies: n,
        }
    }

    /// Weight `m_b g` (N).
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }

    /// Generalised mass of dof `d`: `m_b` for translations, `J` for rotations.
    pub fn generalised_mass(&self, d: Dof) -> f64 {
        if d.is_rotation() {
            self.inertia[d.index() - 3]
        } else {
            self.mass
        }
    }

    /// `(K, D)` of the elements over the coordinates `[bogie_free of every bogie | self.free]`.
    pub fn jacobian(&self, bogie_free: &[Dof]) -> (Mat<f64>, Mat<f64>) {
        let nb = self.bogies;
        let size = 6 * (nb + 1);
        let (mut k, mut d) = (Mat::zeros(size, size), Mat::zeros(size, size));
        for e in &self.elements {
            e.add_jacobian(&mut k, &mut d);
        }
        let index: Vec<usize> = (0..nb)
            .flat_map(|g| bogie_free.iter().map(move |f| 6 * g + f.index()))
            .chain(self.free.iter().map(|f| 6 * nb + f.index()))
            .collect();
        let n = index.len();
        let pick = |m: &Mat<f64>| Mat::from_fn(n, n, |a, b| m[(index[a], index[b])]);
        (pick(&k), pick(&d))
    }

    /// Generalised forces of the elements and of the body's gravity on the bogie pose `q`
    /// and the body pose `p` (with their rates): `(on the bogie, on the body)`.
    pub fn forces(&self, q: &Pose6, qd: &Pose6, p: &Pose6, pd: &Pose6) -> [Pose6; 2] {
        debug_assert_eq!(self.bogies, 1, "one bogie: CarBody::forces_all for several");
        let all = self.forces_all(&[*q, *p], &[*qd, *pd]);
        [all[0], all[1]]
    }

    /// [`CarBody::forces`] for the poses `q` (and rates `qd`) of every bogie, then the car
    /// body: one generalised force per body, in that order.
    pub fn forces_all(&self, q: &[Pose6], qd: &[Pose6]) -> Vec<Pose6> {
        let mut out = vec![[0.0; 6]; self.bogies + 1];
        for e in &self.elements {
            e.add_force(q, qd, &mut out);
        }
        out[self.bogies][Dof::Z.index()] -= self.weight();
        out
    }

    /// Potential of the springs and of the body's weight (J).
    pub fn potential(&self, q: &Pose6, p: &Pose6) -> f64 {
        self.potential_all(&[*q, *p])
    }

    /// [`CarBody::potential`] at the poses `q` of every bogie, then the car body.
    pub fn potential_all(&self, q: &[Pose6]) -> f64 {
        let springs: f64 = self.elements.iter().map(|e| e.potential(q)).sum();
        springs + self.weight() * q[self.bogies][Dof::Z.index()]
    }

    /// Power of the dampers (W, negative).
    pub fn damper_power(&self, qd: &Pose6, pd: &Pose6) -> f64 {
        self.damper_power_all(&[*qd, *pd])
    }

    /// [`CarBody::damper_power`] at the rates `qd` of every bogie, then the car body.
    pub fn damper_power_all(&self, qd: &[Pose6]) -> f64 {
        self.elements.iter().map(|e| e.damper_power(qd)).sum()
    }

    /// The body's static pose over the bogie pose `q` (every bogie's) at rest: the free
    /// coordinates solve `K_bb δp = -(Q_body at p = q)` (the elements are linear, so one solve
    /// is exact); the vertical deflection with the body's z free and no pitch coupling is
    /// `-m_b g / Σ k_z`. A locked `z` is held at its static value too (it joins the solve when
    /// the springs have a vertical rate), so that the springs carry the body's weight to the
    /// bogies, as the equilibrium (lift = total weight) assumes.
    pub fn static_pose(&self, q: &Pose6) -> Pose6 {
        let still = vec![[0.0; 6]; self.bogies + 1];
        let f = self.forces_all(&vec![*q; self.bogies + 1], &still)[self.bogies];
        let mut dofs = self.free.clone();
        if !dofs.contains(&Dof::Z) && self.elements.iter().any(|e| e.spring[2] > 0.0) {
            dofs.push(Dof::Z);
        }
        let solved = CarBody {
            free: dofs,
            ..self.clone()
        };
        let (k, _) = solved.jacobian(&[]);
        let n = solved.free.len();
        let rhs = Mat::from_fn(n, 1, |a, _| -f[solved.free[a].index()]);
        // K = ∂Q/∂p (negative definite), δp = K⁻¹ (-f).
        let dp = super::inverse(&k) * rhs;
        let mut p = *q;
        for (a, d) in solved.free.iter().enumerate() {
            p[d.index()] += dp[(a, 0)];
        }
        p
    }

    /// The body's bounce on the springs with the bogie held: `(f, ζ)` with
    /// `f = sqrt(K / m_b) / 2π` (Hz), `ζ = D / (2 sqrt(K m_b))` from the elements' vertical
    /// `K`, `D` on the body's `z`; `None` when its `z` is not free.
    pub fn bounce(&self) -> Option<(f64, f64)> {
        let a = self.free.iter().position(|d| *d == Dof::Z)?;
        let (k, d) = self.jacobian(&[]);
        let (k, d) = (-k[(a, a)], -d[(a, a)]);
        let f = (k / self.mass).sqrt() / std::f64::consts::TAU;
        Some((f, d / (2.0 * (k * self.mass).sqrt())))
    }
}
