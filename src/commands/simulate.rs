//! `maglev-damping simulate [CASE] --speed V --initial-gap Z0 (--distance D | --duration T)
//! [--start steady|zero-currents] [--hold S] [--out DIR] [--json]`: the time-domain run of
//! report Section 4.2 (Figures 7-10, 12-15), its damping factor and energy balance.
//!
//! Writes `timeseries.csv`, `motion`, `forces`, `power`, `waveforms` (SVG + PNG) and
//! `summary.json` into the output folder.
//!
//! With a car body (`[suspension]`) the CSV adds the body's `z` and vertical speed, the
//! motion figure a panel of the body's `z`, and the summary the two modes of the vertical
//! motion (`modes`: the body's bounce fitted on `body.z`, the bogie's heave on `bogie.z`,
//! each a two-mode fit, [`maglev_damping::timedomain::mode_estimates`]); `zeta` and
//! `frequency_hz` are then the least-damped of them and `fit` (one damped sinusoid) is absent.
//!
//! On a case with `[network]` the run is on the mesh currents of a window of network units
//! ([`maglev_damping::timedomain::simulate_network`]): `--initial-gap` is the height `z` of the
//! magnets' centres (the network's coordinate, in the case's `[operating]` range), the steady
//! start the network's spectral mesh currents there, and the summary's equilibrium the height
//! where lift = weight ([`maglev_damping::network::equilibrium::height_equilibrium`],
//! `y = 0`); `window_coils` counts the window's mesh currents. Same files. Refused (exit 2,
//! naming the field): a free surge (`propulsion.model` other than `held`) and a car body
//! (`[suspension]`).

use super::args::{check_gap, check_speed, load_case, out_dir};
use super::AppError;
use indicatif::ProgressBar;
use maglev_damping::case::Case;
use maglev_damping::figures::timedomain::{
    forces_figure, motion_figure, power_figure, waveforms_figure, RunLabel,
};
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::network::equilibrium::height_equilibrium;
use maglev_damping::network::steady::NetworkModel;
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{open_output_dir, write_json, CsvTable, CsvValue};
use maglev_damping::steady::{equilibrium_gap, Equilibrium};
use maglev_damping::timedomain::{
    damping_estimate, mode_estimates, simulate, simulate_network, Coordinate, DampingEstimate,
    EnergyBudget, ModeEstimate, Run, SimError, SimSpec, Start,
};
use std::path::PathBuf;

/// Largest number of coil periods a run may take (a 1e6-period run is hours long).
const MAX_PERIODS: f64 = 1e6;

/// Initial coil currents (command-line spelling).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum StartArg {
    /// Steady currents of the initial gap.
    Steady,
    /// All coil currents zero (the report's literal start).
    ZeroCurrents,
}

/// Arguments of `simulate`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("length").required(true).args(["distance", "duration"])))]
pub struct SimulateArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Held speed (m/s).
    #[arg(long, allow_negative_numbers = true)]
    speed: f64,
    /// Gap at t = 0, vehicle vertically at rest (m).
    #[arg(long, allow_negative_numbers = true)]
    initial_gap: f64,
    /// Distance travelled (m); rounded to whole coil pitches.
    #[arg(long)]
    distance: Option<f64>,
    /// Duration (s); rounded to whole coil periods.
    #[arg(long)]
    duration: Option<f64>,
    /// Initial coil currents.
    #[arg(long, value_enum, default_value = "steady")]
    start: StartArg,
    /// Hold the gap at its initial value for this long before release (s), rounded to coil periods.
    #[arg(long, default_value_t = 0.0)]
    hold: f64,
    /// Integrator relative tolerance.
    #[arg(long, default_value_t = maglev_damping::timedomain::DEFAULT_RTOL)]
    rtol: f64,
    /// Initial displacement of the car body from its static pose, as DOF=VALUE pairs of its
    /// free coordinates (m, rad), e.g. `z=0.02,pitch=0.001` (a case with `[suspension]` only).
    #[arg(long, allow_hyphen_values = true)]
    body_offset: Option<String>,
    /// Output folder (default reports/simulate/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Summary {
    case: String,
    speed_m_s: f64,
    initial_gap_m: f64,
    start: Start,
    hold_s: f64,
    duration_s: f64,
    distance_m: f64,
    coil_periods: usize,
    window_coils: usize,
    zeta: Option<f64>,
    frequency_hz: Option<f64>,
    equilibrium_gap_m: Option<f64>,
    steady_equilibrium_gap_m: Option<f64>,
    quasi_static_hz: Option<f64>,
    max_vertical_speed_m_s: f64,
    energy_residual: f64,
    energy: EnergyBudget,
    fit: Option<DampingEstimate>,
    #[serde(skip_serializing_if = "Option::is_none")]
    modes: Option<Vec<RunMode>>,
    steps: usize,
    wall_time_s: f64,
}

