//! Each effect's Jacobian against central differences of its force, and its power against
//! its energy balance along a trajectory.
//!
//! Tolerances. Central differences with step `H` have truncation error `|f'''| H²/6` and
//! round-off `ε |f| / H`. The mechanical forces are trigonometric in angles of order 0.1 and
//! linear elsewhere: with `H = 1e-5` the truncation is ~1e-11 and the round-off ~1e-11 of the
//! force scale (`m g`), so `DIFF_TOL = 1e-8` relative to that scale leaves a margin of 1000.
//! The magnetic coefficients are differenced on the exact jets (`mutual_jet`, same budget as
//! `inductance/tests/jets.rs`: truncation `(H ℓ_lever/ℓ)²/6 ≲ 1e-7` at gaps ≥ 0.1 m),
//! `MAGNETIC_TOL = 1e-5` of the largest entry. The energy balances integrate the power by
//! 40-point Gauss-Legendre over a smooth trajectory of one period: exact to ~1e-14 relative.

use super::magnetic::{flux_rate, generalised_force, power, Coupling};
use super::propulsion::{Propulsion, ThrustLaw};
use super::{aero::AeroDrag, damper::Damper, gravity::Gravity, trim::Trim};
use super::{MechanicalEffect, Mechanics, Pose6};
use crate::case::Case;
use crate::geometry::{Dof, Pose};
use crate::inductance::JetOrder;
use crate::model::Maglev;
use crate::quadrature::gauss_legendre;

const H: f64 = 1e-5;
const DIFF_TOL: f64 = 1e-8;
const MAGNETIC_TOL: f64 = 1e-5;
const ENERGY_TOL: f64 = 1e-12;

/// A pose and rates away from every symmetry.
const Q: Pose6 = [0.3, 0.012, 0.17, 0.08, -0.11, 0.05];
const QD: Pose6 = [25.0, 0.04, -0.07, 0.3, -0.2, 0.1];

fn gravity() -> Gravity {
    Gravity {
        weight: 3.0e4 * 9.81,
        center_of_mass: [0.3, -0.2, 0.5],
    }
}

fn effects() -> Vec<Box<dyn MechanicalEffect>> {
    vec![
        Box::new(gravity()),
        Box::new(Damper { rate: 4.0e4 }),
        Box::new(Trim {
            forces: [0.0, 120.0, 0.0, -30.0, 4.0e3, 7.0],
        }),
        Box::new(AeroDrag { coefficient: 1.8 }),
    ]
}

fn force(e: &dyn MechanicalEffect, q: &Pose6, qd: &Pose6) -> Pose6 {
    let mut f = [0.0; 6];
    e.add_force(q, qd, &mut f);
    f
}

fn shifted(q: &Pose6, k: usize, h: f64) -> Pose6 {
    let mut p = *q;
    p[k] += h;
    p
}

#[test]
fn mechanical_jacobians_are_the_derivatives_of_the_forces() {
    let scale = gravity().weight;
    for e in effects() {
        let (mut k, mut d) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        e.add_jacobian(&Q, &QD, &mut k, &mut d);
        for b in 0..6 {
            let fq = |h| force(e.as_ref(), &shifted(&Q, b, h), &QD);
            let fv = |h| force(e.as_ref(), &Q, &shifted(&QD, b, h));
            let (qp, qm, vp, vm) = (fq(H), fq(-H), fv(H), fv(-H));
            for a in 0..6 {
                let dk = (qp[a] - qm[a]) / (2.0 * H);
                let dd = (vp[a] - vm[a]) / (2.0 * H);
                assert!(
                    (k[a][b] - dk).abs() < DIFF_TOL * scale,
                    "{}: K[{a}][{b}] = {} against {dk}",
                    e.name(),
                    k[a][b]
                );
                assert!(
                    (d[a][b] - dd).abs() < DIFF_TOL * scale,
                    "{}: D[{a}][{b}] = {} against {dd}",
                    e.name(),
                    d[a][b]
                );
            }
        }
    }
}

