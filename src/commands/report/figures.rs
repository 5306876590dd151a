//! The steps of the report's own figures: forces (Figure 6), the time-domain runs (Figures 7-10
//! and 12-15) and damping against speed (Figure 11), each returning its [`Section`].

use super::reference::{diff, reference, rel, Key};
use super::studies::{hill_ladder, method_name, Plan, RunSpec, FAST_RUN, SLOW_RUN, TD_OFFSET_M};
use super::{range_text, span_text, ReportCases, Section};
use crate::commands::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::forces::{forces_figure, ripple_figure};
use maglev_damping::figures::stability::damping_figure;
use maglev_damping::figures::timedomain::{
    forces_figure as td_forces, motion_figure, power_figure, waveforms_figure, RunLabel,
};
use maglev_damping::model::Maglev;
use maglev_damping::report::{CsvTable, CsvValue};
use maglev_damping::stability::curve::{critical_speeds, stability_curve, Method, StabilityPoint};
use maglev_damping::steady::{equilibrium_gap, force_curve, steady_spectral};
use maglev_damping::timedomain::{
    damping_estimate, simulate, time_domain_zeta_in, DampingEstimate, Run, SimSpec,
};

/// The introduction of the page, from the report case.
pub(super) fn intro(two: &Case) -> String {
    let (m, g) = (&two.magnets, &two.guideway);
    format!(
        "Reproduction of the Argonne report on magnetic damping in EDS maglev (two {} m x {} m \
superconducting magnets of {} kA-turn over {} m x {} m loop coils, Table 1). The pole pitch, \
which the report does not state, is {} m; see ARCHITECTURE.md for this choice and \
examples/pole_pitch_study.rs for how the numbers move with it. A correct model may differ from a \
1990s report with unstated parameters; differences are explained in the issue notes, never tuned away.",
        m.length_m,
        m.width_m,
        m.mmf_a / 1e3,
        g.coil_length_m,
        g.coil_width_m,
        m.pole_pitch_m
    )
}

/// Figure 6: time-averaged forces at the Figure 6 gap; the coil time constants, the lift and
/// lift/drag rows.
pub(super) fn forces_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let gap = plan.force_gap;
    let m2 = Maglev::from_case(&c.two);
    let forces = force_curve(&m2, &plan.force_speeds, gap);
    let mut s = Section::default();
    let command = format!(
        "maglev-damping forces {} --speeds {} --gap {gap}",
        c.two.name,
        range_text(&plan.force_speeds)
    );
    let cm = gap * 100.0;
    s.figure(
        "forces",
        forces_figure(&forces, &c.two.name),
        &format!(
            "Report Figure 6: time-averaged lift, drag and lift/drag against speed at a {cm} cm gap, two SCMs (Table 1, pole pitch {} m, coil coupling on).",
            c.two.magnets.pole_pitch_m,
        ),
        &command,
    );
    s.figure(
        "ripple",
        ripple_figure(&forces, &c.two.name),
        &format!("Force ripple: peak-to-peak and first harmonic of lift and drag over one coil period against speed, % of the mean, {cm} cm gap, two SCMs."),
        &command,
    );
    let at = |v: f64| steady_spectral(&m2, v, gap);
    for (key, case) in [
        (Key::CoilTimeConstant, &c.two),
        (Key::CoilTimeConstant04, &c.c04),
    ] {
        let r = reference(key);
        let tau = Maglev::from_case(case).guideway.time_constant() * 1e3;
        s.row(
            &format!(
                "coil time constant L/R, {} m coil",
                case.guideway.coil_length_m
            ),
            &r.stated_in_full(),
            format!("{tau:.2} {}", r.unit),
            rel(tau, r.value),
        );
    }
    let lift = reference(Key::Lift);
    for (v, stated) in [
        (lift.speed_m_s, lift.stated_in_full()),
        (FAST_RUN.speed_m_s, lift.stated.to_string()),
    ] {
        s.row(
            &format!("lift at {cm} cm gap, {v} m/s"),
            &stated,
            format!("{:.1} {}", at(v).mean_lift() / 1e3, lift.unit),
            String::from("-"),
        );
    }
    let ld = reference(Key::LiftToDrag);
    let ld_max = forces
        .iter()
        .map(|r| r.lift_to_drag)
        .fold(f64::MIN, f64::max);
    let top = at(ld.speed_m_s);
    s.row(
        &format!("maximum lift/drag ({} m/s)", span_text(&plan.force_speeds)),
        ld.stated,
        format!(
            "{ld_max:.1} ({:.1} at {} m/s)",
            top.mean_lift() / top.mean_drag(),
            ld.speed_m_s
        ),
        String::from("range-dependent"),
    );
    Ok(s)
}

