//! `maglev-damping report [--out reports/]`: regenerate the study of the report on the embedded
//! cases: figures (SVG + PNG), `index.html` and `README.md` with the comparison table.

mod studies;
use studies::*;

use super::AppError;
use indicatif::ProgressBar;
use maglev_damping::case::{Case, COIL_04_CASE_TOML, DEFAULT_CASE_TOML, ONE_SCM_CASE_TOML};
use maglev_damping::figures::forces::{forces_figure, ripple_figure};
use maglev_damping::figures::report_page::{render_html, render_markdown, Comparison, FigureEntry};
use maglev_damping::figures::stability::damping_figure;
use maglev_damping::figures::timedomain::{
    forces_figure as td_forces, motion_figure, power_figure, waveforms_figure, RunLabel,
};
use maglev_damping::model::Maglev;
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{
    lock::remove_stale_temps, open_output_dir, prepare_output_dir, write_atomic, CsvTable, CsvValue,
};
use maglev_damping::stability::curve::{critical_speeds, stability_curve, Method, StabilityPoint};
use maglev_damping::steady::{equilibrium_gap, force_curve, steady_spectral};
use maglev_damping::timedomain::{
    damping_estimate, simulate, time_domain_zeta_in, DampingEstimate, Run, SimSpec,
};
use std::path::PathBuf;

/// Arguments of `report`.
#[derive(clap::Args)]
pub struct ReportArgs {
    /// Output folder.
    #[arg(long, default_value = "reports")]
    out: PathBuf,
    /// Reduced study for tests: the same files from coarser grids, fewer speeds and shorter
    /// time-domain runs (~10x faster; the numbers are not the report's).
    #[arg(long)]
    quick: bool,
}

fn case(text: &str, name: &str) -> Result<Case, AppError> {
    Ok(Case::from_toml_str(text, name)?)
}

