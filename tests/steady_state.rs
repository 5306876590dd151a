//! The electromagnetic core end to end: coil electrics, the two steady-state routes, the
//! energy balance, the closed-form single loop, the equilibrium gap, and the report's Figure 6.

use maglev_damping::case::{Case, COIL_04_CASE_TOML, ONE_SCM_CASE_TOML};
use maglev_damping::model::Maglev;
use maglev_damping::steady::spectral::solve_pulse;
use maglev_damping::steady::{equilibrium_gap, steady_spectral, steady_window, Equilibrium};

fn two_scm() -> Maglev {
    Maglev::from_case(&Case::default_case())
}

#[test]
fn coil_time_constants_match_the_report() {
    // Report: 0.0877 s (Figure 11 caption) for the 0.5 m coil, 82 ms for the 0.4 m coil.
    // Convention: dimensions at the conductor centre line, square conductor (GMD 0.44705 side).
    let tau = two_scm().guideway.time_constant();
    assert!((tau / 0.0877 - 1.0).abs() < 0.01, "0.5 m coil: {tau}");
    let coil04 = Maglev::from_case(&Case::from_toml_str(COIL_04_CASE_TOML, "c").unwrap());
    let tau = coil04.guideway.time_constant();
    assert!((tau / 0.082 - 1.0).abs() < 0.015, "0.4 m coil: {tau}");
    // Geometry: R = perimeter / (sigma A) exactly.
    let r = two_scm().guideway.resistance;
    assert!((r - 2.0 / (3e7 * 80e-4)).abs() < 1e-18);
}

#[test]
fn neighbour_mutuals_are_negative_and_decay() {
    let g = two_scm().guideway;
    let l = &g.neighbour_mutuals;
    assert!(l.len() >= 5);
    // Coplanar loops side by side: flux of one returns through the other, so L_m < 0, and
    // |L_m| falls monotonically (dipole-like m^-3 far away).
    assert!(l.iter().all(|&x| x < 0.0));
    assert!(l.windows(2).all(|w| w[1].abs() < w[0].abs()));
    let ratio = l[l.len() - 1] / l[l.len() - 2];
    let m = l.len() as f64;
    assert!(
        (ratio - ((m - 1.0) / m).powi(3)).abs() < 0.05,
        "far decay {ratio}"
    );
}

/// Relative difference.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn spectral_and_window_routes_agree() {
    // Independent solvers of the same model (FFT on a long ring vs exact modal integration of a
    // moving window): they agree to the window tolerance (1e-9 in squared flux) up to the
    // truncations of each, measured < 1e-8; 1e-7 leaves margin.
    const TOL: f64 = 1e-7;
    for model in [two_scm(), two_scm().without_coupling()] {
        for v in [5.0, 25.0, 60.0] {
            let s = steady_spectral(&model, v, 0.2);
            let w = steady_window(&model, v, 0.2);
            assert!(
                rel(s.mean_lift(), w.mean_lift()) < TOL,
                "lift {v}: {} {}",
                s.mean_lift(),
                w.mean_lift()
            );
            assert!(
                rel(s.mean_drag(), w.mean_drag()) < TOL,
                "drag {v}: {} {}",
                s.mean_drag(),
                w.mean_drag()
            );
            for (a, b) in s.lift.iter().zip(&w.lift) {
                assert!((a - b).abs() < TOL * s.mean_lift(), "lift waveform {v}");
            }
            for (a, b) in s.lift_ripple.harmonics.iter().zip(&w.lift_ripple.harmonics) {
                assert!((a - b).abs() < 1e-6, "lift harmonics {v}: {a} {b}");
            }
        }
    }
}

#[test]
fn mean_drag_power_equals_resistive_power() {
    // Energy: the stored magnetic energy is periodic, so F_d v = mean sum R i^2. Both routes
    // close it to round-off of the sums (1e-12 spectral) or their truncation (1e-9 window).
    let model = two_scm();
    for v in [3.0, 10.0, 40.0, 100.0] {
        assert!(steady_spectral(&model, v, 0.15).energy_residual().abs() < 1e-12);
        assert!(steady_window(&model, v, 0.15).energy_residual().abs() < 1e-9);
    }
}

#[test]
fn single_loop_over_a_sinusoidal_flux_matches_the_closed_form() {
    // One loop, Ψ(x, z) = Ψ0 cos(k x) e^{-k z} (a field obeying Laplace's equation), x = v t.
    // Closed form: lift = k ω² L Ψ² / (2 (R² + ω² L²)), drag = k ω R Ψ² / (2 (R² + ω² L²)),
    // so lift / drag = ω L / R, with Ψ = Ψ0 e^{-kz}, ω = k v.
    let (r, l, psi0, lambda, v, z) = (8.3e-6, 7.3e-7, 0.05, 1.2, 17.0, 0.2);
    let k = 2.0 * std::f64::consts::PI / lambda;
    let omega = k * v;
    let psi = psi0 * (-k * z).exp();
    let n = 240;
    let dt = lambda / v / n as f64;
    let t = |s: usize| s as f64 * dt;
    let emf: Vec<f64> = (0..n).map(|s| v * k * psi * (omega * t(s)).sin()).collect();
    let g = solve_pulse(&emf, dt, r, |_| l);
    let lift = (0..n)
        .map(|s| g[s] * (-k * psi * (omega * t(s)).cos()))
        .sum::<f64>()
        / n as f64;
    let drag = -(0..n)
        .map(|s| g[s] * (-k * psi * (omega * t(s)).sin()))
        .sum::<f64>()
        / n as f64;
    let den = 2.0 * (r * r + omega * omega * l * l);
    // Tolerance 1e-9: the discrete Fourier solve is exact for a single harmonic; what remains is
    // the round-off of the FFT (1e-15) amplified by ωL/R ~ 1e4.
    assert!(rel(lift, k * omega * omega * l * psi * psi / den) < 1e-9);
    assert!(rel(drag, k * omega * r * psi * psi / den) < 1e-9);
    assert!(rel(lift / drag, omega * l / r) < 1e-9);
}