/// A finished run with its damped-sinusoid fit.
struct FittedRun {
    spec: RunSpec,
    case: String,
    run: Run,
    fit: Option<DampingEstimate>,
}

impl FittedRun {
    fn simulate(m: &Maglev, case: &Case, spec: RunSpec, scale: f64) -> Result<FittedRun, AppError> {
        let spec = RunSpec {
            distance_m: spec.distance_m * scale,
            ..spec
        };
        let v = spec.speed_m_s;
        let sim = SimSpec::new(m, v, spec.initial_gap_m, spec.distance_m / v);
        let run = simulate(m, &sim, &mut |_, _| {}).map_err(|e| {
            AppError::Failed(format!(
                "report: the time-domain run of {} at {v} m/s: {e}",
                case.name
            ))
        })?;
        let fit = damping_estimate(m, &run);
        Ok(FittedRun {
            spec,
            case: case.name.clone(),
            run,
            fit,
        })
    }

    fn label(&self) -> RunLabel {
        RunLabel::of(&self.run, &self.case)
    }

    fn zeta(&self) -> f64 {
        self.fit.as_ref().map_or(f64::NAN, |e| e.zeta)
    }

    /// The `simulate` command of this run.
    fn command(&self) -> String {
        let s = &self.spec;
        format!(
            "maglev-damping simulate {} --speed {} --initial-gap {} --distance {}",
            self.case, s.speed_m_s, s.initial_gap_m, s.distance_m
        )
    }
}

/// The four runs of the report: two SCMs at the slow and fast speeds, one SCM at the fast
/// speed, 0.4 m coils at the slow speed.
struct Runs {
    slow: FittedRun,
    fast: FittedRun,
    one: FittedRun,
    c04: FittedRun,
}

/// Figures 7-10 and 12-15: the runs, their figures and rows.
pub(super) fn time_domain_section(c: &ReportCases, plan: &Plan) -> Result<Section, AppError> {
    let (m2, k) = (Maglev::from_case(&c.two), plan.run_scale);
    let r = Runs {
        slow: FittedRun::simulate(&m2, &c.two, SLOW_RUN, k)?,
        fast: FittedRun::simulate(&m2, &c.two, FAST_RUN, k)?,
        one: FittedRun::simulate(&Maglev::from_case(&c.one), &c.one, FAST_RUN, k)?,
        c04: FittedRun::simulate(&Maglev::from_case(&c.c04), &c.c04, SLOW_RUN, k)?,
    };
    let mut s = Section::default();
    run_figures(&mut s, &r, c);
    run_rows(&mut s, &r, c);
    Ok(s)
}

