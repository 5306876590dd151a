//! Hill's method against the Floquet route.
use std::f64::consts::PI;

use super::*;

/// Floquet exponents (principal branch) of the Mathieu equation.
fn mathieu_floquet(a: f64, q: f64) -> Vec<c64> {
    let m = monodromy(&mut Mathieu { a, q }, &tight(), None).unwrap();
    floquet(&m, PI, BranchRule::Principal).unwrap().exponents
}

#[test]
fn sampled_fourier_coefficients_are_exact_for_mathieu() {
    setup();
    let sys = Mathieu { a: 2.5, q: 1.0 };
    let exact = sys.series();
    let sampled = fourier_coefficients(&mut sys.clone(), 16, 3);
    for k in -3..=3_i64 {
        let diff = match exact.coeff(k) {
            Some(e) => (sampled.coeff(k).unwrap() - e).norm_max(),
            None => sampled.coeff(k).unwrap().norm_max(),
        };
        // A trigonometric polynomial of degree 1 is resolved exactly by 16 samples: rounding.
        assert!(diff < 1e-14, "k = {k}: {diff:e}");
    }
    let t = 0.7;
    let mut a = [0.0; 4];
    Mathieu { a: 2.5, q: 1.0 }.matrix(t, &mut a);
    let v = sampled.eval(t);
    assert!((v[(1, 0)].re - a[2]).abs() < 1e-14 && v[(1, 0)].im.abs() < 1e-14);
}

#[test]
fn hill_matches_floquet_for_mathieu_and_converges_in_k() {
    setup();
    for (a, q) in [(1.0, 0.2), (2.5, 1.0), (-0.3, 1.0)] {
        let want = mathieu_floquet(a, q);
        let series = fourier_coefficients(&mut Mathieu { a, q }, 64, 4);
        let mut errors = Vec::new();
        for k in [1, 2, 3, 4, 6, 8, 12, 16] {
            let h = hill(&series, k).unwrap();
            let got = h.central_exponents(2);
            assert_eq!(got.len(), 2);
            errors.push((k, worst_match(&got, &want, 2.0)));
        }
        // Spectral convergence: the error falls at least 1e4-fold from K = 1 to K = 6...
        assert!(
            errors[4].1 < 1e-4 * errors[0].1.max(1e-12),
            "({a}, {q}): {errors:?}"
        );
        // ...and from K = 6 on agrees with the monodromy route to 1e-11 (measured floor 5e-14,
        // set by the monodromy tolerance 1e-13; the brief asks for 1e-9 at K ~ 10-20).
        assert!(
            errors[4..].iter().all(|e| e.1 < 1e-11),
            "({a}, {q}): {errors:?}"
        );
    }
}

#[test]
fn hill_of_constant_system_is_exact_at_k0() {
    setup();
    let (a, ev) = constant_example();
    let mut sys = Constant {
        n: 4,
        a,
        period: 1.0,
    };
    let series = fourier_coefficients(&mut sys, 8, 2);
    let h = hill(&series, 0).unwrap();
    assert!(worst_match(&h.central_exponents(4), &ev, 2.0 * PI) < 1e-12);
    // With K > 0 the central copies are still exactly the eigenvalues of A.
    let h = hill(&series, 3).unwrap();
    assert!(worst_match(&h.central_exponents(4), &ev, 2.0 * PI) < 1e-12);
}

#[test]
fn hill_matches_floquet_for_coupled_chain() {
    setup();
    let mut sys = CyclicChain {
        oscillators: 2,
        a: 1.5,
        q: 0.3,
        coupling: 0.2,
        ring_period: PI,
        interval: PI,
    };
    let m = monodromy(&mut sys, &tight(), None).unwrap();
    let want = floquet(&m, PI, BranchRule::Principal).unwrap().exponents;
    let series = fourier_coefficients(&mut sys, 32, 3);
    let got = hill(&series, 12).unwrap().central_exponents(4);
    let err = worst_match(&got, &want, 2.0);
    // n = 4 with a smooth A: 1e-9 as for Mathieu.
    assert!(err < 1e-9, "{err:e}: {got:?} vs {want:?}");
}

#[test]
fn hill_matrix_has_the_documented_blocks() {
    setup();
    let series = Mathieu { a: 2.5, q: 1.0 }.series();
    let h = hill_matrix(&series, 2);
    assert_eq!(h.nrows(), 10);
    // Block (m, n) = (1, 1) sits at rows/cols 6..8: A_0 - i 1 Omega, Omega = 2.
    assert_eq!(h[(6, 6)], c64::new(0.0, -2.0));
    assert_eq!(h[(7, 6)], c64::new(-2.5, 0.0));
    // Block (m, n) = (1, 0): A_1 = [[0, 0], [q, 0]].
    assert_eq!(h[(7, 4)], c64::new(1.0, 0.0));
    assert_eq!(h[(7, 2)], c64::new(0.0, 0.0));
}