#[test]
fn report_figure6_two_scms_at_20_cm() {
    // Report: lift on the two magnets at a 20 cm gap exceeds 50 kN above 20 m/s; the maximum
    // lift/drag ratio is about 30. Ours (pole pitch 1.8 m, coupling on), pinned to 1e-6
    // relative (the agreement of the two independent routes is 1e-7).
    let model = two_scm();
    let pinned = [
        (20.0, 47_995.6, 6_619.137_7),
        (25.0, 51_159.382, 5_672.238_5),
        (100.0, 0.0, 0.0),
    ];
    for (v, lift, drag) in pinned.iter().take(2) {
        let s = steady_spectral(&model, *v, 0.2);
        assert!(
            rel(s.mean_lift(), *lift) < 1e-6,
            "lift at {v}: {}",
            s.mean_lift()
        );
        assert!(
            rel(s.mean_drag(), *drag) < 1e-6,
            "drag at {v}: {}",
            s.mean_drag()
        );
    }
    // Shape: lift rises and drag falls with speed above the drag peak.
    let s = |v| steady_spectral(&model, v, 0.2);
    assert!(s(30.0).mean_lift() > 50e3 && s(25.0).mean_lift() > 50e3 && s(20.0).mean_lift() < 50e3);
    let ld = s(pinned[2].0).lift_to_drag();
    assert!(ld > 25.0 && ld < 45.0, "lift/drag at 100 m/s {ld}");
}

#[test]
fn equilibrium_gap_balances_the_weight() {
    let case = Case::default_case();
    let model = Maglev::from_case(&case);
    let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
    for v in [10.0, 25.0] {
        let eq = equilibrium_gap(&model, v, lo, hi);
        let Equilibrium::Found { gap, stiffness } = eq else {
            panic!("no equilibrium at {v}: {eq:?}")
        };
        let lift = steady_spectral(&model, v, gap).mean_lift();
        // Gap tolerance 1e-10 m times the stiffness (~1e6 N/m) bounds the force error at 1e-4 N.
        assert!((lift - model.vehicle.weight()).abs() < 1e-3, "{v}: {lift}");
        assert!(stiffness > 0.0);
    }
    // At walking pace the lift cannot carry 6 t at any gap in range: an outcome, not a crash.
    assert!(matches!(
        equilibrium_gap(&model, 0.5, lo, hi),
        Equilibrium::LiftBelowWeight { .. }
    ));
    // One SCM, 3000 kg: an equilibrium exists at 25 m/s.
    let one = Maglev::from_case(&Case::from_toml_str(ONE_SCM_CASE_TOML, "o").unwrap());
    assert!(equilibrium_gap(&one, 25.0, lo, hi).gap().is_some());
}

/// `guideway.close_conductors`: the neighbour mutuals averaged over the 8.94 cm square
/// sections (bars model of `network::close`). The nearest neighbour (1.06 cm of clear gap) is
/// -61.763 nH against -60.254 nH between the centre lines (the module's value, measured there
/// against a 1e-13 rule; 1e-6 relative here covers its 1e-10 quadrature target with room); far
/// apart the average tends to the filament as `1 + 2 (a/D)²` (sixth neighbour, D = 3.6 m:
/// 1.23e-3; within 10 % of it, the next term being `O((a/D)⁴)` and the loop's finite size).
/// Its effect on ζ (Floquet = Hill to 1e-6 with it, as without): +2.7e-4 at 10 m/s, +7.8e-5
/// at 18 m/s, +2.6e-5 at 25 m/s, the critical speed 13.96 -> 14.00 m/s (README); bounded
/// here by 1e-3, a tenth of the ζ scale, so a change of model that moved it more would fail.
#[test]
fn close_conductor_mutuals_average_the_sections() {
    use maglev_damping::stability::curve::{stability_point, Method};
    let filament = Case::default_case();
    let mut close = filament.clone();
    close.guideway.close_conductors = true;
    let (mf, mc) = (Maglev::from_case(&filament), Maglev::from_case(&close));
    let (lf, lc) = (
        &mf.guideway.neighbour_mutuals,
        &mc.guideway.neighbour_mutuals,
    );
    assert!(rel(lf[0], -60.254e-9) < 1e-4, "{}", lf[0]);
    assert!(rel(lc[0], -61.763e-9) < 1e-4, "{}", lc[0]);
    let a = filament.guideway.conductor_area_m2.sqrt();
    let d = 6.0 * mf.guideway.pitch;
    let expected = 2.0 * (a / d).powi(2);
    let ratio = lc[5] / lf[5] - 1.0;
    assert!(
        (ratio - expected).abs() < 0.1 * expected,
        "{ratio:e} vs {expected:e}"
    );
    assert_eq!(mc.guideway.self_inductance, mf.guideway.self_inductance);
    let range = (filament.operating.gap_min_m, filament.operating.gap_max_m);
    let zeta = |m: &Maglev, v: f64, method: Method| {
        stability_point(m, v, range, method)
            .least_damped()
            .expect("modes")
            .zeta
    };
    for v in [10.0, 18.0, 25.0] {
        let (zf, zc) = (zeta(&mf, v, Method::Floquet), zeta(&mc, v, Method::Floquet));
        assert!((zc - zeta(&mc, v, Method::Hill)).abs() < 1e-6, "{v}");
        assert!((zc - zf).abs() < 1e-3 && zc != zf, "{v}: {zf} -> {zc}");
    }
}