/// Every input of `simulate`, checked before the model is built.
/// One mode of the vertical motion of a run with a car body.
#[derive(serde::Serialize)]
struct RunMode {
    /// The coordinate it was fitted on and that names it (`body.z`, `bogie.z`).
    mode: &'static str,
    #[serde(flatten)]
    estimate: ModeEstimate,
}

/// With a car body whose `z` is free: its bounce (the lower of the two modes of `body.z`)
/// and the bogie's heave (the higher of `bogie.z`); `None` otherwise or when a fit fails.
fn body_modes(model: &Maglev, run: &Run) -> Option<Vec<RunMode>> {
    if !run.body_free.contains(&Dof::Z) || !model.vehicle.free_dofs.contains(&Dof::Z) {
        return None;
    }
    let body = mode_estimates(model, run, Coordinate::Body(Dof::Z), 2)?[0];
    let bogie = mode_estimates(model, run, Coordinate::Bogie(Dof::Z), 2)?[1];
    Some(vec![
        RunMode {
            mode: "body.z",
            estimate: body,
        },
        RunMode {
            mode: "bogie.z",
            estimate: bogie,
        },
    ])
}

pub(super) struct Plan {
    case: Case,
    /// The coil network of a `[network]` case.
    net: Option<NetworkModel>,
    speed: f64,
    gap: f64,
    duration: f64,
    hold: f64,
    /// The car body's initial displacement (`--body-offset`).
    body_offset: [f64; 6],
}

/// Check the case and every argument of `simulate` (no model built, nothing written).
pub(super) fn plan(a: &SimulateArgs) -> Result<Plan, AppError> {
    let case = load_case(&a.case)?;
    let net = super::network::model(&case).transpose()?;
    if net.is_some() {
        network_limits(&case)?;
    }
    super::bogies::check_simulate(&case)?;
    let speed = check_speed("--speed", a.speed)?;
    let gap = check_gap("--initial-gap", a.initial_gap, &case)?;
    if net.is_some() {
        check_height(gap, &case)?;
    }
    super::args::check_thrust_limit(&case, &Maglev::from_case(&case), &[speed])?;
    let pitch = net
        .as_ref()
        .map_or(case.coil_pitch_m(), NetworkModel::pitch);
    let period = pitch / speed;
    let duration = match (a.distance, a.duration) {
        (Some(d), _) => positive("--distance", d, "m")? / speed,
        (_, Some(t)) => positive("--duration", t, "s")?,
        _ => {
            return Err(AppError::Input(
                "one of --distance or --duration is required".into(),
            ))
        }
    };
    if duration / period > MAX_PERIODS {
        let (name, value) = match a.distance {
            Some(d) => ("--distance", format!("{d:?} m")),
            None => ("--duration", format!("{duration:?} s")),
        };
        return Err(AppError::Input(format!(
            "{name} = {value} is not allowed: {:.3e} coil periods of {period:.4} s, more than {MAX_PERIODS:e}",
            duration / period
        )));
    }
    if !(a.hold.is_finite() && a.hold >= 0.0 && a.hold < duration) {
        return Err(AppError::Input(format!(
            "--hold = {:?} s is not allowed: must be in [0, duration = {duration:?} s)",
            a.hold
        )));
    }
    if !(a.rtol.is_finite() && (1e-13..=1e-3).contains(&a.rtol)) {
        return Err(AppError::Input(format!(
            "--rtol = {:?} is not allowed: must be in [1e-13, 1e-3]",
            a.rtol
        )));
    }
    let body_offset = match &a.body_offset {
        Some(text) => parse_body_offset(&case, text)?,
        None => [0.0; 6],
    };
    Ok(Plan {
        case,
        net,
        speed,
        gap,
        duration,
        hold: a.hold,
        body_offset,
    })
}

