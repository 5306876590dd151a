//! Damping factors below 5 m/s, where the heave frequency meets half the coil-passing
//! frequency `Ω/2 = π v / p` (issue 15): the branch of `Im λ` from the eigenfunction, the
//! least-damped member of a split pair, and the routes' agreement.
//!
//! The report's two-SCM case: `Ω/2` crosses the heave frequency (~2.9 Hz) near 3.5 m/s, a
//! period-doubling tongue (real negative multipliers); below 2.6 m/s the heave frequency
//! (~4 Hz) meets `Ω` (second tongue, real positive multipliers).

use maglev_damping::case::Case;
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{
    route_differences, stability_curve, stability_point, Method, ROUTE_AGREEMENT,
};
use maglev_damping::stability::modes::Mode;
use maglev_damping::timedomain::{time_domain_zeta_in, SimError};

const RANGE: (f64, f64) = (0.05, 0.5);

fn two_scm() -> Maglev {
    Maglev::from_case(&Case::default_case())
}

fn heave(model: &Maglev, v: f64, method: Method) -> Mode {
    let p = stability_point(model, v, RANGE, method);
    p.least_damped()
        .unwrap_or_else(|| panic!("{v} m/s: {p:?}"))
        .clone()
}

/// 2.8 m/s: heave at 3.70 Hz, above Ω/2 = 2.33 Hz. The principal branch (or the copy nearest
/// the 2.32 Hz quasi-static frequency) would give 0.97 Hz and ζ = 0.62; the eigenfunction's
/// harmonics give 3.70 Hz on both routes, which then agree to ROUTE_AGREEMENT.
#[test]
fn heave_above_half_the_coil_frequency_takes_the_physical_branch() {
    let model = two_scm();
    let (f, h) = (
        heave(&model, 2.8, Method::Floquet),
        heave(&model, 2.8, Method::Hill),
    );
    for m in [&f, &h] {
        assert!((m.frequency_hz - 3.697).abs() < 1e-3, "{m:?}");
        assert!(!m.ambiguous && !m.parametric_resonance, "{m:?}");
    }
    assert!(
        (f.zeta - h.zeta).abs() < ROUTE_AGREEMENT,
        "{} vs {}",
        f.zeta,
        h.zeta
    );
    assert!((f.zeta - 0.2039).abs() < 1e-3, "{f:?}");
}

/// 3.5 m/s: inside the period-doubling tongue. Both routes report the least-damped member
/// (ζ = 0.2104 at exactly Ω/2 = 2.9167 Hz; the other member has ζ = 0.2636) marked as a
/// parametric resonance, stable (|μ| < 1), and agree.
#[test]
fn split_pair_reports_the_least_damped_member() {
    let model = two_scm();
    let half = 3.5 / (2.0 * model.guideway.pitch);
    for method in [Method::Floquet, Method::Hill] {
        let m = heave(&model, 3.5, method);
        assert!(
            m.parametric_resonance && !m.parametric_instability,
            "{method:?}: {m:?}"
        );
        assert!(
            (m.frequency_hz - half).abs() < 1e-6 * half,
            "{method:?}: {m:?}"
        );
        assert!((m.zeta - 0.2104).abs() < 1e-3, "{method:?}: {m:?}");
        assert_eq!(m.tag(), "parametric_resonance");
    }
    let (f, h) = (
        heave(&model, 3.5, Method::Floquet),
        heave(&model, 3.5, Method::Hill),
    );
    assert!(
        (f.zeta - h.zeta).abs() < ROUTE_AGREEMENT,
        "{} vs {}",
        f.zeta,
        h.zeta
    );
}

/// 2-5 m/s in steps of 0.1: every point agrees to ROUTE_AGREEMENT or is flagged by
/// `route_differences`, and every flagged point is one whose Floquet mode is ambiguous (the
/// identification or the branch: the reason is in the mode). Measured: 1 flagged point of 31
/// (2.3 m/s, where a real mode and the heave pair share the heave energy).
#[test]
fn routes_agree_below_5_m_s_or_the_point_is_flagged() {
    let model = two_scm();
    let speeds: Vec<f64> = (0..=30).map(|i| 2.0 + 0.1 * i as f64).collect();
    let fl = stability_curve(&model, &speeds, RANGE, Method::Floquet);
    let hi = stability_curve(&model, &speeds, RANGE, Method::Hill);
    let flagged = route_differences(&fl, &hi);
    for d in &flagged {
        let p = fl.iter().find(|p| p.speed_m_s == d.speed_m_s).unwrap();
        let m = p.least_damped();
        assert!(
            m.is_none_or(|m| m.ambiguous && m.ambiguity.is_some()),
            "{} m/s differs ({}) without a flag on the Floquet mode: {m:?}",
            d.speed_m_s,
            d.reason
        );
    }
    assert!(
        flagged.len() <= 3,
        "{} of 31 points flagged: {flagged:?}",
        flagged.len()
    );
}