#[test]
fn conservative_forces_are_minus_the_gradient_of_their_potential() {
    let scale = gravity().weight;
    for e in effects() {
        let Some(_) = e.potential(&Q) else { continue };
        let f = force(e.as_ref(), &Q, &QD);
        for (a, fa) in f.iter().enumerate() {
            let v = |h| e.potential(&shifted(&Q, a, h)).unwrap();
            let grad = (v(H) - v(-H)) / (2.0 * H);
            assert!(
                (fa + grad).abs() < DIFF_TOL * scale,
                "{}: Q[{a}] = {fa} against -dV/dq = {}",
                e.name(),
                -grad
            );
        }
    }
}

/// `q(t) = Q + A sin(2π t)`, `q̇ = 2π A cos(2π t)` on `t ∈ [0, 0.3]`.
fn trajectory(t: f64) -> (Pose6, Pose6) {
    let amp: Pose6 = [0.1, 0.02, 0.01, 0.05, 0.04, 0.03];
    let w = std::f64::consts::TAU;
    let q = std::array::from_fn(|a| Q[a] + amp[a] * (w * t).sin());
    let qd = std::array::from_fn(|a| w * amp[a] * (w * t).cos());
    (q, qd)
}

/// `∫ P dt` over the trajectory by Gauss-Legendre.
fn work(p: impl Fn(&Pose6, &Pose6) -> f64, t1: f64) -> f64 {
    let (x, w) = gauss_legendre(40);
    x.iter()
        .zip(&w)
        .map(|(x, w)| {
            let t = 0.5 * t1 * (x + 1.0);
            let (q, qd) = trajectory(t);
            0.5 * t1 * w * p(&q, &qd)
        })
        .sum()
}

#[test]
fn powers_close_the_energy_balance() {
    let t1 = 0.3;
    let (q0, _) = trajectory(0.0);
    let (q1, _) = trajectory(t1);
    for e in effects() {
        let w = work(|q, qd| e.power(q, qd), t1);
        match (e.potential(&q0), e.potential(&q1)) {
            // Conservative: the work is the loss of potential.
            (Some(v0), Some(v1)) => {
                let scale = w.abs().max((v0 - v1).abs()).max(1.0);
                assert!(
                    (w - (v0 - v1)).abs() < ENERGY_TOL * scale * 1e3,
                    "{}: work {w} against V0 - V1 = {}",
                    e.name(),
                    v0 - v1
                );
            }
            // Dissipative (damper -c ż², aerodynamic drag -k |ẋ|³): never positive.
            _ => {
                let (q, qd) = trajectory(0.1);
                let p = e.power(&q, &qd);
                let expect = match e.name() {
                    "added damping" => -4.0e4 * qd[Dof::Z.index()].powi(2),
                    _ => -1.8 * qd[Dof::X.index()].abs().powi(3),
                };
                assert!((p - expect).abs() < 1e-9 * p.abs().max(1.0), "{}", e.name());
                assert!(
                    w < 0.0,
                    "{}: dissipated work {w} must be negative",
                    e.name()
                );
            }
        }
    }
}

#[test]
fn mechanics_sums_its_effects_over_the_free_dofs() {
    let mut case = Case::default_case();
    case.vehicle.center_of_mass_m = [0.1, 0.0, 0.4];
    case.vehicle.added_damping_n_s_m = 2.0e4;
    let model = Maglev::from_case(&case);
    let free = [Dof::Z, Dof::Pitch, Dof::Roll];
    let mech = Mechanics::new(&model.vehicle, &free, [0.0, 0.0, 0.0, 1.0, 2.0, 0.0]);
    let (k, d) = mech.jacobian(&Q, &QD);
    let (mut k6, mut d6) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
    for e in effects_of(&mech) {
        e.add_jacobian(&Q, &QD, &mut k6, &mut d6);
    }
    for (a, da) in free.iter().enumerate() {
        for (b, db) in free.iter().enumerate() {
            assert_eq!(k[(a, b)], k6[da.index()][db.index()]);
            assert_eq!(d[(a, b)], d6[da.index()][db.index()]);
        }
    }
    // M M⁻¹ = I, and the acceleration of M q̈ = f.
    let f = mech.force(&Q, &QD, &[]);
    let acc = mech.acceleration(&f);
    for (a, da) in free.iter().enumerate() {
        let back: f64 = (0..free.len()).map(|b| mech.mass[(a, b)] * acc[b]).sum();
        assert!((back - f[da.index()]).abs() < 1e-9 * f[da.index()].abs().max(1.0));
    }
    // At the reference attitude gravity stiffens roll and pitch by -m g c_z (closed form:
    // ∂²(R c)_z/∂θ² = -c_z there), nothing else.
    let (k0, _) = mech.jacobian(&[0.0, 0.0, 0.17, 0.0, 0.0, 0.0], &[0.0; 6]);
    let w_cz = model.vehicle.weight() * 0.4;
    for (a, da) in free.iter().enumerate() {
        for b in 0..free.len() {
            let expect = if a == b && *da != Dof::Z { w_cz } else { 0.0 };
            assert!((k0[(a, b)] - expect).abs() < 1e-12 * w_cz, "K0[{a}][{b}]");
        }
    }
}

