//! `maglev-damping stability [CASE] --speeds A:B:STEP [--method floquet] [--out DIR] [--json]`:
//! damping factor against speed (report Figure 11) and the critical speeds.

use super::args::{load_case, out_dir, parse_speeds};
use super::AppError;
use maglev_damping::figures::stability::damping_figure;
use maglev_damping::model::Maglev;
use maglev_damping::report::{prepare_output_dir, write_json, CsvTable, CsvValue};
use maglev_damping::stability::curve::{critical_speeds, stability_curve, Method, Outcome, StabilityPoint};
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
    /// Print the points and critical speeds as JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    Floquet,
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    case: &'a str,
    critical_speeds_m_s: &'a [f64],
    points: &'a [StabilityPoint],
}

/// Run `stability`.
pub fn run(a: StabilityArgs) -> Result<(), AppError> {
    let case = load_case(&a.case)?;
    let speeds = parse_speeds(&a.speeds)?;
    let method = match a.method {
        MethodArg::Floquet => Method::Floquet,
    };
    let model = Maglev::from_case(&case);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let points = stability_curve(&model, &speeds, range, method);
    let critical = critical_speeds(&model, &points, range, method);

    let dir = prepare_output_dir(&out_dir(&a.out, "stability", &case))?;
    table(&points).write(&dir.join("stability.csv"))?;
    let summary = Summary { case: &case.name, critical_speeds_m_s: &critical, points: &points };
    write_json(&dir.join("stability.json"), &summary)?;
    let title = format!("Magnetic damping factor against speed, {}", case.name);
    damping_figure(&title, &[(format!("{method:?}").to_lowercase(), &points)], &[]).write(&dir.join("damping"))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary).map_err(|e| AppError::Output(e.to_string()))?);
    } else {
        let list: Vec<String> = critical.iter().map(|v| format!("{v:.3}")).collect();
        eprintln!("{} speeds; critical speeds (ζ = 0): [{}] m/s; wrote {}", points.len(), list.join(", "), dir.display());
    }
    Ok(())
}

fn table(points: &[StabilityPoint]) -> CsvTable {
    let mut t = CsvTable::new(["speed_m_s", "gap_m", "mode", "zeta", "frequency_hz", "exponent_re", "participation", "ambiguous", "method", "outcome"]);
    for p in points {
        let method = CsvValue::from(format!("{:?}", p.method).to_lowercase());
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
                        method.clone(),
                        "modes".into(),
                    ]);
                }
            }
            Outcome::NoEquilibrium { .. } | Outcome::Failed { .. } => {
                let tag = if matches!(p.outcome, Outcome::Failed { .. }) { "failed" } else { "no_equilibrium" };
                let e = CsvValue::Empty;
                t.push(vec![p.speed_m_s.into(), p.gap_m.into(), e.clone(), e.clone(), e.clone(), e.clone(), e.clone(), e, method.clone(), tag.into()]);
            }
        }
    }
    t
}