/// The time-domain fit at the Ω/2 crossing: either it resolves the frequency within the
/// periods and agrees with Floquet within its fit uncertainty, or it refuses with a message.
/// At 3.5 m/s (the mode at exactly Ω/2) it must refuse.
#[test]
fn time_domain_at_half_the_coil_frequency_refuses() {
    let model = two_scm();
    match time_domain_zeta_in(&model, 3.5, RANGE, 0.005, 4.0) {
        Err(SimError::FrequencyUnresolved { reason, .. }) => {
            assert!(reason.to_string().contains("Floquet"), "{reason}");
        }
        other => panic!("3.5 m/s accepted: {other:?}"),
    }
}

/// The Floquet route skips the eigenfunction of an obvious heave branch
/// (`BranchSearch::WhereNeeded`, `OBVIOUS_BRANCH`): the modes are the same as with every
/// eigenfunction integrated, at speeds from below Ω/2 crossings to 60 m/s (two SCMs) and on
/// 1.2 m coils (whose Ω/2 crossing is near 5.5 m/s).
#[test]
fn skipping_obvious_branches_changes_no_mode() {
    use maglev_damping::stability::floquet::{floquet_modes_with, BranchSearch, MONODROMY_TOL};
    use maglev_damping::stability::linear::LinearModel;
    use maglev_damping::steady::{equilibrium_gap, Equilibrium};
    let long = Case::default_case()
        .with_field("guideway.coil_length_m", 1.2)
        .unwrap();
    for (model, speeds) in [
        (two_scm(), vec![2.5, 3.0, 4.0, 5.0, 8.0, 15.0, 30.0, 60.0]),
        (
            Maglev::from_case(&long),
            vec![4.0, 5.0, 5.5, 6.0, 7.0, 10.0, 20.0],
        ),
    ] {
        for v in speeds {
            let Equilibrium::Found { gap, stiffness } =
                equilibrium_gap(&model, v, RANGE.0, RANGE.1)
            else {
                continue;
            };
            let w = (stiffness / model.vehicle.mass).sqrt();
            let lin = LinearModel::new(&model, v, gap);
            let all = floquet_modes_with(&lin, w, MONODROMY_TOL, BranchSearch::Always).unwrap();
            let some =
                floquet_modes_with(&lin, w, MONODROMY_TOL, BranchSearch::WhereNeeded).unwrap();
            let (a, b) = (&all.modes[0], &some.modes[0]);
            assert_eq!(a.exponent_im, b.exponent_im, "{v} m/s");
            assert_eq!(a.zeta, b.zeta, "{v} m/s");
            assert_eq!(a.parametric_resonance, b.parametric_resonance, "{v} m/s");
            // The skipped harmonics were clear: no ambiguity lost.
            assert!(!a.ambiguous || b.ambiguous, "{v} m/s: {a:?}");
        }
    }
}

fn one_scm() -> Maglev {
    let case = Case::from_toml_str(maglev_damping::case::ONE_SCM_CASE_TOML, "one").unwrap();
    Maglev::from_case(&case)
}

fn long_coils() -> Maglev {
    let case = Case::default_case()
        .with_field("guideway.coil_length_m", 1.2)
        .unwrap();
    Maglev::from_case(&case)
}

