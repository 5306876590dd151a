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

/// `x' = A(t) x` of a [`PeriodicSystem`] as an [`crate::ode::OdeSystem`], for sampling an
/// eigensolution within the period.
struct Flow<P>(P, Vec<f64>);

impl<P: PeriodicSystem> crate::ode::OdeSystem for Flow<P> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.0.dim();
        self.0.matrix(t, &mut self.1);
        for (i, d) in dydt.iter_mut().enumerate() {
            *d = (0..n).map(|j| self.1[i * n + j] * y[j]).sum();
        }
    }
}

/// The branch of multiplier `j` of `fl` from the harmonics of `y(t)` along its (real or
/// complex) eigensolution, 32 samples per period.
fn branch_of_mode(sys: DampedMathieu, fl: &Floquet, j: usize) -> Branch {
    let n = 32;
    let times: Vec<f64> = (0..n).map(|k| k as f64 * PI / n as f64).collect();
    let mut samples = vec![c64::new(0.0, 0.0); n];
    for part in 0..2 {
        let pick = |z: c64| if part == 0 { z.re } else { z.im };
        let mut y = [pick(fl.vectors[(0, j)]), pick(fl.vectors[(1, j)])];
        let mut flow = Flow(sys, vec![0.0; 4]);
        let mut k = 0;
        crate::ode::integrate(&mut flow, 0.0, &mut y, PI, &tight(), &times, |_, x| {
            samples[k] += if part == 0 {
                c64::new(x[0], 0.0)
            } else {
                c64::new(0.0, x[0])
            };
            k += 1;
        })
        .unwrap();
    }
    let l0 = fl.exponents[j];
    let c = periodic_part_harmonics(l0, PI, &samples, 8);
    branch_from_harmonics(l0, 2.0, &c, 1.0, Multiplier::of(fl.multipliers[j]))
}

/// Damped Mathieu (`q = 1`, `ζ = 0.1`) inside its first instability tongue (`a = 1`, between
/// the characteristic values `b1 = -0.110` and `a1 = 1.859`) and just outside it (`a = 2.1`).
/// With `y = e^{-ζt} u` the equation becomes the undamped Mathieu equation at `a - ζ²`, so the
/// multipliers are the undamped ones times `e^{-ζπ}` (closed form). Inside, the pair has
/// split onto the negative real axis (period doubling): both members real, their product
/// `e^{-2ζπ}`, the branch a parametric resonance at `Im λ = Ω/2 = 1`, and the least-damped
/// member `Re λ = ln|μ_max| / π` growing (a parametric instability). Outside: a complex pair of
/// modulus `e^{-ζπ}`, no parametric marker, `Im λ` near `sqrt(a)`.
#[test]
fn damped_mathieu_in_and_out_of_the_first_tongue() {
    setup();
    let (q, zeta) = (1.0, 0.1);
    for (a, inside) in [(1.0, true), (2.1, false)] {
        let sys = DampedMathieu { a, q, zeta };
        let md = monodromy(&mut sys.clone(), &tight(), None).unwrap();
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
            // Integration accuracy 1e-10 (as in damped_mathieu_scales_multipliers).
            assert!(
                (d - u * scale).norm() < 1e-10,
                "a = {a}: {d} vs {}",
                u * scale
            );
        }
        let prod = fd.multipliers[0] * fd.multipliers[1];
        assert!((prod - c64::new((-2.0 * zeta * PI).exp(), 0.0)).norm() < 1e-10);
        let least = branch_of_mode(sys, &fd, 0);
        if inside {
            for m in &fd.multipliers {
                assert!(m.im == 0.0 && m.re < 0.0, "a = {a}: {m} not split");
            }
            let (m0, m1) = (fd.multipliers[0].norm(), fd.multipliers[1].norm());
            assert!(m0 > 1.0 && m1 < 1.0, "{m0} {m1}");
            assert!(least.parametric && !least.ambiguous(), "{least:?}");
            assert!((least.lambda.im.abs() - 1.0).abs() < 1e-14, "{least:?}");
            assert!((least.lambda.re - m0.ln() / PI).abs() < 1e-12);
            assert!(least.lambda.re > 0.0, "a parametric instability");
        } else {
            assert!(fd.multipliers[0].im != 0.0);
            assert!((fd.multipliers[0].norm() - scale).abs() < 1e-10);
            assert!(!least.parametric && !least.ambiguous(), "{least:?}");
            let w = least.lambda.im.abs();
            assert!(
                (w - a.sqrt()).abs() < 0.3,
                "Im λ = {w}, sqrt(a) = {}",
                a.sqrt()
            );
        }
    }
}