/// What the time domain does not simulate on a coil network, refused (exit 2) by the field:
/// a free surge, a car body, and a free rotation (too slow today).
pub(super) fn network_limits(case: &Case) -> Result<(), AppError> {
    let refuse = |what: String| {
        Err(AppError::Input(format!(
            "case {} has a [network] section: {what} is not simulated on a coil network",
            case.name
        )))
    };
    if case.propulsion.model != "held" {
        return refuse(format!(
            "propulsion.model = \"{}\" (a free surge; allowed: \"held\")",
            case.propulsion.model
        ));
    }
    if case.suspension.is_some() {
        return refuse("[suspension] (a car body; allowed: none)".into());
    }
    let rotations: Vec<&str> = case
        .vehicle
        .free_dofs
        .iter()
        .map(String::as_str)
        .filter(|d| ["roll", "pitch", "yaw"].contains(d))
        .collect();
    if !rotations.is_empty() {
        // At a rotated pose the sidewall flux jets leave the closed forms for the dual-number
        // kernel: a five-dof run of scmaglev-like did not finish 1 s of motion in 10 min.
        return refuse(format!(
            "vehicle.free_dofs with {} (a rotation: the flux jets at a rotated pose take the dual-number kernel, over 10 min of CPU per simulated second; allowed on a network: \"y\", \"z\")",
            rotations.join(", ")
        ));
    }
    Ok(())
}

/// On a network `--initial-gap` is the height of the magnets' centres, in the case's
/// `[operating]` range (where its equilibrium is searched).
fn check_height(z: f64, case: &Case) -> Result<(), AppError> {
    let (lo, hi) = (case.operating.gap_min_m, case.operating.gap_max_m);
    if (lo..=hi).contains(&z) {
        return Ok(());
    }
    Err(AppError::Input(format!(
        "--initial-gap = {z:?} m is not allowed on the coil network of case {}: the height of the magnets' centres must be in [operating.gap_min_m, operating.gap_max_m] = [{lo}, {hi}] m",
        case.name
    )))
}

/// Largest initial body displacement allowed: 0.5 m or 0.5 rad (the linear suspension and
/// the small-rotation attitude are not meant for more).
const MAX_BODY_OFFSET: f64 = 0.5;

/// `--body-offset DOF=VALUE,...`: the car body's initial displacement in `Dof` order; each
/// name a free coordinate of the body, each value finite with |value| ≤ [`MAX_BODY_OFFSET`].
fn parse_body_offset(case: &Case, text: &str) -> Result<[f64; 6], AppError> {
    let bad = |why: String| {
        Err(AppError::Input(format!(
            "--body-offset = {text:?} is not allowed: {why}"
        )))
    };
    let Some(s) = &case.suspension else {
        return bad(format!("case {} has no car body ([suspension])", case.name));
    };
    let mut out = [0.0; 6];
    for pair in text.split(',') {
        let Some((name, value)) = pair.split_once('=') else {
            return bad(format!("`{pair}` is not DOF=VALUE"));
        };
        let name = name.trim();
        let dof = match Dof::from_name(name) {
            Some(d) if s.body_free_dofs.iter().any(|f| f == name) => d,
            _ => {
                return bad(format!(
                    "`{name}` is not a free coordinate of the car body (suspension.body_free_dofs = {:?})",
                    s.body_free_dofs
                ))
            }
        };
        match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= MAX_BODY_OFFSET => out[dof.index()] = v,
            _ => {
                return bad(format!(
                    "`{name}` = `{value}` must be a number with |value| <= {MAX_BODY_OFFSET} (m or rad)"
                ))
            }
        }
    }
    Ok(out)
}

