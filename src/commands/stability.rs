//! `maglev-damping stability [CASE] --speeds A:B:STEP [--method floquet|hill|both] [--out DIR] [--json]`:
//! damping factor against speed (report Figure 11) and the critical speeds.

use super::args::{ascending, load_case, out_dir, parse_speed_list, parse_speeds};
use super::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::modes::modes_figure;
use maglev_damping::figures::stability::damping_figure;
use maglev_damping::model::Maglev;
use maglev_damping::network::steady::NetworkModel;
use maglev_damping::optimize::damping::{smallest_added_damping, smallest_added_damping_network};
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{open_output_dir, write_json, CsvTable, CsvValue};
use maglev_damping::stability::curve::{
    critical_speeds, network_critical_speeds_by, network_stability_curve_by, route_differences,
    stability_curve, Method, Outcome, RouteDifference, StabilityPoint, ROUTE_AGREEMENT,
};
use maglev_damping::timedomain::{network_time_domain_zeta_in, time_domain_zeta_in};
use rayon::prelude::*;
use std::path::PathBuf;

/// Arguments of `stability`.
#[derive(clap::Args)]
pub struct StabilityArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Speeds, `A:B:STEP` (m/s) or a comma list.
    #[arg(long, default_value = "5:60:1")]
    speeds: String,
    /// Eigenvalue route.
    #[arg(long, value_enum, default_value_t = MethodArg::Floquet)]
    method: MethodArg,
    /// Output folder (default reports/stability/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also fit ζ from time-domain runs (8 s from 5 mm above equilibrium) at these speeds
    /// (comma list or A:B:STEP), drawn as markers.
    #[arg(long)]
    check_time_domain: Option<String>,
    /// Print the points and critical speeds as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Also find the smallest added vertical damping (N s/m) giving least-damped ζ >= this at
    /// every speed (Hill route; on a coil network Floquet; writes added_damping.json).
    #[arg(long)]
    target_zeta: Option<f64>,
}

