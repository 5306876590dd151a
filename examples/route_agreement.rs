//! Floquet against Hill at every speed of 1:60:0.1 m/s for the report's two- and one-SCM
//! cases and the two-SCM case on 1.2 m coils (issue 15): the points where the least-damped ζ
//! differ by more than `ROUTE_AGREEMENT`, with the reason, and how many of them carry an
//! ambiguity flag on a route's mode.
//!
//! `cargo run --release --example route_agreement`
use maglev_damping::case::{Case, ONE_SCM_CASE_TOML};
use maglev_damping::model::Maglev;
use maglev_damping::stability::curve::{
    route_differences, stability_curve, Method, StabilityPoint, ROUTE_AGREEMENT,
};

fn main() {
    let two = Case::default_case();
    let one = Case::from_toml_str(ONE_SCM_CASE_TOML, "one-scm").expect("bundled case");
    let long = two
        .clone()
        .with_field("guideway.coil_length_m", 1.2)
        .expect("1.2 m coils");
    let speeds: Vec<f64> = (0..=590).map(|i| 1.0 + 0.1 * i as f64).collect();
    for (name, case) in [
        ("two SCMs", two),
        ("one SCM", one),
        ("two SCMs, 1.2 m coils", long),
    ] {
        let model = Maglev::from_case(&case);
        let range = (case.operating.gap_min_m, case.operating.gap_max_m);
        let t = std::time::Instant::now();
        let fl = stability_curve(&model, &speeds, range, Method::Floquet);
        let hi = stability_curve(&model, &speeds, range, Method::Hill);
        let with_modes = fl.iter().filter(|p| p.least_damped().is_some()).count();
        let flagged = route_differences(&fl, &hi);
        let mode_flag = |p: &StabilityPoint| p.least_damped().is_some_and(|m| m.ambiguous);
        let explained = flagged
            .iter()
            .filter(|d| {
                let at = |c: &[StabilityPoint]| {
                    c.iter()
                        .find(|p| p.speed_m_s == d.speed_m_s)
                        .is_some_and(mode_flag)
                };
                at(&fl) || at(&hi)
            })
            .count();
        let parametric = fl
            .iter()
            .filter(|p| p.least_damped().is_some_and(|m| m.parametric_resonance))
            .count();
        let max_ok = fl
            .iter()
            .zip(&hi)
            .filter(|(f, _)| !flagged.iter().any(|d| d.speed_m_s == f.speed_m_s))
            .filter_map(|(f, h)| Some((f.least_damped()?.zeta - h.least_damped()?.zeta).abs()))
            .fold(0.0, f64::max);
        println!(
            "{name}: {} speeds, {with_modes} with modes, {parametric} parametric (Floquet); {} differ by > {ROUTE_AGREEMENT:e} ({explained} with an ambiguous mode); largest difference elsewhere {max_ok:.2e}; {:.1} s",
            speeds.len(),
            flagged.len(),
            t.elapsed().as_secs_f64()
        );
        for d in &flagged {
            println!(
                "  {:.1} m/s: {} (ζ {:?} / {:?})",
                d.speed_m_s, d.reason, d.zeta_floquet, d.zeta_hill
            );
        }
    }
}