fn run_figures(s: &mut Section, r: &Runs, c: &ReportCases) {
    let (slow, fast) = (&r.slow.spec, &r.fast.spec);
    let (v10, v25) = (slow.speed_m_s, fast.speed_m_s);
    let (l10, l04) = (r.slow.label(), r.c04.label());
    let coils = format!(
        "{} m coils (pitch {} m)",
        c.c04.guideway.coil_length_m,
        c.c04.coil_pitch_m()
    );
    let coils_short = format!("{} m coils", c.c04.guideway.coil_length_m);
    let (cmd10, cmd04) = (r.slow.command(), r.c04.command());
    s.figure(
        "fig07_motion_10ms",
        motion_figure(&r.slow.run, r.slow.fit.as_ref(), &l10),
        &format!(
            "Report Figure 7: gap and vertical speed against time, two SCMs at {v10} m/s from a {} m gap over {} m (steady start), with the fitted damped sinusoid.",
            slow.initial_gap_m,
            slow.distance_m,
        ),
        &cmd10,
    );
    s.figure(
        "fig08_forces_10ms",
        td_forces(&r.slow.run, &l10),
        &format!("Report Figure 8: lift and drag against time, two SCMs at {v10} m/s."),
        &cmd10,
    );
    s.figure(
        "fig09_power_10ms",
        power_figure(&r.slow.run, &l10),
        &format!("Report Figure 9: power waveforms (propulsion power holding the speed, vertical power f_z v_z, resistive power), two SCMs at {v10} m/s."),
        &cmd10,
    );
    s.figure(
        "fig10_waveforms_25ms",
        waveforms_figure(&r.fast.run, r.fast.fit.as_ref(), &r.fast.label()),
        &format!(
            "Report Figure 10: lift, gap and vertical speed, two SCMs at {v25} m/s from {:.2} m over {} m: the oscillation grows slowly (negative damping).",
            fast.initial_gap_m,
            fast.distance_m,
        ),
        &r.fast.command(),
    );
    s.figure(
        "fig12_one_scm_25ms",
        waveforms_figure(&r.one.run, r.one.fit.as_ref(), &r.one.label()),
        &format!(
            "Report Figure 12: one SCM ({} kg) at {v25} m/s from {:.2} m over {} m: the oscillation decays.",
            c.one.vehicle.mass_kg,
            fast.initial_gap_m,
            fast.distance_m,
        ),
        &r.one.command(),
    );
    s.figure(
        "fig13_forces_coil04",
        td_forces(&r.c04.run, &l04),
        &format!("Report Figure 13: lift and drag against time with {coils} at {v10} m/s: smaller coil-passing ripple."),
        &cmd04,
    );
    s.figure(
        "fig14_motion_coil04",
        motion_figure(&r.c04.run, r.c04.fit.as_ref(), &l04),
        &format!("Report Figure 14: gap and vertical speed with {coils_short} at {v10} m/s."),
        &cmd04,
    );
    s.figure(
        "fig15_power_coil04",
        power_figure(&r.c04.run, &l04),
        &format!("Report Figure 15: power waveforms with {coils_short} at {v10} m/s."),
        &cmd04,
    );
}