/// A time-domain cross-check point.
#[derive(serde::Serialize)]
struct TimeDomainPoint {
    speed_m_s: f64,
    zeta: Option<f64>,
    frequency_hz: Option<f64>,
    /// |ζ(first half) - ζ(second half)| of the run: the fit's uncertainty.
    half_spread: Option<f64>,
    /// Fit residual RMS / amplitude.
    relative_rms: Option<f64>,
    /// Energy balance residual of the run, relative to the dissipated energy.
    energy_residual: Option<f64>,
    /// Why there is no estimate, when there is none.
    note: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MethodArg {
    Floquet,
    Hill,
    Both,
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    case: &'a str,
    /// The propulsion model (`propulsion.model`: held, constant_thrust, speed_control).
    propulsion: &'a str,
    critical_speeds_m_s: &'a [f64],
    points: &'a [StabilityPoint],
    /// With `--method both`: the largest |ζ_Floquet - ζ_Hill| over the speeds.
    max_route_difference: Option<f64>,
    /// With `--method both`: the speeds where the routes differ by more than
    /// `route_agreement` (or only one has modes).
    #[serde(skip_serializing_if = "Option::is_none")]
    route_differences: Option<Vec<RouteDifference>>,
    /// The agreement tolerance of `route_differences`.
    #[serde(skip_serializing_if = "Option::is_none")]
    route_agreement: Option<f64>,
    time_domain: Vec<TimeDomainPoint>,
    /// With `--target-zeta`: the smallest added damping and the speed that binds.
    #[serde(skip_serializing_if = "Option::is_none")]
    added_damping: Option<maglev_damping::optimize::AddedDamping>,
}

/// The checked inputs of `stability`: case, model, speeds, time-domain check speeds, routes.
pub(super) struct StabilityPlan {
    case: Case,
    model: Maglev,
    /// The coil network of a `[network]` case (the Floquet and Hill routes on its meshes).
    net: Option<NetworkModel>,
    speeds: Vec<f64>,
    td_speeds: Vec<f64>,
    methods: Vec<Method>,
}

/// Every input check of `stability`, before any computation or output.
pub(super) fn plan(a: &StabilityArgs) -> Result<StabilityPlan, AppError> {
    let case = load_case(&a.case)?;
    let net = super::network::model(&case).transpose()?;
    if net.is_some() {
        network_limits(&case, a)?;
    }
    let hill = a.method != MethodArg::Floquet;
    super::bogies::check_routes(&case, "stability", hill, a.check_time_domain.is_some())?;
    let speeds = ascending(parse_speeds(&a.speeds)?);
    let td_speeds = a
        .check_time_domain
        .as_deref()
        .map(|t| parse_speed_list("--check-time-domain", t))
        .transpose()?
        .unwrap_or_default();
    let methods: Vec<Method> = match a.method {
        MethodArg::Floquet => vec![Method::Floquet],
        MethodArg::Hill => vec![Method::Hill],
        MethodArg::Both => vec![Method::Floquet, Method::Hill],
    };
    if let Some(z) = a.target_zeta.filter(|z| !(z.is_finite() && z.abs() < 1.0)) {
        let msg = format!("--target-zeta = {z} is not allowed: must be finite, in (-1, 1)");
        return Err(AppError::Input(msg));
    }
    let model = Maglev::from_case(&case);
    super::args::check_thrust_limit(&case, &model, &speeds)?;
    Ok(StabilityPlan {
        case,
        model,
        net,
        speeds,
        td_speeds,
        methods,
    })
}

/// What `stability` does not compute on a coil network, refused (exit 2) by name: a free
/// surge ([`super::network::check_routes`]) and, with the time-domain check, what the time
/// domain does not simulate there (`simulate`'s limits: a rotation free, a car body).
fn network_limits(case: &Case, a: &StabilityArgs) -> Result<(), AppError> {
    super::network::check_routes(case, "stability")?;
    if a.check_time_domain.is_some() {
        super::simulate::network_limits(case)?;
    }
    Ok(())
}

/// The curves of `methods` and the critical speeds of the first (on a coil network on the mesh
/// currents).
fn curves_and_critical(
    plan: &StabilityPlan,
    range: (f64, f64),
) -> (Vec<Vec<StabilityPoint>>, Vec<f64>) {
    let (model, speeds) = (&plan.model, &plan.speeds);
    if let Some(net) = &plan.net {
        let net = &net.clone().for_sweep(range, speeds.len());
        let curves: Vec<Vec<StabilityPoint>> = plan
            .methods
            .iter()
            .map(|&m| network_stability_curve_by(model, net, speeds, range, m))
            .collect();
        let critical = network_critical_speeds_by(model, net, &curves[0], range, plan.methods[0]);
        return (curves, critical);
    }
    let curves: Vec<Vec<StabilityPoint>> = plan
        .methods
        .iter()
        .map(|&m| stability_curve(model, speeds, range, m))
        .collect();
    let critical = critical_speeds(model, &curves[0], range, plan.methods[0]);
    (curves, critical)
}

/// Run `stability`.
pub fn run(a: StabilityArgs) -> Result<(), AppError> {
    let plan = plan(&a)?;
    // The folder is checked and locked before the work (a bad --out used to be found only
    // after the whole computation, issue 21).
    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "stability", &plan.case), "stability")?;
    let range = (plan.case.operating.gap_min_m, plan.case.operating.gap_max_m);
    let (curves, critical) = curves_and_critical(&plan, range);
    let StabilityPlan {
        case,
        model,
        speeds,
        td_speeds,
        methods,
        net,
        ..
    } = plan;
    let added_damping = a.target_zeta.map(|z| match &net {
        Some(net) => smallest_added_damping_network(&model, net, &speeds, range, z, 1e-3),
        None => smallest_added_damping(&model, &speeds, range, z, 1e-3),
    });
    let max_route_difference = (curves.len() == 2).then(|| {
        curves[0]
            .iter()
            .zip(&curves[1])
            .filter_map(|(f, h)| Some((f.least_damped()?.zeta - h.least_damped()?.zeta).abs()))
            .fold(0.0, f64::max)
    });
    let differences = (curves.len() == 2).then(|| route_differences(&curves[0], &curves[1]));
    let points: Vec<StabilityPoint> = curves.concat();
    let time_domain: Vec<TimeDomainPoint> = td_speeds
        .par_iter()
        .map(|&v| time_domain_point(&model, net.as_ref(), v, range))
        .collect();

    // All files or none: a failure midway leaves the previous files of `dir` as they were.
    let batch = OutputBatch::begin();
    let flagged: Vec<f64> = differences.iter().flatten().map(|d| d.speed_m_s).collect();
    table(&points, &flagged, model.vehicle.thrust_law.name()).write(&dir.join("stability.csv"))?;
    let summary = Summary {
        case: &case.name,
        propulsion: model.vehicle.thrust_law.name(),
        critical_speeds_m_s: &critical,
        points: &points,
        max_route_difference,
        route_agreement: differences.as_ref().map(|_| ROUTE_AGREEMENT),
        route_differences: differences,
        time_domain,
        added_damping,
    };
    write_json(&dir.join("stability.json"), &summary)?;
    if let Some(d) = &summary.added_damping {
        write_json(&dir.join("added_damping.json"), d)?;
        if !a.json {
            let at = d
                .binding_speed_m_s
                .map_or("-".into(), |v| format!("{v} m/s"));
            let (z, c, st) = (d.target_zeta, d.damping_n_s_m, d.status.name());
            eprintln!("added damping for ζ >= {z}: {c:.1} N s/m ({st}, binding speed {at})");
        }
    }
    figures(&dir, &case.name, &model, &methods, &curves, &summary)?;
    batch.commit()?;
    if a.json {
        super::print_json(&summary)?;
    } else {
        print_summary(&summary, speeds.len(), &dir, max_route_difference);
    }
    Ok(())
}