/// One SCM at 2.5 and 2.6 m/s (closing note of session 4: routes differed without a flag).
/// Beside the complex heave root a real multiplier of another motion sits on the line
/// Im s = Ω (it holds 2 % and 26 % of the heave energy in its Floquet eigenvector, the complex
/// pair 60 % and 80 %). The Floquet route reports the complex pair (ζ 0.1952 and 0.2126); the
/// Hill route, which weighs no coil energy, reports the least-damped root on the line
/// (ζ 0.1529, 0.1271) and flags its mode with the rival root named, so the difference is
/// flagged with a reason. Both routes agree on the root values: the rival Hill names is the
/// Floquet mode's exponent (to 1e-4 in the 4-decimal text).
#[test]
fn a_rival_root_beside_the_hill_root_flags_the_mode() {
    let model = one_scm();
    for (v, zeta_floquet, zeta_hill) in [(2.5, 0.1952, 0.1529), (2.6, 0.2126, 0.1271)] {
        let (f, h) = (
            heave(&model, v, Method::Floquet),
            heave(&model, v, Method::Hill),
        );
        assert!((f.zeta - zeta_floquet).abs() < 1e-4, "{v}: {f:?}");
        assert!(!f.ambiguous && !f.parametric_resonance, "{v}: {f:?}");
        assert!((h.zeta - zeta_hill).abs() < 1e-4, "{v}: {h:?}");
        assert!(h.parametric_resonance && h.ambiguous, "{v}: {h:?}");
        let why = h.ambiguity.clone().unwrap();
        assert!(why.contains("not a split partner"), "{why}");
        // The rival named (to 4 decimals) is the Floquet mode's exponent.
        let text = why.split("s = ").nth(1).unwrap().split('i').next().unwrap();
        let cut = text.rfind(['+', '-']).unwrap();
        let (re, im): (f64, f64) = (text[..cut].parse().unwrap(), text[cut..].parse().unwrap());
        assert!(
            (re - f.exponent_re).abs() < 1e-4 && (im - f.exponent_im).abs() < 1e-4,
            "{v}: {re}{im:+}i against {f:?}"
        );
    }
}

/// 2-5 m/s in steps of 0.1 for the one-SCM case and 1.2 m coils (the two-SCM case above):
/// every point where the routes differ by more than ROUTE_AGREEMENT carries a reason in a
/// route's mode (ambiguous) or, where both report the same split pair, names the different
/// members (the Floquet route takes a split partner only with at least half of the matched
/// member's share, `modes::match_dofs`: 1.2 m coils at 3.0 m/s, where the Hill route reports
/// the less damped member, Re s = -3.5460 against -3.9778). Measured: one SCM 3 points
/// (2.4-2.6 m/s), 1.2 m coils 5 (2.3-2.6 and 3.0 m/s).
#[test]
fn every_route_difference_below_5_m_s_carries_a_reason() {
    let speeds: Vec<f64> = (0..=30).map(|i| 2.0 + 0.1 * i as f64).collect();
    for (name, model, most) in [("one SCM", one_scm(), 3), ("1.2 m coils", long_coils(), 5)] {
        let fl = stability_curve(&model, &speeds, RANGE, Method::Floquet);
        let hi = stability_curve(&model, &speeds, RANGE, Method::Hill);
        let flagged = route_differences(&fl, &hi);
        for d in &flagged {
            assert!(
                d.reason.contains("a route's mode is ambiguous")
                    || d.reason.contains("different members"),
                "{name}, {} m/s: {}",
                d.speed_m_s,
                d.reason
            );
        }
        assert!(flagged.len() <= most, "{name}: {flagged:?}");
    }
    let model = long_coils();
    let h = heave(&model, 3.0, Method::Hill);
    assert!(h.parametric_resonance, "{h:?}");
    assert!((h.exponent_re + 3.5460).abs() < 1e-3, "{h:?}");
}

/// 2.8 m/s: the heave mode (ζ 0.204 at 3.70 Hz, Floquet; σ = ζ|λ| = 4.7 /s) appears in the
/// period means as its alias |3.70 - 4.67| = 0.97 Hz and decays by e^-2.4 per half cycle of
/// it, so after the fit start (4 slowest coil time constants, 0.41 s) fewer than 3 crossings
/// of the mean are left. The estimate is refused with that reason (it was `Ok(None)`, shown as
/// "no oscillation to fit").
#[test]
fn time_domain_refuses_a_strongly_damped_mode_with_the_reason() {
    use maglev_damping::timedomain::dealias::Unresolved;
    let model = two_scm();
    match time_domain_zeta_in(&model, 2.8, RANGE, 0.005, 8.0) {
        Err(SimError::FrequencyUnresolved {
            reason:
                reason @ Unresolved::NoOscillation {
                    means, crossings, ..
                },
            ..
        }) => {
            assert!(crossings < 3 && means >= 8, "{reason}");
            let text = reason.to_string();
            assert!(text.contains("no oscillation left to fit"), "{text}");
        }
        other => panic!("2.8 m/s: {other:?}"),
    }
}
