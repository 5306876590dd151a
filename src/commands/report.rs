//! `maglev-damping report [--out reports/]`: regenerate the study of the report on the embedded
//! cases: figures (SVG + PNG), `index.html` and `README.md` with the comparison table.

use super::AppError;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use maglev_damping::case::{Case, COIL_04_CASE_TOML, DEFAULT_CASE_TOML, ONE_SCM_CASE_TOML};
use maglev_damping::figures::forces::{forces_figure, ripple_figure};
use maglev_damping::figures::map::{zeta_grid, zeta_map};
use maglev_damping::figures::optimize::{landscape_figure, waveform_figure};
use maglev_damping::figures::report_page::{render_html, render_markdown, Comparison, FigureEntry};
use maglev_damping::figures::stability::damping_figure;
use maglev_damping::figures::timedomain::{
    forces_figure as td_forces, motion_figure, power_figure, waveforms_figure, RunLabel,
};
use maglev_damping::model::Maglev;
use maglev_damping::optimize::evaluate::design_states;
use maglev_damping::optimize::{
    grid_search, optimize, DesignField, GridResult, OptimizeError, OptimizeResult, Problem,
    Settings,
};
use maglev_damping::report::{prepare_output_dir, write_atomic, CsvTable, CsvValue};
use maglev_damping::stability::curve::{critical_speeds, stability_curve, Method, StabilityPoint};
use maglev_damping::steady::{equilibrium_gap, force_curve, steady_spectral};
use maglev_damping::sweep::{
    build_models, critical_speeds_of_map, grid_zero_crossings, run_points, Axis, CriticalSpeed,
    GridSpec, PointRow,
};
use maglev_damping::timedomain::{
    damping_estimate, simulate, time_domain_zeta, DampingEstimate, Run, SimSpec,
};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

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
    let root = prepare_output_dir(&a.out)?;
    let fig_dir = prepare_output_dir(&root.join("figures"))?;
    let steps = 10;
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
            time_domain_zeta(&m2, v, 0.005, plan.td_seconds)
                .ok()
                .flatten()
                .map(|e| (v, e.zeta))
        })
        .collect();
    let td_one: Vec<(f64, f64)> = plan
        .td_one
        .iter()
        .filter_map(|&v| {
            time_domain_zeta(&m1, v, 0.005, plan.td_seconds)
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
    let bar = ProgressBar::new(steps);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar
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

/// ζ(10 m/s), ζ(25 m/s) and the critical speed against the pole pitch, coupling on and off.
struct PolePitchStudy {
    /// (pole pitch, ζ(10), ζ(25), critical speed), coupling on.
    rows: Vec<(f64, f64, f64, f64)>,
    /// The same with the coupling off.
    uncoupled: Vec<(f64, f64, f64, f64)>,
}

const POLE_PITCHES: [f64; 7] = [1.5, 1.65, 1.8, 1.95, 2.1, 2.25, 2.4];

fn pole_pitch_study(
    base: &Case,
    range: (f64, f64),
    pitches: &[f64],
) -> Result<PolePitchStudy, AppError> {
    use maglev_damping::quadrature::brent_root;
    use maglev_damping::stability::curve::stability_point;
    use rayon::prelude::*;
    let configs: Vec<(f64, bool)> = pitches
        .iter()
        .flat_map(|&t| [(t, true), (t, false)])
        .collect();
    let cases = configs
        .iter()
        .map(|&(tau, coupling)| {
            let mut c = base.with_field("magnets.pole_pitch_m", tau)?;
            c.guideway.coupling = coupling;
            Ok(c)
        })
        .collect::<Result<Vec<Case>, AppError>>()?;
    let results: Vec<(f64, f64, f64, f64)> = cases
        .par_iter()
        .zip(&configs)
        .map(|(c, &(tau, _))| {
            let m = Maglev::from_case(c);
            let z = |v: f64| {
                stability_point(&m, v, range, Method::Hill)
                    .least_damped()
                    .map_or(f64::NAN, |x| x.zeta)
            };
            let vc = brent_root(z, 6.0, 30.0, 1e-3).unwrap_or(f64::NAN);
            (tau, z(10.0), z(25.0), vc)
        })
        .collect();
    let (on, off): (Vec<_>, Vec<_>) = results.iter().zip(&configs).partition(|(_, c)| c.1);
    Ok(PolePitchStudy {
        rows: on.into_iter().map(|x| *x.0).collect(),
        uncoupled: off.into_iter().map(|x| *x.0).collect(),
    })
}

impl PolePitchStudy {
    fn figure(&self) -> maglev_damping::report::Stacked {
        use maglev_damping::report::{LineChart, Series, SeriesKind, Stacked};
        type Row = (f64, f64, f64, f64);
        let lo = self.rows.first().map_or(f64::NAN, |r| r.0);
        let hi = self.rows.last().map_or(f64::NAN, |r| r.0);
        // One panel per quantity: coupling on, coupling off and the report's value (its pole
        // pitch is unknown: a horizontal line).
        let panel = |y_label: &str, f: fn(&Row) -> f64, report: (&str, f64)| {
            let pts = |rows: &[Row]| rows.iter().map(|r| (r.0, f(r))).collect::<Vec<_>>();
            let mut c = LineChart::new("", "pole pitch τ_p (m)", y_label);
            c.series.push(
                Series::new("coupling on", pts(&self.rows), SeriesKind::LineMarkers).with_color(0),
            );
            c.series.push(
                Series::new(
                    "coupling off",
                    pts(&self.uncoupled),
                    SeriesKind::LineMarkers,
                )
                .with_color(1),
            );
            c.series
                .push(Series::line(report.0, vec![(lo, report.1), (hi, report.1)]).with_color(6));
            c
        };
        let mut z25 = panel(
            "ζ at 25 m/s (-)",
            |r| r.2,
            ("report, 25 m/s (-0.0015)", -0.0015),
        );
        z25.hlines = vec![0.0];
        Stacked {
            title: "Sensitivity to the unstated pole pitch, two SCMs".into(),
            panels: vec![
                panel(
                    "ζ at 10 m/s (-)",
                    |r| r.1,
                    ("report, 10 m/s (0.043)", 0.043),
                ),
                z25,
                panel(
                    "critical speed (m/s)",
                    |r| r.3,
                    ("report (about 18 m/s)", 18.0),
                ),
            ],
        }
    }
}

/// How much the report computes: the full study, or the reduced one of `--quick` (same files,
/// coarser grids and shorter runs; for tests of the pipeline and its determinism).
struct Plan {
    quick: bool,
    /// Speeds of the ζ-against-speed curves (Figure 11).
    stability_speeds: Vec<f64>,
    /// Speeds of the force curve (Figure 6).
    force_speeds: Vec<f64>,
    /// Speeds of the Hill markers and of the time-domain checks on Figure 11.
    hill_speeds: Vec<f64>,
    td_two: Vec<f64>,
    td_one: Vec<f64>,
    /// Length of each time-domain check (s).
    td_seconds: f64,
    /// Distance factor of the report's runs (1: the report's 58 m and 120 m).
    run_scale: f64,
    /// The stability map: speeds, pole pitches, route.
    map_speeds: Vec<f64>,
    map_pitches: Vec<f64>,
    map_method: Method,
    /// Pole pitches of the sensitivity figure.
    pole_pitches: Vec<f64>,
    /// The optimisation: starts and landscape points per axis.
    opt_starts: usize,
    opt_landscape: usize,
}

/// Pole pitch of the report geometry (m): the case's own value, on every pole-pitch grid.
const REPORT_POLE_PITCH: f64 = 1.8;

impl Plan {
    fn new(quick: bool) -> Plan {
        let range = |a: i32, b: i32, step: i32, scale: f64| -> Vec<f64> {
            (a..=b)
                .step_by(step as usize)
                .map(|k| k as f64 / scale)
                .collect()
        };
        if quick {
            Plan {
                quick,
                stability_speeds: range(5, 60, 5, 1.0),
                force_speeds: range(4, 100, 8, 1.0),
                hill_speeds: vec![10.0, 25.0, 40.0],
                td_two: vec![10.0, 25.0],
                td_one: vec![25.0],
                td_seconds: 3.0,
                run_scale: 0.25,
                map_speeds: range(5, 80, 3, 1.0),
                map_pitches: range(160, 240, 20, 100.0),
                map_method: Method::Hill,
                pole_pitches: vec![1.5, 1.8, 2.1, 2.4],
                opt_starts: 2,
                opt_landscape: 9,
            }
        } else {
            Plan {
                quick,
                stability_speeds: range(5, 60, 1, 1.0),
                force_speeds: range(2, 100, 2, 1.0),
                hill_speeds: range(5, 60, 5, 1.0),
                td_two: vec![10.0, 18.0, 25.0, 40.0],
                td_one: vec![10.0, 25.0, 40.0],
                td_seconds: 8.0,
                run_scale: 1.0,
                map_speeds: range(5, 80, 1, 1.0),
                map_pitches: range(160, 240, 5, 100.0),
                map_method: Method::Floquet,
                pole_pitches: POLE_PITCHES.to_vec(),
                opt_starts: 6,
                opt_landscape: 41,
            }
        }
    }
}

/// The stability map of the report case over speed × pole pitch and what is read from it.
struct MapStudy {
    spec: GridSpec,
    rows: Vec<PointRow>,
    critical: Vec<CriticalSpeed>,
    /// Zero crossings of ζ along the speed axis at the report pole pitch, interpolated on the
    /// map's own grid ([`grid_zero_crossings`]).
    from_grid: Vec<f64>,
    seconds: f64,
}

fn stability_map(base: &Case, plan: &Plan) -> Result<MapStudy, AppError> {
    use super::map::sweep_error;
    let start = std::time::Instant::now();
    let axis = Axis {
        field: "magnets.pole_pitch_m".into(),
        values: plan.map_pitches.clone(),
    };
    let spec = GridSpec::new(
        base.clone(),
        plan.map_method,
        plan.map_speeds.clone(),
        vec![axis],
    )
    .map_err(sweep_error)?;
    let cases = spec.cases().map_err(sweep_error)?;
    let all: Vec<usize> = (0..spec.n_points()).collect();
    let models = build_models(&spec, &cases, &all);
    let rows = run_points(&spec, &cases, &models, &all, |_| {
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|never| match never {});
    let critical = critical_speeds_of_map(&spec, &cases, &rows);
    let at = plan
        .map_pitches
        .iter()
        .position(|&t| t == REPORT_POLE_PITCH)
        .ok_or_else(|| AppError::Output("the map's pole pitches miss 1.8 m".into()))?;
    let zeta = &zeta_grid(&spec, &rows, &[])[at];
    let from_grid = grid_zero_crossings(&spec.speeds_m_s, zeta);
    Ok(MapStudy {
        spec,
        rows,
        critical,
        from_grid,
        seconds: start.elapsed().as_secs_f64(),
    })
}

impl MapStudy {
    fn write(&self, root: &Path, fig_dir: &Path) -> Result<(), AppError> {
        let mut table = CsvTable::new(PointRow::header(&["magnets.pole_pitch_m".to_string()]));
        table.rows = self.rows.iter().map(PointRow::csv_values).collect();
        table.write(&root.join("stability_map.csv"))?;
        let mut crit = CsvTable::new(["pole_pitch_m", "branch", "critical_speed_m_s"]);
        for c in &self.critical {
            crit.push(vec![
                c.values[0].into(),
                c.branch.into(),
                c.speed_m_s.into(),
            ]);
        }
        crit.write(&root.join("stability_map_critical.csv"))?;
        let mut map = zeta_map(&self.spec, &self.rows, &self.critical, &[]);
        map.title = format!(
            "Damping factor over speed and pole pitch, two SCMs ({})",
            method_name(self.spec.method)
        );
        map.write(&fig_dir.join("stability_map"))?;
        Ok(())
    }

    /// The root-found critical speeds (lowest branch) at the ends of the pole-pitch axis.
    fn ends(&self) -> (f64, f64, f64, f64) {
        let lowest: Vec<&CriticalSpeed> = self.critical.iter().filter(|c| c.branch == 0).collect();
        match (lowest.first(), lowest.last()) {
            (Some(a), Some(b)) => (a.values[0], a.speed_m_s, b.values[0], b.speed_m_s),
            _ => (f64::NAN, f64::NAN, f64::NAN, f64::NAN),
        }
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Floquet => "Floquet",
        Method::Hill => "Hill, K = 2-4",
    }
}

/// The design optimisation of the report case: least ripple over pole pitch × coil length at
/// 10 m/s and the equilibrium gap there, with the dense grid it is compared with.
struct OptStudy {
    result: OptimizeResult,
    grid: GridResult,
    /// Lift and drag ripple peak-to-peak (fractions) of the case's design and of the optimum.
    start_ripple: (f64, f64),
    best_ripple: (f64, f64),
    gap: f64,
}

fn optimisation(base: &Case, plan: &Plan) -> Result<OptStudy, AppError> {
    let fail = |e: OptimizeError| AppError::Output(format!("optimisation: {e}"));
    let m = Maglev::from_case(base);
    let gap = equilibrium_gap(&m, 10.0, base.operating.gap_min_m, base.operating.gap_max_m)
        .gap()
        .ok_or_else(|| AppError::Output("no equilibrium gap at 10 m/s".into()))?;
    let fields = vec![
        DesignField {
            name: "magnets.pole_pitch_m".into(),
            lo: 1.5,
            hi: 2.4,
        },
        DesignField {
            name: "guideway.coil_length_m".into(),
            lo: 0.3,
            hi: 0.6,
        },
    ];
    let problem = Problem::new(base, fields, vec![10.0], gap).map_err(fail)?;
    let settings = Settings {
        starts: plan.opt_starts,
        ..Settings::default()
    };
    let result = optimize(&problem, &settings).map_err(fail)?;
    let best = result
        .best
        .as_ref()
        .ok_or_else(|| AppError::Output("optimisation: no start could be evaluated".into()))?;
    let n = plan.opt_landscape;
    let grid = grid_search(&problem, 0, Some((1, n)), n, &best.x);
    let ripple = |x: &[f64]| -> Result<(f64, f64), AppError> {
        let s = design_states(&problem, x)?;
        Ok((
            s[0].lift_ripple.peak_to_peak_over_mean,
            s[0].drag_ripple.peak_to_peak_over_mean,
        ))
    };
    let start_ripple = ripple(&problem.base_design())?;
    let best_ripple = ripple(&best.x)?;
    Ok(OptStudy {
        result,
        grid,
        start_ripple,
        best_ripple,
        gap,
    })
}

impl OptStudy {
    fn write(&self, root: &Path, fig_dir: &Path) -> Result<(), AppError> {
        let p = &self.result.problem;
        let best = self.result.best.as_ref().map(|b| b.x.as_slice());
        let title = format!(
            "Ripple objective over the design, two SCMs, 10 m/s, gap {:.1} mm",
            self.gap * 1e3
        );
        landscape_figure(p, &self.grid, &self.result.runs, best, &title)
            .write(&fig_dir.join("optimize_landscape"))?;
        let mut designs = vec![("report design".to_string(), p.base_design())];
        designs.extend(best.map(|x| ("least ripple".to_string(), x.to_vec())));
        let states = designs
            .iter()
            .map(|(_, x)| design_states(p, x).map(|mut s| s.swap_remove(0)))
            .collect::<Result<Vec<_>, _>>()?;
        let labelled: Vec<(String, _)> = designs.iter().map(|d| d.0.clone()).zip(&states).collect();
        let title = format!(
            "Lift and drag over one coil period, two SCMs, 10 m/s, gap {:.1} mm",
            self.gap * 1e3
        );
        waveform_figure(&title, &labelled).write(&fig_dir.join("optimize_waveforms"))?;
        let mut t = CsvTable::new([
            "design",
            "pole_pitch_m",
            "coil_length_m",
            "objective",
            "lift_ripple_pp",
            "drag_ripple_pp",
            "steady_states",
        ]);
        let base = p.base_design();
        let b = self.result.best.as_ref();
        t.push(vec![
            "report design".into(),
            base[0].into(),
            base[1].into(),
            self.result
                .runs
                .first()
                .and_then(|r| r.start.as_ref())
                .map(|e| e.objective)
                .into(),
            self.start_ripple.0.into(),
            self.start_ripple.1.into(),
            CsvValue::Empty,
        ]);
        t.push(vec![
            "SCP optimum".into(),
            b.map(|e| e.x[0]).into(),
            b.map(|e| e.x[1]).into(),
            b.map(|e| e.objective).into(),
            self.best_ripple.0.into(),
            self.best_ripple.1.into(),
            self.result.steady_states.into(),
        ]);
        let g = self.grid.best.as_ref();
        t.push(vec![
            format!("grid best ({0} x {0})", self.grid.x.len()).into(),
            g.map(|e| e.x[0]).into(),
            g.map(|e| e.x[1]).into(),
            g.map(|e| e.objective).into(),
            CsvValue::Empty,
            CsvValue::Empty,
            self.grid.steady_states.into(),
        ]);
        t.write(&root.join("optimization.csv"))?;
        Ok(())
    }
}