/// `damping.{svg,png}` (every route, the time-domain markers) and, with several free dofs,
/// `modes.{svg,png}`.
fn figures(
    dir: &std::path::Path,
    case_name: &str,
    model: &Maglev,
    methods: &[Method],
    curves: &[Vec<StabilityPoint>],
    summary: &Summary,
) -> Result<(), AppError> {
    let title = format!("Magnetic damping factor against speed, {}", case_name);
    let labelled: Vec<(String, &[StabilityPoint])> = methods
        .iter()
        .zip(curves)
        .map(|(m, c)| (format!("{m:?}").to_lowercase(), c.as_slice()))
        .collect();
    let td: Vec<(f64, f64)> = summary
        .time_domain
        .iter()
        .filter_map(|p| Some((p.speed_m_s, p.zeta?)))
        .collect();
    let markers = if td.is_empty() {
        vec![]
    } else {
        vec![("time domain".to_string(), td)]
    };
    damping_figure(&title, &labelled, &markers).write(&dir.join("damping"))?;
    let dofs = model.vehicle.mode_names();
    if dofs.len() > 1 {
        // Every mode of the first route in one figure.
        let title = format!("Damping factor of every mode, {}", case_name);
        modes_figure(&title, &curves[0], &dofs).write(&dir.join("modes"))?;
    }
    Ok(())
}

/// The summary lines on stderr.
fn print_summary(
    summary: &Summary,
    speeds: usize,
    dir: &std::path::Path,
    max_route_difference: Option<f64>,
) {
    let list: Vec<String> = summary
        .critical_speeds_m_s
        .iter()
        .map(|v| format!("{v:.3}"))
        .collect();
    eprintln!(
        "{} speeds; critical speeds (ζ = 0): [{}] m/s; wrote {}",
        speeds,
        list.join(", "),
        dir.display()
    );
    if let Some(d) = max_route_difference {
        eprintln!("largest |ζ_Floquet - ζ_Hill| over the speeds: {d:.2e}");
    }
    for d in summary.route_differences.iter().flatten() {
        eprintln!("routes differ at {} m/s: {}", d.speed_m_s, d.reason);
    }
}

/// Release above the equilibrium of the network's time-domain check (m): ζ of the nonlinear
/// oscillation moves by at most 1e-4 at 2.5 mm (`tests/network_timedomain.rs`).
const NETWORK_CHECK_OFFSET: f64 = 2.5e-3;
/// Heave periods fitted in the network's time-domain check, after the electrical transients
/// (`timedomain::network_time_domain_zeta_in`): about three fill the 1.2 s run of
/// `tests/network_timedomain.rs`.
const NETWORK_CHECK_PERIODS: f64 = 3.0;