fn effects_of(m: &Mechanics) -> [&dyn MechanicalEffect; 4] {
    m.effects()
}

#[test]
fn magnetic_coupling_is_the_derivative_of_force_and_flux_rate() {
    let mut case = Case::default_case();
    case.vehicle.free_dofs = vec!["z".into(), "roll".into(), "pitch".into(), "yaw".into()];
    let model = Maglev::from_case(&case);
    let coil = model.guideway.coil;
    let free = [Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];
    let dofs = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];
    let q0: Pose6 = [0.37, 0.01, 0.16, 0.004, -0.003, 0.002];
    let speed = 30.0;
    let current = 2.0e4;
    let jet = |q: &Pose6| model.flux_jet(&coil, &Pose { q: *q }, &dofs, JetOrder::Hessian);
    let j0 = jet(&q0);
    let cpl = Coupling::of(&j0, speed, &free);
    let qd: Pose6 = [speed, 0.0, 0.0, 0.0, 0.0, 0.0];
    let f_scale = current * j0.grad.iter().fold(0.0_f64, |m, g| m.max(g.abs())) / 0.1;
    let r_scale = speed * j0.grad[0].abs() / 0.1;
    for (b, db) in free.iter().enumerate() {
        let (p, m) = (
            jet(&shifted(&q0, db.index(), H)),
            jet(&shifted(&q0, db.index(), -H)),
        );
        // ∂Ψ̇/∂q_b at the steady rates is c_b.
        let dr = (flux_rate(&p, &qd) - flux_rate(&m, &qd)) / (2.0 * H);
        assert!(
            (cpl.c[b] - dr).abs() < MAGNETIC_TOL * r_scale,
            "c[{b}] = {} against {dr}",
            cpl.c[b]
        );
        // ∂Ψ̇/∂q̇_b = b_b exactly (linear in the rates); ∂Q_a/∂i = b_a.
        let rate = flux_rate(&j0, &shifted(&qd, db.index(), 1.0)) - flux_rate(&j0, &qd);
        assert!((rate - cpl.b[b]).abs() < 1e-12 * cpl.b[b].abs().max(1e-300) + 1e-18);
        assert_eq!(generalised_force(1.0, &j0)[db.index()], cpl.b[b]);
        for (a, da) in free.iter().enumerate() {
            let dq = (generalised_force(current, &p)[da.index()]
                - generalised_force(current, &m)[da.index()])
                / (2.0 * H);
            assert!(
                (current * cpl.h[a][b] - dq).abs() < MAGNETIC_TOL * f_scale,
                "i h[{a}][{b}] = {} against {dq}",
                current * cpl.h[a][b]
            );
        }
    }
    // The force's power is the current times the flux rate.
    let qd = QD;
    let pw: f64 = generalised_force(current, &j0)
        .iter()
        .zip(&qd)
        .map(|(f, v)| f * v)
        .sum();
    assert!((pw - power(current, &j0, &qd)).abs() < 1e-12 * pw.abs());
}