fn run_rows(s: &mut Section, r: &Runs, c: &ReportCases) {
    let fit = |f: fn(&DampingEstimate) -> f64| r.slow.fit.as_ref().map_or(f64::NAN, f);
    let (v10, v25) = (r.slow.spec.speed_m_s, r.fast.spec.speed_m_s);
    let head = format!("time domain, {v10} m/s");
    let gap = reference(Key::EquilibriumGap);
    s.row(
        &format!("{head}: final gap"),
        gap.stated,
        format!("{:.4} {} (fit z_eq)", fit(|e| e.equilibrium_gap), gap.unit),
        "-".into(),
    );
    let freq = reference(Key::HeaveFrequency);
    s.row(
        &format!("{head}: oscillation frequency"),
        &freq.stated_in_full(),
        format!("{:.3} {}", fit(|e| e.frequency_hz), freq.unit),
        "-".into(),
    );
    let vz = reference(Key::MaxVerticalSpeed);
    s.row(
        &format!("{head}: max vertical speed"),
        vz.stated,
        format!("{:.3} {}", r.slow.run.max_vertical_speed(), vz.unit),
        "-".into(),
    );
    let z10 = reference(Key::Zeta10);
    s.row(
        &format!("{head}: damping factor"),
        z10.stated,
        format!("{:.4}", r.slow.zeta()),
        diff(r.slow.zeta(), z10.value),
    );
    let z25 = reference(Key::Zeta25);
    s.row(
        &format!(
            "time domain, {v25} m/s from {:.2} m: damping factor",
            r.fast.spec.initial_gap_m
        ),
        &z25.stated_in_full(),
        format!("{:.4}", r.fast.zeta()),
        diff(r.fast.zeta(), z25.value),
    );
    s.row(
        &format!("time domain, one SCM at {v25} m/s"),
        reference(Key::OneScmRun).stated,
        format!("ζ = {:.4}", r.one.zeta()),
        "-".into(),
    );
    let z04 = reference(Key::Zeta10Coil04);
    s.row(
        &format!(
            "time domain, {} m coils at {v10} m/s: damping factor",
            c.c04.guideway.coil_length_m
        ),
        z04.stated,
        format!("{:.4}", r.c04.zeta()),
        diff(r.c04.zeta(), z04.value),
    );
    let all = [&r.slow, &r.fast, &r.one, &r.c04];
    let worst = all
        .iter()
        .map(|r| r.run.energy.relative_residual().abs())
        .fold(0.0, f64::max);
    s.row(
        &format!("time domain: energy balance residual ({} runs)", all.len()),
        "-",
        format!("{worst:.1e} (largest, relative to dissipated energy)"),
        "-".into(),
    );
}

/// The Figure 11 curves: Floquet for the three cases, the critical speeds of two SCMs, and the
/// Hill and time-domain markers.
struct Curves {
    two: Vec<StabilityPoint>,
    one: Vec<StabilityPoint>,
    c04: Vec<StabilityPoint>,
    critical: Vec<f64>,
    hill: Vec<(f64, f64)>,
    td_two: Vec<(f64, f64)>,
    td_one: Vec<(f64, f64)>,
}

impl Curves {
    fn compute(c: &ReportCases, plan: &Plan) -> Curves {
        let range = c.range();
        let curve = |m: &Maglev, speeds: &[f64], method| stability_curve(m, speeds, range, method);
        let (m2, m1) = (Maglev::from_case(&c.two), Maglev::from_case(&c.one));
        let two = curve(&m2, &plan.stability_speeds, Method::Floquet);
        let one = curve(&m1, &plan.stability_speeds, Method::Floquet);
        let c04 = curve(
            &Maglev::from_case(&c.c04),
            &plan.stability_speeds,
            Method::Floquet,
        );
        let critical = critical_speeds(&m2, &two, range, Method::Floquet);
        let hill = curve(&m2, &plan.hill_speeds, Method::Hill)
            .iter()
            .filter_map(|p| p.least_damped().map(|m| (p.speed_m_s, m.zeta)))
            .collect();
        let td = |m: &Maglev, speeds: &[f64]| -> Vec<(f64, f64)> {
            speeds
                .iter()
                .filter_map(|&v| {
                    time_domain_zeta_in(m, v, range, TD_OFFSET_M, plan.td_seconds)
                        .ok()
                        .flatten()
                        .map(|e| (v, e.zeta))
                })
                .collect()
        };
        Curves {
            td_two: td(&m2, &plan.td_two),
            td_one: td(&m1, &plan.td_one),
            two,
            one,
            c04,
            critical,
            hill,
        }
    }
}

/// The least-damped mode's ζ (or frequency, `f`) at speed `v` of a curve (NaN without one).
fn mode_at(
    pts: &[StabilityPoint],
    v: f64,
    f: fn(&maglev_damping::stability::modes::Mode) -> f64,
) -> f64 {
    pts.iter()
        .find(|p| p.speed_m_s == v)
        .and_then(|p| p.least_damped())
        .map_or(f64::NAN, f)
}

fn zeta_at(pts: &[StabilityPoint], v: f64) -> f64 {
    mode_at(pts, v, |m| m.zeta)
}