/// Run `simulate`.
pub fn run(a: SimulateArgs) -> Result<(), AppError> {
    let plan = plan(&a)?;
    let (case, speed, gap) = (&plan.case, plan.speed, plan.gap);
    let model = Maglev::from_case(case);
    let spec = spec_of(&plan, &model, &a);
    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "simulate", case), "simulate")?;

    let bar = progress(spec.periods as u64);
    let clock = std::time::Instant::now();
    let mut tick = |done: usize, _: usize| bar.set_position(done as u64);
    let run = match &plan.net {
        Some(net) => simulate_network(&model, net, &spec, &mut tick),
        None => simulate(&model, &spec, &mut tick),
    }
    .map_err(sim_error)?;
    let wall = clock.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let modes = body_modes(&model, &run);
    let fit = if run.body_free.is_empty() {
        damping_estimate(&model, &run)
    } else {
        None
    };
    let eq = equilibrium_of(&plan, &model);
    let mass = model.vehicle.mass + model.vehicle.body.as_ref().map_or(0.0, |b| b.mass);
    let mut summary = summarise(&case.name, &run, fit, &eq, mass, wall);
    if let Some(least) = modes.as_ref().and_then(|m| {
        m.iter()
            .min_by(|a, b| a.estimate.zeta.total_cmp(&b.estimate.zeta))
    }) {
        summary.zeta = Some(least.estimate.zeta);
        summary.frequency_hz = Some(least.estimate.frequency_hz);
    }
    summary.modes = modes;

    // All files or none: a failure midway leaves the previous files of `dir` as they were.
    let batch = OutputBatch::begin();
    table(&run).write(&dir.join("timeseries.csv"))?;
    let label = RunLabel::of(&run, &case.name);
    motion_figure(&run, fit.as_ref(), &label).write(&dir.join("motion"))?;
    forces_figure(&run, &label).write(&dir.join("forces"))?;
    power_figure(&run, &label).write(&dir.join("power"))?;
    waveforms_figure(&run, fit.as_ref(), &label).write(&dir.join("waveforms"))?;
    write_json(&dir.join("summary.json"), &summary)?;
    batch.commit()?;
    if a.json {
        super::print_json(&summary)?;
    } else {
        let z = summary
            .zeta
            .map_or("n/a".to_string(), |z| format!("{z:.5}"));
        let f = summary
            .frequency_hz
            .map_or("n/a".to_string(), |f| format!("{f:.4} Hz"));
        eprintln!(
            "{} at {speed} m/s from {gap} m: zeta {z}, {f}, max |v_z| {:.4} m/s, energy residual {:.2e}; {wall:.2} s; wrote {}",
            case.name,
            summary.max_vertical_speed_m_s,
            summary.energy_residual,
            dir.display()
        );
    }
    Ok(())
}

/// The run's specification from the checked plan and the arguments (the network's unit
/// pitch sets the period of a network case).
fn spec_of(plan: &Plan, model: &Maglev, a: &SimulateArgs) -> SimSpec {
    let (speed, gap, duration) = (plan.speed, plan.gap, plan.duration);
    let mut spec = match &plan.net {
        Some(net) => SimSpec::on_network(model, net, speed, gap, duration),
        None => SimSpec::new(model, speed, gap, duration),
    };
    let pitch = plan
        .net
        .as_ref()
        .map_or(model.guideway.pitch, NetworkModel::pitch);
    let period = pitch / speed;
    spec.start = match a.start {
        StartArg::Steady => Start::Steady,
        StartArg::ZeroCurrents => Start::ZeroCurrents,
    };
    spec.hold_periods = (plan.hold / period).round() as usize;
    spec.rtol = a.rtol;
    spec.body_offset = plan.body_offset;
    spec
}