/// The circuit's power balance `d/dt(½ iᵀ L_w i) = -Σ R i² - Σ i Ψ̇` with `di/dt` from the
/// driving voltages (a 9-coil window of the report's guideway, arbitrary currents and flux
/// rates), and `-R L_w⁻¹` as the derivative of `di/dt` in the currents. Round-off only:
/// `L_w` has condition number ~3, so 1e-12 of the powers' scale.
#[test]
fn circuit_power_closes_and_its_jacobian_is_minus_r_l_inverse() {
    use super::circuit::{current_jacobian, driving_voltage, resistive_power};
    let model = Maglev::from_case(&Case::default_case());
    let g = &model.guideway;
    let n = 9;
    let l = g.window_matrix(n);
    let l_f = faer::Mat::from_fn(n, n, |i, j| l[(i, j)]);
    let l_inv = super::inverse(&l_f);
    let i: Vec<f64> = (0..n)
        .map(|k| 1e4 * ((k as f64 * 0.7).sin() + 0.3))
        .collect();
    let psi_dot: Vec<f64> = (0..n).map(|k| 50.0 * (k as f64 * 1.3).cos()).collect();
    let rate = |i: &[f64]| -> Vec<f64> {
        let v: Vec<f64> = (0..n)
            .map(|k| driving_voltage(g.resistance, i[k], psi_dot[k]))
            .collect();
        (0..n)
            .map(|r| (0..n).map(|c| l_inv[(r, c)] * v[c]).sum())
            .collect()
    };
    let di = rate(&i);
    let stored_rate: f64 = (0..n)
        .map(|r| (0..n).map(|c| i[r] * l[(r, c)] * di[c]).sum::<f64>())
        .sum();
    let loss = resistive_power(g.resistance, i.iter().copied());
    let drawn: f64 = i.iter().zip(&psi_dot).map(|(i, p)| i * p).sum();
    let scale = loss.abs() + drawn.abs();
    assert!(
        (stored_rate + loss + drawn).abs() < 1e-12 * scale,
        "d/dt(½ iᵀLi) = {stored_rate}, -ΣRi² - ΣiΨ̇ = {}",
        -loss - drawn
    );
    // di/dt is affine in i: its derivative is -R L⁻¹, up to the round-off of the difference
    // of two rates (ε max |di/dt|; tolerance 1e-10 max |di/dt|).
    let jac = current_jacobian(g.resistance, &l_inv);
    let rate_scale = di.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    for c in 0..n {
        let mut e = i.clone();
        e[c] += 1.0;
        let de = rate(&e);
        for r in 0..n {
            let d = de[r] - di[r];
            assert!(
                (d - jac[(r, c)]).abs() < 1e-10 * rate_scale,
                "∂(di_{r}/dt)/∂i_{c} = {d} against {}",
                jac[(r, c)]
            );
        }
    }
}