/// Figure 11: damping against speed, `stability.csv` and the rows of the stability curves.
/// Returns the critical speed of two SCMs (NaN without one) with the section.
pub(super) fn damping_section(c: &ReportCases, plan: &Plan) -> Result<(Section, f64), AppError> {
    let k = Curves::compute(c, plan);
    let mut s = Section {
        lead: true,
        ..Section::default()
    };
    let hill = method_name(Method::Hill);
    let offset_mm = TD_OFFSET_M * 1e3;
    let curves: Vec<(String, &[StabilityPoint])> = vec![
        ("two SCMs (Floquet)".into(), &k.two),
        ("one SCM (Floquet)".into(), &k.one),
        (
            format!(
                "two SCMs, {} m coils (Floquet)",
                c.c04.guideway.coil_length_m
            ),
            &k.c04,
        ),
    ];
    let markers = vec![
        (format!("two SCMs ({hill})"), k.hill.clone()),
        (
            format!("two SCMs (time domain, {offset_mm} mm offset)"),
            k.td_two.clone(),
        ),
        (
            format!("one SCM (time domain, {offset_mm} mm offset)"),
            k.td_one.clone(),
        ),
    ];
    let figure = damping_figure("Magnetic damping factor against speed", &curves, &markers);
    let hill_caption = format!("Hill (adaptive {})", hill_ladder());
    let checks: Vec<String> = plan.td_two.iter().map(|v| v.to_string()).collect();
    s.figure(
        "damping",
        figure,
        &format!(
            "Report Figure 11: damping factor of the heave mode against speed at the equilibrium gap of each speed: Floquet curves for one and two SCMs and for two SCMs over {} m coils; {} and time-domain fits ({} s runs from {offset_mm} mm above equilibrium) as markers.",
            c.c04.guideway.coil_length_m,
            hill_caption,
            plan.td_seconds,
        ),
        &format!(
            "maglev-damping stability <case> --speeds {} --method both --check-time-domain {}",
            range_text(&plan.stability_speeds),
            checks.join(","),
        ),
    );
    let table = stability_table(&[
        (&c.two.name, &k.two),
        (&c.one.name, &k.one),
        (&c.c04.name, &k.c04),
    ]);
    s.tables.push(("stability.csv", table));
    let critical = k.critical.first().copied().unwrap_or(f64::NAN);
    curve_rows(&mut s, c, &k, critical);
    along_curve_rows(&mut s, c, plan, &k);
    ripple_row(&mut s, c);
    Ok((s, critical))
}

/// The rows of the two-SCM curve at the report's speeds, and its critical speed `crit`.
fn curve_rows(s: &mut Section, c: &ReportCases, k: &Curves, crit: f64) {
    let two = &k.two;
    let gap = reference(Key::EquilibriumGap);
    let eq = equilibrium_gap(
        &Maglev::from_case(&c.two),
        gap.speed_m_s,
        c.range().0,
        c.range().1,
    )
    .gap()
    .unwrap_or(f64::NAN);
    s.row(
        &format!(
            "equilibrium gap at {} m/s (from {} m)",
            gap.speed_m_s, SLOW_RUN.initial_gap_m
        ),
        gap.stated,
        format!("{eq:.4} {}", gap.unit),
        rel(eq, gap.value),
    );
    let f = reference(Key::HeaveFrequency);
    let hz = mode_at(two, f.speed_m_s, |m| m.frequency_hz);
    s.row(
        &format!("heave frequency at {} m/s", f.speed_m_s),
        f.stated,
        format!("{hz:.3} {}", f.unit),
        rel(hz, f.value),
    );
    let z10 = reference(Key::Zeta10);
    let z = zeta_at(two, z10.speed_m_s);
    s.row(
        &format!("damping factor at {} m/s", z10.speed_m_s),
        z10.stated,
        format!("{z:.4}"),
        diff(z, z10.value),
    );
    let vc = reference(Key::CriticalSpeed);
    s.row(
        "critical speed (ζ = 0)",
        vc.stated,
        format!("{crit:.2} {}", vc.unit),
        format!("{} {}", diff(crit, vc.value), vc.unit),
    );
    let z25 = reference(Key::Zeta25);
    let z = zeta_at(two, z25.speed_m_s);
    s.row(
        &format!("damping factor at {} m/s", z25.speed_m_s),
        z25.stated,
        format!("{z:.4}"),
        diff(z, z25.value),
    );
}