/// Run `report`.
pub fn run(a: ReportArgs) -> Result<(), AppError> {
    let two = case(DEFAULT_CASE_TOML, "argonne-two-scm")?;
    let one = case(ONE_SCM_CASE_TOML, "argonne-one-scm")?;
    let c04 = case(COIL_04_CASE_TOML, "argonne-two-scm-coil-0.4m")?;
    let plan = Plan::new(a.quick);
    if a.out.exists() && !a.out.is_dir() {
        return Err(AppError::Input(format!(
            "--out {} is not allowed: it exists and is not a directory; give a folder (default reports)",
            a.out.display()
        )));
    }
    let (root, _lock) = open_output_dir(&a.out, "report")?;
    let fig_dir = prepare_output_dir(&root.join("figures"))?;
    remove_stale_temps(&fig_dir); // the lock on `root` covers its figures folder too
                                  // All files or none (issue 21 item 6): every file is written under a temporary name as its
                                  // part of the study finishes and renamed into place at the end, so a failure midway (a
                                  // full disk, a folder in the way) leaves the previous report as it was.
    let batch = OutputBatch::begin();
    let steps = 11;
    let bar = progress(steps);
    let start = std::time::Instant::now();
    let mut figures = Vec::new();
    let mut rows = Vec::new();

    // Figure 6: time-averaged forces at 20 cm.
    bar.set_message("forces (Figure 6)");
    let m2 = Maglev::from_case(&two);
    let forces = force_curve(&m2, &plan.force_speeds, 0.2);
    forces_figure(&forces, &two.name).write(&fig_dir.join("forces"))?;
    ripple_figure(&forces, &two.name).write(&fig_dir.join("ripple"))?;
    figures.push(FigureEntry::new("forces", "Report Figure 6: time-averaged lift, drag and lift/drag against speed at a 20 cm gap, two SCMs (Table 1, pole pitch 1.8 m, coil coupling on).", "maglev-damping forces argonne-two-scm --speeds 2:100:2 --gap 0.2"));
    figures.push(FigureEntry::new("ripple", "Force ripple: peak-to-peak and first harmonic of lift and drag over one coil period against speed, % of the mean, 20 cm gap, two SCMs.", "maglev-damping forces argonne-two-scm --speeds 2:100:2 --gap 0.2"));
    let at = |v: f64| steady_spectral(&m2, v, 0.2);
    let tau = m2.guideway.time_constant();
    let c04_model = Maglev::from_case(&c04);
    rows.push(Comparison::new(
        "coil time constant L/R, 0.5 m coil",
        "87.7 ms (88 ms)",
        format!("{:.2} ms", tau * 1e3),
        rel(tau, 0.0877),
    ));
    rows.push(Comparison::new(
        "coil time constant L/R, 0.4 m coil",
        "82 ms",
        format!("{:.2} ms", c04_model.guideway.time_constant() * 1e3),
        rel(c04_model.guideway.time_constant(), 0.082),
    ));
    rows.push(Comparison::new(
        "lift at 20 cm gap, 20 m/s",
        "> 50 kN above 20 m/s",
        format!("{:.1} kN", at(20.0).mean_lift() / 1e3),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "lift at 20 cm gap, 25 m/s",
        "> 50 kN",
        format!("{:.1} kN", at(25.0).mean_lift() / 1e3),
        String::from("-"),
    ));
    let ld_max = forces
        .iter()
        .map(|r| r.lift_to_drag)
        .fold(f64::MIN, f64::max);
    rows.push(Comparison::new(
        "maximum lift/drag (2-100 m/s)",
        "about 30",
        format!("{ld_max:.1} (28.5 at 80 m/s)"),
        String::from("range-dependent"),
    ));
    bar.inc(1);

    // Figure 11: damping against speed, one and two SCMs, and 0.4 m coils.
    bar.set_message("damping against speed (Figure 11)");
    let range = (two.operating.gap_min_m, two.operating.gap_max_m);
    let curve = |c: &Case| {
        stability_curve(
            &Maglev::from_case(c),
            &plan.stability_speeds,
            range,
            Method::Floquet,
        )
    };
    let (s2, s1, s04) = (curve(&two), curve(&one), curve(&c04));
    let critical = critical_speeds(&m2, &s2, range, Method::Floquet);
    bar.inc(1);
    bar.set_message("time-domain runs (Figures 7-10, 12-15)");
    let m1 = Maglev::from_case(&one);
    let run = |m: &Maglev,
               v: f64,
               z0: f64,
               distance: f64|
     -> Result<(Run, Option<DampingEstimate>), AppError> {
        let r = simulate(m, &SimSpec::new(m, v, z0, distance / v), &mut |_, _| {})
            .map_err(|e| AppError::Output(e.to_string()))?;
        let fit = damping_estimate(m, &r);
        Ok((r, fit))
    };
    let (d10, d25) = (58.0 * plan.run_scale, 120.0 * plan.run_scale);
    let (r10, f10) = run(&m2, 10.0, 0.16, d10)?;
    let (r25, f25) = run(&m2, 25.0, 0.20, d25)?;
    let (r1, f1) = run(&m1, 25.0, 0.20, d25)?;
    let (r04, f04) = run(&c04_model, 10.0, 0.16, d10)?;
    let l10 = RunLabel::of(&r10, &two.name);
    motion_figure(&r10, f10.as_ref(), &l10).write(&fig_dir.join("fig07_motion_10ms"))?;
    td_forces(&r10, &l10).write(&fig_dir.join("fig08_forces_10ms"))?;
    power_figure(&r10, &l10).write(&fig_dir.join("fig09_power_10ms"))?;
    waveforms_figure(&r25, f25.as_ref(), &RunLabel::of(&r25, &two.name))
        .write(&fig_dir.join("fig10_waveforms_25ms"))?;
    waveforms_figure(&r1, f1.as_ref(), &RunLabel::of(&r1, &one.name))
        .write(&fig_dir.join("fig12_one_scm_25ms"))?;
    let l04 = RunLabel::of(&r04, &c04.name);
    td_forces(&r04, &l04).write(&fig_dir.join("fig13_forces_coil04"))?;
    motion_figure(&r04, f04.as_ref(), &l04).write(&fig_dir.join("fig14_motion_coil04"))?;
    power_figure(&r04, &l04).write(&fig_dir.join("fig15_power_coil04"))?;
    let sim = |v: f64, z0: f64, d: f64| {
        format!("maglev-damping simulate {{case}} --speed {v} --initial-gap {z0} --distance {d}")
    };
    for (stem, cap, cmd) in [
        ("fig07_motion_10ms", format!("Report Figure 7: gap and vertical speed against time, two SCMs at 10 m/s from a 0.16 m gap over {d10} m (steady start), with the fitted damped sinusoid.").as_str(), sim(10.0, 0.16, d10).replace("{case}", "argonne-two-scm")),
        ("fig08_forces_10ms", "Report Figure 8: lift and drag against time, two SCMs at 10 m/s.", sim(10.0, 0.16, d10).replace("{case}", "argonne-two-scm")),
        ("fig09_power_10ms", "Report Figure 9: power waveforms (propulsion power holding the speed, vertical power f_z v_z, resistive power), two SCMs at 10 m/s.", sim(10.0, 0.16, d10).replace("{case}", "argonne-two-scm")),
        ("fig10_waveforms_25ms", format!("Report Figure 10: lift, gap and vertical speed, two SCMs at 25 m/s from 0.20 m over {d25} m: the oscillation grows slowly (negative damping).").as_str(), sim(25.0, 0.2, d25).replace("{case}", "argonne-two-scm")),
        ("fig12_one_scm_25ms", format!("Report Figure 12: one SCM (3000 kg) at 25 m/s from 0.20 m over {d25} m: the oscillation decays.").as_str(), sim(25.0, 0.2, d25).replace("{case}", "argonne-one-scm")),
        ("fig13_forces_coil04", "Report Figure 13: lift and drag against time with 0.4 m coils (pitch 0.5 m) at 10 m/s: smaller coil-passing ripple.", sim(10.0, 0.16, d10).replace("{case}", "argonne-two-scm-coil-0.4m")),
        ("fig14_motion_coil04", "Report Figure 14: gap and vertical speed with 0.4 m coils at 10 m/s.", sim(10.0, 0.16, d10).replace("{case}", "argonne-two-scm-coil-0.4m")),
        ("fig15_power_coil04", "Report Figure 15: power waveforms with 0.4 m coils at 10 m/s.", sim(10.0, 0.16, d10).replace("{case}", "argonne-two-scm-coil-0.4m")),
    ] {
        figures.push(FigureEntry::new(stem, cap, &cmd));
    }
    let zf = |f: &Option<DampingEstimate>| f.as_ref().map_or(f64::NAN, |e| e.zeta);
    rows.push(Comparison::new(
        "time domain, 10 m/s: final gap",
        "approaches 0.15 m",
        format!(
            "{:.4} m (fit z_eq)",
            f10.as_ref().map_or(f64::NAN, |e| e.equilibrium_gap)
        ),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "time domain, 10 m/s: oscillation frequency",
        "1.72 Hz (10 periods in 5.8 s)",
        format!(
            "{:.3} Hz",
            f10.as_ref().map_or(f64::NAN, |e| e.frequency_hz)
        ),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "time domain, 10 m/s: max vertical speed",
        "< 0.1 m/s",
        format!("{:.3} m/s", r10.max_vertical_speed()),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "time domain, 10 m/s: damping factor",
        "0.043",
        format!("{:.4}", zf(&f10)),
        diff(zf(&f10), 0.043),
    ));
    rows.push(Comparison::new(
        "time domain, 25 m/s from 0.20 m: damping factor",
        "-0.0015 (slowly growing)",
        format!("{:.4}", zf(&f25)),
        diff(zf(&f25), -0.0015),
    ));
    rows.push(Comparison::new(
        "time domain, one SCM at 25 m/s",
        "decays",
        format!("ζ = {:.4}", zf(&f1)),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "time domain, 0.4 m coils at 10 m/s: damping factor",
        "0.036",
        format!("{:.4}", zf(&f04)),
        diff(zf(&f04), 0.036),
    ));
    rows.push(Comparison::new(
        "time domain: energy balance residual (4 runs)",
        "-",
        format!(
            "{:.1e} (largest, relative to dissipated energy)",
            [&r10, &r25, &r1, &r04]
                .iter()
                .map(|r| r.energy.relative_residual().abs())
                .fold(0.0, f64::max)
        ),
        String::from("-"),
    ));
    bar.inc(1);

    bar.set_message("Hill and time-domain points on Figure 11");
    let hill = stability_curve(&m2, &plan.hill_speeds, range, Method::Hill);
    let hill_pts: Vec<(f64, f64)> = hill
        .iter()
        .filter_map(|p| p.least_damped().map(|m| (p.speed_m_s, m.zeta)))
        .collect();
    let td_pts: Vec<(f64, f64)> = plan
        .td_two
        .iter()
        .filter_map(|&v| {
            time_domain_zeta_in(&m2, v, range, 0.005, plan.td_seconds)
                .ok()
                .flatten()
                .map(|e| (v, e.zeta))
        })
        .collect();
    let td_one: Vec<(f64, f64)> = plan
        .td_one
        .iter()
        .filter_map(|&v| {
            time_domain_zeta_in(&m1, v, range, 0.005, plan.td_seconds)
                .ok()
                .flatten()
                .map(|e| (v, e.zeta))
        })
        .collect();
    bar.inc(1);
    let curves: Vec<(String, &[StabilityPoint])> = vec![
        ("two SCMs (Floquet)".into(), &s2),
        ("one SCM (Floquet)".into(), &s1),
        ("two SCMs, 0.4 m coils (Floquet)".into(), &s04),
    ];
    let markers = vec![
        ("two SCMs (Hill, K = 2-4)".to_string(), hill_pts),
        ("two SCMs (time domain, 5 mm offset)".to_string(), td_pts),
        ("one SCM (time domain, 5 mm offset)".to_string(), td_one),
    ];
    damping_figure("Magnetic damping factor against speed", &curves, &markers)
        .write(&fig_dir.join("damping"))?;
    figures.insert(0, FigureEntry::new("damping", "Report Figure 11: damping factor of the heave mode against speed at the equilibrium gap of each speed: Floquet curves for one and two SCMs and for two SCMs over 0.4 m coils; Hill (adaptive K = 2-4) and time-domain fits (8 s runs from 5 mm above equilibrium) as markers.", "maglev-damping stability <case> --speeds 5:60:1 --method both --check-time-domain 10,18,25,40"));
    stability_table(&[(&two.name, &s2), (&one.name, &s1), (&c04.name, &s04)])
        .write(&root.join("stability.csv"))?;
    let zeta_at = |pts: &[StabilityPoint], v: f64| {
        pts.iter()
            .find(|p| p.speed_m_s == v)
            .and_then(|p| p.least_damped())
            .map_or(f64::NAN, |m| m.zeta)
    };
    let freq_at = |pts: &[StabilityPoint], v: f64| {
        pts.iter()
            .find(|p| p.speed_m_s == v)
            .and_then(|p| p.least_damped())
            .map_or(f64::NAN, |m| m.frequency_hz)
    };
    let eq10 = equilibrium_gap(&m2, 10.0, range.0, range.1)
        .gap()
        .unwrap_or(f64::NAN);
    rows.push(Comparison::new(
        "equilibrium gap at 10 m/s (from 0.16 m)",
        "approaches 0.15 m",
        format!("{eq10:.4} m"),
        rel(eq10, 0.15),
    ));
    rows.push(Comparison::new(
        "heave frequency at 10 m/s",
        "1.72 Hz",
        format!("{:.3} Hz", freq_at(&s2, 10.0)),
        rel(freq_at(&s2, 10.0), 1.72),
    ));
    rows.push(Comparison::new(
        "damping factor at 10 m/s",
        "0.043",
        format!("{:.4}", zeta_at(&s2, 10.0)),
        diff(zeta_at(&s2, 10.0), 0.043),
    ));
    let crit = critical.first().copied().unwrap_or(f64::NAN);
    rows.push(Comparison::new(
        "critical speed (ζ = 0)",
        "about 18 m/s",
        format!("{crit:.2} m/s"),
        format!("{} m/s", diff(crit, 18.0)),
    ));
    rows.push(Comparison::new(
        "damping factor at 25 m/s",
        "-0.0015",
        format!("{:.4}", zeta_at(&s2, 25.0)),
        diff(zeta_at(&s2, 25.0), -0.0015),
    ));
    let (vmin, zmin) = s2
        .iter()
        .filter_map(|p| p.least_damped().map(|m| (p.speed_m_s, m.zeta)))
        .fold((0.0, f64::MAX), |b, x| if x.1 < b.1 { x } else { b });
    rows.push(Comparison::new(
        "speed of most negative damping",
        "about 25 m/s",
        format!("{vmin:.0} m/s (ζ = {zmin:.4})"),
        format!("{:+.0} m/s", vmin - 25.0),
    ));
    rows.push(Comparison::new(
        "damping at 60 m/s (tends to zero)",
        "approaches zero",
        format!("{:.4}", zeta_at(&s2, 60.0)),
        String::from("-"),
    ));
    let one_min = s1
        .iter()
        .filter_map(|p| p.least_damped().map(|m| m.zeta))
        .fold(f64::MAX, f64::min);
    rows.push(Comparison::new(
        "one SCM, least ζ over 5-60 m/s",
        "never negative",
        format!("{one_min:.4}"),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "0.4 m coils, damping at 10 m/s",
        "0.036",
        format!("{:.4}", zeta_at(&s04, 10.0)),
        diff(zeta_at(&s04, 10.0), 0.036),
    ));
    let r05 = steady_spectral(&m2, 10.0, eq10)
        .lift_ripple
        .peak_to_peak_over_mean;
    let eq04 = equilibrium_gap(&c04_model, 10.0, range.0, range.1)
        .gap()
        .unwrap_or(f64::NAN);
    let r04 = steady_spectral(&c04_model, 10.0, eq04)
        .lift_ripple
        .peak_to_peak_over_mean;
    rows.push(Comparison::new(
        "lift ripple at 10 m/s, 0.5 m → 0.4 m coils",
        "reduced substantially",
        format!("{:.1} % → {:.1} % (peak-to-peak)", 100.0 * r05, 100.0 * r04),
        String::from("-"),
    ));
    bar.inc(1);

    bar.set_message("pole-pitch sensitivity");
    let study = pole_pitch_study(&two, range, &plan.pole_pitches)?;
    study.figure().write(&fig_dir.join("pole_pitch"))?;
    figures.push(FigureEntry::new("pole_pitch", "Pole-pitch sensitivity: how the report's damping numbers move with the unstated pole pitch and with the coil-to-coil coupling: ζ at 10 and 25 m/s (Hill, adaptive K = 2-4, at the equilibrium gap) and the critical speed (root of ζ = 0), two SCMs.", "maglev-damping stability argonne-two-scm --method hill (with magnets.pole_pitch_m and guideway.coupling varied)"));
    for (tau, z10, z25, vc) in study
        .rows
        .iter()
        .filter(|r| r.0 == 1.8 || r.0 == 2.1 || r.0 == 2.4)
    {
        rows.push(Comparison::new(
            &format!("pole pitch {tau} m (coupling on): ζ(10), ζ(25), critical speed"),
            "0.043, -0.0015, ~18 m/s",
            format!("{z10:.4}, {z25:.4}, {vc:.2} m/s"),
            String::from("sensitivity"),
        ));
    }
    bar.inc(1);

    bar.set_message("stability map over speed and pole pitch");
    let map = stability_map(&two, &plan)?;
    map.write(&root, &fig_dir)?;
    let (pitch_lo, pitch_hi) = (
        plan.map_pitches[0],
        plan.map_pitches[plan.map_pitches.len() - 1],
    );
    let step = plan.map_speeds[1] - plan.map_speeds[0];
    figures.push(FigureEntry::new(
        "stability_map",
        &format!(
            "Stability map: damping factor ζ of the least-damped mode (heave) over speed {v0}-{v1} m/s (step {step} m/s) and pole pitch {pitch_lo}-{pitch_hi} m (step {dp} m), two SCMs (report Table 1, coupling on), {method}, at the equilibrium gap of every point ({n} points). Black: the ζ = 0 contour interpolated on the grid; green: the critical speed root-found at every pole pitch. Pole pitch range: the 1.5 m magnets need a pitch above 1.5 m plus a cryostat clearance (0.1 m at 1.6 m; the report geometry, 1.8 m, leaves 0.3 m).",
            v0 = plan.map_speeds[0],
            v1 = plan.map_speeds[plan.map_speeds.len() - 1],
            dp = plan.map_pitches[1] - plan.map_pitches[0],
            method = method_name(plan.map_method),
            n = map.rows.len(),
        ),
        &format!(
            "maglev-damping map argonne-two-scm --speeds {}:{}:{step} --vary magnets.pole_pitch_m={pitch_lo}:{pitch_hi}:{} --method {}",
            plan.map_speeds[0],
            plan.map_speeds[plan.map_speeds.len() - 1],
            plan.map_pitches[1] - plan.map_pitches[0],
            format!("{:?}", plan.map_method).to_lowercase()
        ),
    ));
    let from_map = map.from_grid.first().copied().unwrap_or(f64::NAN);
    rows.push(Comparison::new(
        &format!("critical speed at pole pitch 1.8 m read from the map (cubic interpolation along its {step} m/s speed axis)"),
        "about 18 m/s",
        format!("{from_map:.4} m/s (stability root {crit:.4} m/s)"),
        format!("{:+.1e} m/s against the root", from_map - crit),
    ));
    let (t0, v0, t1, v1) = map.ends();
    rows.push(Comparison::new(
        &format!("critical speed over pole pitch {t0}-{t1} m (map, root-found per pitch)"),
        "about 18 m/s",
        format!("{v0:.2} m/s at {t0} m to {v1:.2} m/s at {t1} m"),
        String::from("sensitivity"),
    ));
    bar.inc(1);

    bar.set_message("low-speed map over speed and coil length");
    let low = low_speed_map(&two, &plan)?;
    low.write(&root, &fig_dir)?;
    let n = low.counts();
    let axis = |v: &[f64]| (v[0], v[v.len() - 1], v[1] - v[0]);
    let ((v0, v1, dv), (l0, l1, dl)) = (axis(&plan.low_speeds), axis(&plan.low_lengths));
    let (dv, dl) = (
        maglev_damping::report::csv::format_f64((dv * 1e6).round() / 1e6),
        maglev_damping::report::csv::format_f64((dl * 1e6).round() / 1e6),
    );
    figures.push(FigureEntry::new(
        "low_speed_map",
        &format!(
            "Low speeds, parametric resonance: damping factor ζ of the heave mode over speed {v0}-{v1} m/s (step {dv} m/s) and coil length {l0}-{l1} m (step {dl} m), two SCMs, at the equilibrium gap of every point ({points} points), {method}. The coil spacing is held at the case's 0.1 m, so the coil pitch is p = coil length + 0.1 m and the coil-passing frequency Ω = 2π v / p. The passing coils make the linearised motion periodic, so a mode's frequency is defined only modulo Ω: the program takes the copy whose harmonic carries the most energy in the mode's eigenfunction. Where the heave frequency meets Ω/2 (blue line, the Floquet heave frequency against Ω/2 interpolated linearly along speed) the heave pair splits into two real negative multipliers: a period-doubling tongue, where the mode oscillates at exactly Ω/2 and the less damped member is reported (yellow markers: parametric resonance; it would be a parametric instability if it grew). Where it meets Ω (sky-blue line) a second tongue has real positive multipliers. Black markers: points flagged, either ambiguous (two harmonics or two eigenvalues hold comparable heave energy) or with Floquet and Hill differing by more than 1e-6 in ζ; low_speed_map.csv gives each one's reason (note). Colours stop at ζ = 0.3 (overdamped points, ζ = 1, are drawn at 0.3; the table keeps ζ). Grey hatched: no equilibrium in the gap range (at the lowest speeds the lift stays below the weight). Of {with_modes} points with modes, {parametric} are parametric resonances not flagged ({unstable} of all the parametric points grow: parametric instability, ζ < 0 at Ω/2) and {flagged} are flagged; Floquet and Hill differ at {differ} points, each with its reason in the note (an ambiguous mode, a split pair whose members the routes pick differently, or only the difference itself, a few 1e-6 on long coils), and elsewhere agree to {max_ok:.1e} in ζ.",
            points = n.points,
            method = low.spec.method.label(),
            with_modes = n.with_modes,
            parametric = n.parametric,
            unstable = n.unstable,
            flagged = n.flagged,
            differ = n.differ,
            max_ok = n.max_agreeing,
        ),
        &format!(
            "maglev-damping map argonne-two-scm --speeds {v0}:{v1}:{dv} --vary guideway.coil_length_m={l0}:{l1}:{dl} --method {}",
            low.spec.method.name()
        ),
    ));
    rows.push(Comparison::new(
        &format!("low speeds {v0}-{v1} m/s × coil length {l0}-{l1} m: Floquet against Hill (ζ to 1e-6)"),
        "- (the report starts at 5 m/s)",
        format!(
            "{} of {} points differ ({} flagged: ambiguous or differing; {} parametric resonances, {} parametric instability points); elsewhere within {:.1e}",
            n.differ, n.with_modes, n.flagged, n.parametric, n.unstable, n.max_agreeing
        ),
        String::from("-"),
    ));
    bar.inc(1);

    bar.set_message("design optimisation");
    let opt = optimisation(&two, &plan)?;
    opt.write(&root, &fig_dir)?;
    let best = opt.result.best.as_ref();
    let bx = best.map_or(vec![f64::NAN; 2], |b| b.x.clone());
    let bf = best.map_or(f64::NAN, |b| b.objective);
    let gbest = opt.grid.best.as_ref();
    let gf = gbest.map_or(f64::NAN, |b| b.objective);
    figures.push(FigureEntry::new(
        "optimize_landscape",
        &format!(
            "Design optimisation: ripple objective (root-sum-square of the first 4 harmonics of lift and drag, % of the mean) over pole pitch 1.5-2.4 m × coil length 0.3-0.6 m (coil spacing held at 0.1 m, so the coil pitch is the coil length + 0.1 m), two SCMs at 10 m/s and the report design's equilibrium gap {:.1} mm, lift ≥ weight; on a {n} × {n} grid, with the paths of the sequential convex programming (Clarabel subproblems, trust region) from {starts} starts and its optimum: pole pitch {:.3} m, coil length {:.3} m, objective {:.2} % ({} steady states against {} for the grid, whose best is {:.2} %).",
            opt.gap * 1e3,
            bx[0],
            bx[1],
            100.0 * bf,
            opt.result.steady_states,
            opt.grid.steady_states,
            100.0 * gf,
            n = opt.grid.x.len(),
            starts = opt.result.runs.len(),
        ),
        &format!(
            "maglev-damping optimize argonne-two-scm --vary magnets.pole_pitch_m=1.5:2.4 --vary guideway.coil_length_m=0.3:0.6 --speeds 10 --starts {} --landscape {}",
            plan.opt_starts, plan.opt_landscape
        ),
    ));
    figures.push(FigureEntry::new(
        "optimize_waveforms",
        "Lift and drag over one coil period at 10 m/s: the report design (pole pitch 1.8 m, 0.5 m coils) against the least-ripple design of the optimisation, at the same gap.",
        "maglev-damping optimize argonne-two-scm --vary magnets.pole_pitch_m=1.5:2.4 --vary guideway.coil_length_m=0.3:0.6 --speeds 10",
    ));
    rows.push(Comparison::new(
        "least-ripple design at 10 m/s (pole pitch, coil length)",
        "- (the report compares 0.5 m and 0.4 m coils)",
        format!("{:.3} m, {:.3} m", bx[0], bx[1]),
        String::from("-"),
    ));
    rows.push(Comparison::new(
        "ripple objective: report design → optimum (grid best)",
        "-",
        format!(
            "{:.2} % → {:.2} % ({:.2} %)",
            100.0
                * opt
                    .result
                    .runs
                    .first()
                    .and_then(|r| r.start.as_ref())
                    .map_or(f64::NAN, |e| e.objective),
            100.0 * bf,
            100.0 * gf
        ),
        format!("{:+.2} % optimum against the grid", 100.0 * (bf / gf - 1.0)),
    ));
    rows.push(Comparison::new(
        "lift / drag ripple p-p at 10 m/s: report design → optimum",
        "reduced substantially by 0.4 m coils",
        format!(
            "{:.1} % / {:.1} % → {:.1} % / {:.1} %",
            100.0 * opt.start_ripple.0,
            100.0 * opt.start_ripple.1,
            100.0 * opt.best_ripple.0,
            100.0 * opt.best_ripple.1
        ),
        String::from("-"),
    ));
    bar.inc(1);

    bar.set_message("pages");
    write_atomic(
        &root.join("index.html"),
        render_html(&figures, &rows, plan.quick).as_bytes(),
    )?;
    write_atomic(
        &root.join("README.md"),
        render_markdown(&figures, &rows, plan.quick).as_bytes(),
    )?;
    batch.commit()?;
    bar.inc(2);
    bar.finish_and_clear();
    eprintln!(
        "report written to {} in {:.1} s (stability map: {} points in {:.1} s, {:.0} points/s)",
        root.display(),
        start.elapsed().as_secs_f64(),
        map.rows.len(),
        map.seconds,
        map.rows.len() as f64 / map.seconds.max(1e-9)
    );
    Ok(())
}

fn rel(ours: f64, theirs: f64) -> String {
    format!("{:+.1} %", 100.0 * (ours / theirs - 1.0))
}

fn diff(ours: f64, theirs: f64) -> String {
    format!("{:+.4}", ours - theirs)
}

fn progress(steps: u64) -> ProgressBar {
    super::progress_bar(steps, "{bar:30} {pos}/{len} {msg} [{elapsed}]")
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