/// The speed loop: `∂F_p/∂ẋ = -k_p`, `∂F_p/∂s = k_i`, `∂ṡ/∂ẋ = -1` against central differences
/// (the thrust is affine off the limit: exact to round-off, tolerance 1e-9 of `k_p`); the
/// gains of a bandwidth `f_c` and damping ratio `ζ_c` give the closed loop
/// `m s² + k_p s + k_i` the roots `ω_c (-ζ_c ± i √(1-ζ_c²))` (to 1e-12); at the limit the thrust
/// is clamped and the integrator stops only while the error drives it further.
#[test]
fn speed_loop_thrust_jacobian_bandwidth_and_anti_windup() {
    let mut case = Case::default_case();
    case.propulsion.model = "speed_control".into();
    case.propulsion.bandwidth_hz = Some(0.5);
    case.propulsion.damping_ratio = Some(0.6);
    let m = case.vehicle.mass_kg;
    let law = ThrustLaw::from_spec(&case.propulsion, m);
    let ThrustLaw::SpeedControl { kp, ki, .. } = law else {
        panic!("speed control expected")
    };
    let root = num_complex::Complex64::new(-kp, (4.0 * m * ki - kp * kp).sqrt()) / (2.0 * m);
    let wc = std::f64::consts::TAU * 0.5;
    assert!((root.norm() - wc).abs() < 1e-12 * wc);
    assert!((-root.re / root.norm() - 0.6).abs() < 1e-12);
    let p = Propulsion {
        law,
        base: 1.2e4,
        speed: 20.0,
    };
    let (v, s) = (20.3, 0.02);
    let j = p.jacobian();
    let dv = (p.thrust(v + H, &[s]) - p.thrust(v - H, &[s])) / (2.0 * H);
    let ds = (p.thrust(v, &[s + H]) - p.thrust(v, &[s - H])) / (2.0 * H);
    assert!((dv - j.dv).abs() < 1e-9 * kp && (j.dv + kp).abs() == 0.0);
    assert!((ds - j.ds).abs() < 1e-9 * ki);
    let rate = |v: f64| {
        let mut r = [0.0];
        p.controller_rate(v, &[s], &mut r);
        r[0]
    };
    assert!(((rate(v + H) - rate(v - H)) / (2.0 * H) - j.rate_dv).abs() < 1e-9);
    // Power F_p ẋ.
    assert_eq!(p.power(v, &[s]), p.thrust(v, &[s]) * v);
    // The limit: a large speed deficit saturates the thrust; the integrator holds while the
    // error pushes further and runs again once it reverses.
    let limited = Propulsion {
        law: ThrustLaw::SpeedControl {
            kp,
            ki,
            limit: Some(1.5e4),
        },
        ..p
    };
    assert_eq!(limited.thrust(15.0, &[0.0]), 1.5e4);
    let mut r = [1.0];
    limited.controller_rate(15.0, &[0.0], &mut r);
    assert_eq!(r[0], 0.0);
    limited.controller_rate(15.0, &[-1e3], &mut r);
    assert_eq!(r[0], 5.0);
}

/// A free surge: `c_x = 0` and `h_ax = 0` (its position is neutral), `h_xb` the Hessian, `b_x`
/// the gradient; the circuits' rate coefficient `-R i0 / v`.
#[test]
fn a_free_surge_couples_through_its_rate_only() {
    let model = Maglev::from_case(&Case::default_case());
    let coil = model.guideway.coil;
    let dofs = [Dof::X, Dof::Y, Dof::Z];
    let pose = Pose {
        q: [0.37, 0.0, 0.16, 0.0, 0.0, 0.0],
    };
    let jet = model.flux_jet(&coil, &pose, &dofs, JetOrder::Hessian);
    let free = [Dof::X, Dof::Z];
    let cpl = Coupling::of(&jet, 20.0, &free);
    let (x, z) = (Dof::X.index(), Dof::Z.index());
    assert_eq!(cpl.c[0], 0.0);
    assert_eq!(cpl.c[1], 20.0 * jet.hess[x][z]);
    assert_eq!([cpl.h[0][0], cpl.h[1][0]], [0.0, 0.0]);
    assert_eq!([cpl.h[0][1], cpl.h[1][1]], [jet.hess[x][z], jet.hess[z][z]]);
    assert_eq!([cpl.b[0], cpl.b[1]], [jet.grad[x], jet.grad[z]]);
    let r = model.guideway.resistance;
    assert_eq!(
        super::magnetic::surge_rate_emf(r, 3.0e4, 20.0),
        -r * 3.0e4 / 20.0
    );
}

/// An element between point `a` of body 0 and point `b` of body 1, every rate different.
fn element() -> super::suspension::Element {
    super::suspension::Element {
        a: (0, [1.9, -0.3, 0.4]),
        b: (1, [2.1, 0.2, -1.1]),
        spring: [1.0e5, 2.0e5, 4.0e5],
        damper: [1.0e4, 2.0e4, 3.0e4],
    }
}

/// Poses and rates of two bodies away from every symmetry (body 1 shifted from body 0).
fn two_bodies(t: f64) -> ([Pose6; 2], [Pose6; 2]) {
    let (q0, qd0) = trajectory(t);
    let (q1, qd1) = trajectory(t + 0.17);
    let q1 = std::array::from_fn(|a| 0.7 * q1[a] - 0.2 * Q[a]);
    let qd1 = std::array::from_fn(|a| 0.7 * qd1[a]);
    ([q0, q1], [qd0, qd1])
}

