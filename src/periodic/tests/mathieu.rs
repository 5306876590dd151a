//! Mathieu, damped Mathieu and Meissner equations: known traces and multipliers.
use std::f64::consts::PI;

use super::*;

/// Root of `f` in `[lo, hi]` (sign change required) by the Illinois variant of regula falsi,
/// to `|hi - lo| < tol`; `None` without a sign change or after 200 iterations.
fn bracketed_root(
    mut f: impl FnMut(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    tol: f64,
) -> Option<f64> {
    let (mut flo, mut fhi) = (f(lo), f(hi));
    if flo * fhi > 0.0 {
        return None;
    }
    let mut side = 0;
    for _ in 0..200 {
        let x = (lo * fhi - hi * flo) / (fhi - flo);
        let fx = f(x);
        if fx * fhi > 0.0 {
            (hi, fhi) = (x, fx);
            if side == -1 {
                flo *= 0.5
            }
            side = -1;
        } else {
            (lo, flo) = (x, fx);
            if side == 1 {
                fhi *= 0.5
            }
            side = 1;
        }
        if (hi - lo).abs() < tol || fx == 0.0 {
            return Some(x);
        }
    }
    None
}

#[test]
fn mathieu_trace_is_plus_minus_one_at_characteristic_values() {
    setup();
    for cv in MATHIEU_Q1 {
        let h = half_trace(&mut Mathieu { a: cv.a, q: 1.0 });
        // Values are quoted to 9 decimals and |d(tr/2)/da| < 2 here: 1e-8 (brief, DESIGN.md).
        assert!((h - cv.half_trace).abs() < 1e-8, "{}: tr/2 = {h}", cv.name);
    }
}

#[test]
fn mathieu_characteristic_values_by_root_finding() {
    setup();
    for cv in MATHIEU_Q1 {
        let f = |a: f64| half_trace(&mut Mathieu { a, q: 1.0 }) - cv.half_trace;
        // Brackets of +-0.1 hold one sign change each (neighbours are >= 0.34 apart).
        let root = bracketed_root(f, cv.a - 0.1, cv.a + 0.1, 1e-12).expect("no root");
        assert!(
            (root - cv.a).abs() < 1e-8,
            "{}: root {root} vs {}",
            cv.name,
            cv.a
        );
    }
}

#[test]
fn mathieu_unstable_case() {
    setup();
    let (a, q, tr_half, re_lambda) = MATHIEU_UNSTABLE;
    let mut sys = Mathieu { a, q };
    let m = monodromy(&mut sys, &tight(), None).unwrap();
    assert!((0.5 * (m[(0, 0)] + m[(1, 1)]) - tr_half).abs() < 1e-9);
    let fl = floquet(&m, PI, BranchRule::Principal).unwrap();
    // Reference quoted to 10 decimals: 1e-9.
    assert!(
        (fl.exponents[0].re - re_lambda).abs() < 1e-9,
        "{:?}",
        fl.exponents
    );
    assert!((fl.exponents[1].re + re_lambda).abs() < 1e-9);
    // Negative real multipliers: Im lambda = Omega/2 = 1.
    assert!((fl.exponents[0].im.abs() - 1.0).abs() < 1e-9);
}

#[test]
fn damped_mathieu_scales_multipliers() {
    setup();
    let (a, q, zeta) = (2.5, 1.0, 0.1);
    let md = monodromy(&mut DampedMathieu { a, q, zeta }, &tight(), None).unwrap();
    let mu = monodromy(
        &mut Mathieu {
            a: a - zeta * zeta,
            q,
        },
        &tight(),
        None,
    )
    .unwrap();
    let fd = floquet(&md, PI, BranchRule::Principal).unwrap();
    let fu = floquet(&mu, PI, BranchRule::Principal).unwrap();
    let scale = (-zeta * PI).exp();
    for (d, u) in fd.multipliers.iter().zip(&fu.multipliers) {
        // Same ordering (by Im, since the moduli tie); integration accuracy 1e-10.
        assert!((d - u * scale).norm() < 1e-10, "{d} vs {}", u * scale);
    }
    let det = md[(0, 0)] * md[(1, 1)] - md[(0, 1)] * md[(1, 0)];
    // Liouville: det M = exp(int tr A) = exp(-2 zeta pi), to 1e-10.
    assert!((det - (-2.0 * zeta * PI).exp()).abs() < 1e-10, "det {det}");
    assert!((fd.exponents[0].re + zeta).abs() < 1e-10);
}

#[test]
fn meissner_trace_matches_closed_form() {
    setup();
    // Stable, unstable and a case with a negative stiffness phase (c- = a - b < 0).
    for (a, b) in [(1.3, 0.4), (1.0, 0.5), (0.6, 0.9), (4.2, 1.7)] {
        let h = half_trace(&mut Meissner { a, b });
        let exact = meissner_half_trace(a, b);
        // Piecewise-smooth integration between breakpoints: 1e-10 relative to max(1, |tr|).
        assert!(
            (h - exact).abs() < 1e-10 * exact.abs().max(1.0),
            "({a}, {b}): {h} vs {exact}"
        );
    }
}