/// The time-domain overlay at `v`: the coil rows' 8 s run from 5 mm above the equilibrium, or
/// on a coil network `net` the run of [`NETWORK_CHECK_PERIODS`] heave periods from
/// [`NETWORK_CHECK_OFFSET`] above it (the mesh currents' time domain costs ~10x the coil rows'
/// per second of motion).
fn time_domain_point(
    model: &Maglev,
    net: Option<&NetworkModel>,
    v: f64,
    range: (f64, f64),
) -> TimeDomainPoint {
    let none = |note: String| TimeDomainPoint {
        speed_m_s: v,
        zeta: None,
        frequency_hz: None,
        half_spread: None,
        relative_rms: None,
        energy_residual: None,
        note: Some(note),
    };
    let estimate = match net {
        Some(net) => network_time_domain_zeta_in(
            model,
            net,
            v,
            range,
            NETWORK_CHECK_OFFSET,
            NETWORK_CHECK_PERIODS,
        ),
        None => time_domain_zeta_in(model, v, range, 0.005, 8.0),
    };
    match estimate {
        Ok(Some(e)) => TimeDomainPoint {
            speed_m_s: v,
            zeta: Some(e.zeta),
            frequency_hz: Some(e.frequency_hz),
            half_spread: Some(e.half_spread),
            relative_rms: Some(e.relative_rms),
            energy_residual: Some(e.energy_residual),
            note: None,
        },
        Ok(None) => none("no oscillation to fit".into()),
        Err(e) => none(e.to_string()),
    }
}

/// The CSV table: one row per mode (or per point without modes); `flagged` lists the speeds
/// where the routes differ (`routes_differ` = yes); `propulsion` names the case's
/// longitudinal model (`held`, `constant_thrust`, `speed_control`) on every row.
pub(super) fn table(points: &[StabilityPoint], flagged: &[f64], propulsion: &str) -> CsvTable {
    let mut t = CsvTable::new([
        "speed_m_s",
        "gap_m",
        "mode",
        "zeta",
        "frequency_hz",
        "exponent_re",
        "participation",
        "ambiguous",
        "dominant_dofs",
        "method",
        "outcome",
        "routes_differ",
        "note",
        "propulsion",
    ]);
    for p in points {
        let method = CsvValue::from(format!("{:?}", p.method).to_lowercase());
        let differ = CsvValue::from(if flagged.contains(&p.speed_m_s) {
            "yes"
        } else {
            "no"
        });
        match &p.outcome {
            Outcome::Modes { modes } => {
                for m in modes {
                    t.push(vec![
                        p.speed_m_s.into(),
                        p.gap_m.into(),
                        m.dof.as_str().into(),
                        m.zeta.into(),
                        m.frequency_hz.into(),
                        m.exponent_re.into(),
                        m.participation.into(),
                        (if m.ambiguous { "yes" } else { "no" }).into(),
                        m.dominant().into(),
                        method.clone(),
                        m.tag().into(),
                        differ.clone(),
                        m.ambiguity.clone().map_or(CsvValue::Empty, CsvValue::from),
                        propulsion.into(),
                    ]);
                }
            }
            Outcome::NoEquilibrium { .. } | Outcome::Failed { .. } => {
                let tag = if matches!(p.outcome, Outcome::Failed { .. }) {
                    "failed"
                } else {
                    "no_equilibrium"
                };
                let e = CsvValue::Empty;
                let note = match &p.outcome {
                    Outcome::Failed { message } => message.clone(),
                    Outcome::NoEquilibrium { reason } => reason.clone(),
                    Outcome::Modes { .. } => String::new(),
                };
                t.push(vec![
                    p.speed_m_s.into(),
                    p.gap_m.into(),
                    e.clone(),
                    e.clone(),
                    e.clone(),
                    e.clone(),
                    e.clone(),
                    e.clone(),
                    e,
                    method.clone(),
                    tag.into(),
                    differ.clone(),
                    note.into(),
                    propulsion.into(),
                ]);
            }
        }
    }
    t
}