/// Element forces over both bodies' 12 coordinates.
fn element_force(q: &[Pose6; 2], qd: &[Pose6; 2]) -> [f64; 12] {
    let mut f = [[0.0; 6]; 2];
    element().add_force(q, qd, &mut f);
    std::array::from_fn(|c| f[c / 6][c % 6])
}

fn shifted2(q: &[Pose6; 2], c: usize, h: f64) -> [Pose6; 2] {
    let mut p = *q;
    p[c / 6][c % 6] += h;
    p
}

/// The element's `K`, `D` over both bodies against central differences of its force (the
/// force is linear in `q` and `q̇`: only round-off, `DIFF_TOL` of the force scale `k Δ`);
/// its force at rest is `-∂V/∂q`; the translational forces on the two bodies are opposite
/// (action and reaction).
#[test]
fn suspension_jacobian_and_potential_are_the_derivatives_of_its_force() {
    let (q, qd) = two_bodies(0.05);
    let (mut k, mut d) = (faer::Mat::zeros(12, 12), faer::Mat::zeros(12, 12));
    element().add_jacobian(&mut k, &mut d);
    let scale = 4.0e5;
    for b in 0..12 {
        let (qp, qm) = (
            element_force(&shifted2(&q, b, H), &qd),
            element_force(&shifted2(&q, b, -H), &qd),
        );
        let (vp, vm) = (
            element_force(&q, &shifted2(&qd, b, H)),
            element_force(&q, &shifted2(&qd, b, -H)),
        );
        for a in 0..12 {
            let dk = (qp[a] - qm[a]) / (2.0 * H);
            let dd = (vp[a] - vm[a]) / (2.0 * H);
            assert!((k[(a, b)] - dk).abs() < DIFF_TOL * scale, "K[{a}][{b}]");
            assert!((d[(a, b)] - dd).abs() < DIFF_TOL * scale, "D[{a}][{b}]");
        }
    }
    let still = [[0.0; 6]; 2];
    let f = element_force(&q, &still);
    for (c, fc) in f.iter().enumerate() {
        let v = |h| element().potential(&shifted2(&q, c, h));
        let grad = (v(H) - v(-H)) / (2.0 * H);
        assert!(
            (fc + grad).abs() < DIFF_TOL * scale,
            "Q[{c}] = {fc}, -dV/dq = {}",
            -grad
        );
    }
    let f = element_force(&q, &qd);
    for i in 0..3 {
        assert!((f[i] + f[6 + i]).abs() < 1e-9 * scale, "translation {i}");
    }
}

/// Along a two-body trajectory the element's work is the loss of its spring energy plus the
/// damper's dissipation `∫ -Σ c Δ̇² dt` (40-point Gauss-Legendre: exact to ~1e-14 relative,
/// `ENERGY_TOL` x 1e3 of the larger term), and the dissipation is negative.
#[test]
fn suspension_power_closes_its_energy_balance() {
    let t1 = 0.3;
    let (x, w) = gauss_legendre(40);
    let (mut work, mut dissipated) = (0.0, 0.0);
    for (x, w) in x.iter().zip(&w) {
        let t = 0.5 * t1 * (x + 1.0);
        let (q, qd) = two_bodies(t);
        let f = element_force(&q, &qd);
        let p: f64 = (0..12).map(|c| f[c] * qd[c / 6][c % 6]).sum();
        work += 0.5 * t1 * w * p;
        dissipated += 0.5 * t1 * w * element().damper_power(&qd);
    }
    let v0 = element().potential(&two_bodies(0.0).0);
    let v1 = element().potential(&two_bodies(t1).0);
    let scale = work.abs().max((v0 - v1).abs()).max(dissipated.abs());
    assert!(dissipated < 0.0, "dissipation {dissipated}");
    assert!(
        (work - (v0 - v1) - dissipated).abs() < ENERGY_TOL * 1e3 * scale,
        "work {work} against V0 - V1 = {} plus dissipation {dissipated}",
        v0 - v1
    );
}