/// The rows read along the curves: the most negative damping, the top speed, one SCM and the
/// 0.4 m coils.
fn along_curve_rows(s: &mut Section, c: &ReportCases, plan: &Plan, k: &Curves) {
    let two = &k.two;
    let (vmin, zmin) = two
        .iter()
        .filter_map(|p| p.least_damped().map(|m| (p.speed_m_s, m.zeta)))
        .fold((0.0, f64::MAX), |b, x| if x.1 < b.1 { x } else { b });
    let most = reference(Key::MostNegativeSpeed);
    s.row(
        "speed of most negative damping",
        most.stated,
        format!("{vmin:.0} {} (ζ = {zmin:.4})", most.unit),
        format!("{:+.0} {}", vmin - most.value, most.unit),
    );
    let top = plan.stability_speeds[plan.stability_speeds.len() - 1];
    s.row(
        &format!("damping at {top} m/s (tends to zero)"),
        reference(Key::HighSpeedZeta).stated,
        format!("{:.4}", zeta_at(two, top)),
        "-".into(),
    );
    let one_min = k
        .one
        .iter()
        .filter_map(|p| p.least_damped().map(|m| m.zeta))
        .fold(f64::MAX, f64::min);
    s.row(
        &format!(
            "one SCM, least ζ over {} m/s",
            span_text(&plan.stability_speeds)
        ),
        reference(Key::OneScmCurve).stated,
        format!("{one_min:.4}"),
        "-".into(),
    );
    let z04 = reference(Key::Zeta10Coil04);
    let z = zeta_at(&k.c04, z04.speed_m_s);
    s.row(
        &format!(
            "{} m coils, damping at {} m/s",
            c.c04.guideway.coil_length_m, z04.speed_m_s
        ),
        z04.stated,
        format!("{z:.4}"),
        diff(z, z04.value),
    );
}

/// Peak-to-peak lift ripple at the equilibrium gap, 0.5 m against 0.4 m coils.
fn ripple_row(s: &mut Section, c: &ReportCases) {
    let r = reference(Key::RippleCoil04);
    let v = r.speed_m_s;
    let ripple = |case: &Case| {
        let m = Maglev::from_case(case);
        let eq = equilibrium_gap(&m, v, c.range().0, c.range().1)
            .gap()
            .unwrap_or(f64::NAN);
        steady_spectral(&m, v, eq)
            .lift_ripple
            .peak_to_peak_over_mean
    };
    let (r05, r04) = (ripple(&c.two), ripple(&c.c04));
    s.row(
        &format!(
            "lift ripple at {v} m/s, {} m → {} m coils",
            c.two.guideway.coil_length_m, c.c04.guideway.coil_length_m
        ),
        r.stated,
        format!("{:.1} % → {:.1} % (peak-to-peak)", 100.0 * r05, 100.0 * r04),
        String::from("-"),
    );
}

fn stability_table(curves: &[(&str, &[StabilityPoint])]) -> CsvTable {
    let mut t = CsvTable::new([
        "case",
        "speed_m_s",
        "gap_m",
        "zeta",
        "frequency_hz",
        "method",
    ]);
    for (name, pts) in curves {
        for p in pts.iter() {
            let m = p.least_damped();
            t.push(vec![
                (*name).into(),
                p.speed_m_s.into(),
                p.gap_m.into(),
                m.map(|m| m.zeta).into(),
                m.map(|m| m.frequency_hz).into(),
                CsvValue::from("floquet"),
            ]);
        }
    }
    t
}
