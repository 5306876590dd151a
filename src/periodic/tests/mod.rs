//! Tests of the Floquet and Hill engine on the reference problems of `reference`.
use std::f64::consts::PI;

use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};

use super::reference::*;
use super::*;
use crate::ode::Options;

mod hill_tests;
mod mathieu;

/// Sequential faer: at these sizes its Rayon parallelism is slower (see CRATES.md).
fn setup() {
    faer::set_global_parallelism(faer::Par::Seq);
}

/// Tight integration tolerances for reference values quoted to 1e-9 .. 1e-10.
fn tight() -> Options {
    Options::with_tol(1e-13, 1e-13)
}

/// Half the trace of the monodromy of `sys`.
fn half_trace<P: PeriodicSystem>(sys: &mut P) -> f64 {
    let m = monodromy(sys, &tight(), None).expect("monodromy failed");
    0.5 * (0..m.nrows()).map(|i| m[(i, i)]).sum::<f64>()
}

/// Distance between two exponents modulo $i\Omega$.
fn mod_distance(a: c64, b: c64, omega: f64) -> f64 {
    reduce_exponent(a - b, omega).norm()
}

/// Largest distance (mod $i\Omega$) from each of `got` to the nearest of `want`.
fn worst_match(got: &[c64], want: &[c64], omega: f64) -> f64 {
    got.iter()
        .map(|&g| {
            want.iter()
                .map(|&w| mod_distance(g, w, omega))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// A 4x4 matrix with eigenvalues -0.1 +- 2i and -0.5 +- 0.3i: a real block-diagonal form
/// conjugated by a fixed well-conditioned matrix. Returns (row-major A, eigenvalues).
fn constant_example() -> (Vec<f64>, [c64; 4]) {
    let d = Mat::from_fn(4, 4, |i, j| match (i, j) {
        (0, 0) | (1, 1) => -0.1,
        (0, 1) => 2.0,
        (1, 0) => -2.0,
        (2, 2) | (3, 3) => -0.5,
        (2, 3) => 0.3,
        (3, 2) => -0.3,
        _ => 0.0,
    });
    let p = Mat::from_fn(4, 4, |i, j| {
        if i == j {
            2.0
        } else {
            0.3 * (i as f64 - j as f64).sin()
        }
    });
    let pinv = p.partial_piv_lu().inverse();
    let a = &p * &d * &pinv;
    let rows = (0..16).map(|k| a[(k / 4, k % 4)]).collect();
    let ev = [
        c64::new(-0.1, 2.0),
        c64::new(-0.1, -2.0),
        c64::new(-0.5, 0.3),
        c64::new(-0.5, -0.3),
    ];
    (rows, ev)
}

#[test]
fn constant_system_exponents_are_eigenvalues_of_a() {
    setup();
    let (a, ev) = constant_example();
    // T = 1: Omega/2 = pi > 2, so the principal branch is the true one.
    let mut sys = Constant {
        n: 4,
        a: a.clone(),
        period: 1.0,
    };
    let m = monodromy(&mut sys, &tight(), None).unwrap();
    let fl = floquet(&m, 1.0, BranchRule::Principal).unwrap();
    // Exponents from exp(A T) to integration accuracy (rtol 1e-13): 1e-10.
    assert!(
        worst_match(&fl.exponents, &ev, 2.0 * PI) < 1e-10,
        "{:?}",
        fl.exponents
    );
    // T = 2: Omega/2 = pi/2 < 2 aliases the fast pair; the reference frequency restores it.
    let mut sys = Constant {
        n: 4,
        a,
        period: 2.0,
    };
    let m = monodromy(&mut sys, &tight(), None).unwrap();
    let fl = floquet(&m, 2.0, BranchRule::Principal).unwrap();
    assert!((fl.exponents[0].im.abs() - (PI - 2.0)).abs() < 1e-10);
    let fl = floquet(&m, 2.0, BranchRule::NearestFrequency(2.0)).unwrap();
    let fast: Vec<c64> = fl.exponents[..2].to_vec();
    // Compared without reduction (modulus 1e6): the branch itself must be right.
    assert!(worst_match(&fast, &ev[..2], 1e6) < 1e-10, "{fast:?}");
    assert!((fast[0] - fast[1].conj()).norm() < 1e-12);
    assert!((fl.damping_factor(0) - 0.1 / 0.1f64.hypot(2.0)).abs() < 1e-10);
    assert!((fl.frequency_hz(0) - 2.0 / (2.0 * PI)).abs() < 1e-10);
}

#[test]
fn eigenvectors_satisfy_defining_identity() {
    setup();
    let mut sys = CyclicChain {
        oscillators: 3,
        a: 2.0,
        q: 0.4,
        coupling: 0.3,
        ring_period: 3.0,
        interval: 3.0,
    };
    let m = monodromy(&mut sys, &tight(), None).unwrap();
    let fl = floquet(&m, 3.0, BranchRule::Principal).unwrap();
    let mc = Mat::from_fn(6, 6, |i, j| c64::new(m[(i, j)], 0.0));
    let norm_m = m.norm_l2();
    for j in 0..6 {
        let v = fl.vectors.col(j);
        let r = &mc * v - v * faer::Scale(fl.multipliers[j]);
        // Backward-stable eigensolver: residual ~ n eps ||M||; 1e-12 ||M|| is generous.
        assert!(
            r.norm_l2() < 1e-12 * norm_m,
            "mode {j}: residual {:e}",
            r.norm_l2()
        );
    }
    // Multipliers sorted by decreasing modulus.
    assert!(fl
        .multipliers
        .windows(2)
        .all(|w| w[0].norm() >= w[1].norm() - 1e-15));
}

#[test]
fn permutation_post_map_gives_s_times_phi() {
    setup();
    let mut sys = CyclicChain {
        oscillators: 3,
        a: 2.0,
        q: 0.4,
        coupling: 0.3,
        ring_period: 3.0,
        interval: 3.0,
    };
    let s = sys.shift_map();
    let phi = monodromy(&mut sys, &tight(), None).unwrap();
    let m = monodromy(&mut sys, &tight(), Some(&s)).unwrap();
    // A permutation only reorders rows: the products agree to rounding.
    assert!((&m - &s * &phi).norm_max() < 1e-15 * phi.norm_max());
    assert!((m[(0, 0)] - phi[(1, 0)]).abs() < 1e-15 * phi.norm_max());
}

#[test]
fn shift_symmetry_monodromy_power_equals_full_period() {
    setup();
    let n = 4;
    let full = CyclicChain {
        oscillators: n,
        a: 1.5,
        q: 0.5,
        coupling: 0.2,
        ring_period: 2.0,
        interval: 2.0,
    };
    let mut part = CyclicChain {
        interval: 2.0 / n as f64,
        ..full
    };
    let r = part.shift_map();
    let m_part = monodromy(&mut part, &tight(), Some(&r)).unwrap();
    let m_full = monodromy(&mut full.clone(), &tight(), None).unwrap();
    let mut power = Mat::<f64>::identity(2 * n, 2 * n);
    for _ in 0..n {
        power = &m_part * &power;
    }
    // (R Phi(T/N))^N = Phi(T): agreement to integration accuracy, 1e-10 relative.
    let err = (&power - &m_full).norm_max() / m_full.norm_max();
    assert!(err < 1e-10, "relative error {err:e}");
}

#[test]
fn zero_multiplier_is_an_error() {
    setup();
    let m = Mat::from_fn(2, 2, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 });
    let res = floquet(&m, 1.0, BranchRule::Principal);
    assert!(
        matches!(res, Err(PeriodicError::ZeroMultiplier { index: 1, .. })),
        "{res:?}"
    );
}

#[test]
fn damping_factor_matches_log_decrement() {
    setup();
    let lam = c64::new(-0.3, 5.0);
    let delta = 0.3 * 2.0 * PI / 5.0;
    let expect = delta / (4.0 * PI.powi(2) + delta * delta).sqrt();
    assert!((damping_factor(lam) - expect).abs() < 1e-15);
    assert_eq!(damping_factor(c64::new(0.0, 0.0)), 0.0);
}