/// The equilibrium of the summary: the gap of the coil rows, or on a network the height
/// where lift = weight (`y = 0`) in the case's `[operating]` range.
fn equilibrium_of(plan: &Plan, model: &Maglev) -> Equilibrium {
    let (lo, hi) = (plan.case.operating.gap_min_m, plan.case.operating.gap_max_m);
    let Some(net) = &plan.net else {
        return equilibrium_gap(model, plan.speed, lo, hi);
    };
    let weight = model.vehicle.total_weight();
    height_equilibrium(net, plan.speed, 0.0, weight, (lo, hi)).as_equilibrium(weight)
}

fn positive(name: &str, v: f64, unit: &str) -> Result<f64, AppError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(AppError::Input(format!(
            "{name} = {v:?} {unit} is not allowed: must be positive and finite"
        )))
    }
}

fn sim_error(e: SimError) -> AppError {
    AppError::Input(format!(
        "{e} (did the magnets reach the coils? try a larger --initial-gap or a higher --speed)"
    ))
}

fn progress(periods: u64) -> ProgressBar {
    super::progress_bar(
        periods,
        "{bar:30} {pos}/{len} coil periods [{elapsed}<{eta}]",
    )
}

fn summarise(
    case: &str,
    run: &Run,
    fit: Option<DampingEstimate>,
    eq: &Equilibrium,
    mass: f64,
    wall: f64,
) -> Summary {
    let duration = run.spec.periods as f64 * run.period;
    let quasi_static_hz = match eq {
        Equilibrium::Found { stiffness, .. } => {
            Some((stiffness.max(0.0) / mass).sqrt() / (2.0 * std::f64::consts::PI))
        }
        _ => None,
    };
    Summary {
        case: case.to_string(),
        speed_m_s: run.spec.speed,
        initial_gap_m: run.spec.initial_gap,
        start: run.spec.start,
        hold_s: run.release_time(),
        duration_s: duration,
        distance_m: duration * run.spec.speed,
        coil_periods: run.spec.periods,
        window_coils: run.window.n,
        zeta: fit.map(|f| f.zeta),
        frequency_hz: fit.map(|f| f.frequency_hz),
        equilibrium_gap_m: fit.map(|f| f.equilibrium_gap),
        steady_equilibrium_gap_m: eq.gap(),
        quasi_static_hz,
        max_vertical_speed_m_s: run.max_vertical_speed(),
        energy_residual: run.energy.relative_residual(),
        energy: run.energy,
        fit,
        modes: None,
        steps: run.stats.steps,
        wall_time_s: wall,
    }
}

fn table(run: &Run) -> CsvTable {
    let body = run.body_free.contains(&Dof::Z);
    let mut columns = vec![
        "time_s",
        "x_m",
        "gap_m",
        "vertical_speed_m_s",
        "lift_n",
        "drag_n",
        "lateral_n",
        "propulsion_power_w",
        "vertical_power_w",
        "resistive_power_w",
        "stored_energy_j",
        "mechanical_energy_j",
    ];
    if body {
        columns.extend(["body_z_m", "body_vertical_speed_m_s"]);
    }
    let mut t = CsvTable::new(columns);
    for s in &run.samples {
        let mut row = vec![
            s.t,
            s.q[0],
            s.q[2],
            s.qd[2],
            s.lift,
            s.drag,
            s.lateral,
            s.propulsion_power,
            s.vertical_power,
            s.resistive_power,
            s.stored_energy,
            s.mechanical_energy,
        ];
        if body {
            row.extend([s.body_q[2], s.body_qd[2]]);
        }
        t.push(row.into_iter().map(CsvValue::from).collect());
    }
    t
}
