//! `maglev-damping design-damper [CASE] --target-zeta Z [--speeds A:B:STEP] [--axis z]
//! [--rel-tol R] [--out DIR] [--json]`: the smallest secondary damper rate (N s/m per element
//! of `[suspension]`, along one axis) giving every mode of the bogie and car body `ζ ≥ Z` at
//! every speed (Floquet route), with the speed and mode that bind
//! ([`maglev_damping::optimize::suspension`]).
//!
//! Writes `design.json` (the result) and `design.csv` (per speed: gap, least-damped mode and
//! ζ without a damper along the axis and with the found rate). `--per-element` designs one
//! rate per element ([`maglev_damping::optimize::damper_groups`], starting from the one-rate
//! design): `design.json` holds both, `groups.csv` every mode's ζ at the designed rates. A target out of reach (the
//! rates that lock the body to the bogie give the rigid vehicle back) is an outcome:
//! `status = "not_reached"`, exit 0.

use super::args::{ascending, load_case, out_dir, parse_speeds};
use super::AppError;
use maglev_damping::geometry::Dof;
use maglev_damping::model::Maglev;
use maglev_damping::optimize::damper_groups::{per_element_groups, smallest_group_dampers};
use maglev_damping::optimize::suspension::{
    check_axis, smallest_secondary_damper, SecondaryDamper, SuspensionDesignError,
};
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{open_output_dir, write_json, CsvTable, CsvValue};
use std::path::PathBuf;

/// Arguments of `design-damper`.
#[derive(clap::Args)]
pub struct DesignDamperArgs {
    /// Case file (TOML) or embedded case name, with a `[suspension]` section.
    case: Option<PathBuf>,
    /// Target damping factor of every mode, in (-1, 1).
    #[arg(long, allow_negative_numbers = true)]
    target_zeta: f64,
    /// Speeds, `A:B:STEP` (m/s) or a comma list.
    #[arg(long, default_value = "5:60:1")]
    speeds: String,
    /// The dampers' axis: x, y or z (every element's rate along it is the design variable).
    #[arg(long, default_value = "z")]
    axis: String,
    /// One rate per element along the axis (a sequential linear programme from the one-rate
    /// design, minimising the total rate; writes `groups.csv` too).
    #[arg(long)]
    per_element: bool,
    /// Relative width of the final bracket of the rate, in [1e-6, 0.1].
    #[arg(long, default_value_t = 1e-3)]
    rel_tol: f64,
    /// Output folder (default reports/design-damper/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Every input check, before any computation or output.
pub(super) fn plan(
    a: &DesignDamperArgs,
) -> Result<(maglev_damping::case::Case, Vec<f64>, Dof), AppError> {
    let case = load_case(&a.case)?;
    let speeds = ascending(parse_speeds(&a.speeds)?);
    if !(a.target_zeta.is_finite() && a.target_zeta.abs() < 1.0) {
        return Err(AppError::Input(format!(
            "--target-zeta = {} is not allowed: must be finite, in (-1, 1)",
            a.target_zeta
        )));
    }
    if !(a.rel_tol.is_finite() && (1e-6..=0.1).contains(&a.rel_tol)) {
        return Err(AppError::Input(format!(
            "--rel-tol = {} is not allowed: must be in [1e-6, 0.1]",
            a.rel_tol
        )));
    }
    let axis = match a.axis.as_str() {
        "x" => Dof::X,
        "y" => Dof::Y,
        "z" => Dof::Z,
        other => {
            return Err(AppError::Input(format!(
                "--axis = `{other}` is not allowed: must be x, y or z"
            )))
        }
    };
    if case.suspension.is_none() {
        return Err(AppError::Input(format!(
            "case `{}` has no [suspension] section: design-damper designs the secondary dampers between the bogie and a car body (see cases/argonne-two-scm-bogie.toml)",
            case.name
        )));
    }
    let model = Maglev::from_case(&case);
    check_axis(&model, axis).map_err(|e| AppError::Input(format!("--axis = {}: {e}", a.axis)))?;
    super::args::check_thrust_limit(&case, &model, &speeds)?;
    Ok((case, speeds, axis))
}

/// Run `design-damper`.
pub fn run(a: DesignDamperArgs) -> Result<(), AppError> {
    let (case, speeds, axis) = plan(&a)?;
    let model = Maglev::from_case(&case);
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "design-damper", &case), "design-damper")?;
    if a.per_element {
        return run_per_element(&a, &case, &model, &speeds, axis, &dir);
    }
    let design = smallest_secondary_damper(&model, &speeds, range, axis, a.target_zeta, a.rel_tol)
        .map_err(|e| AppError::Input(e.to_string()))?;
    let batch = OutputBatch::begin();
    table(&design).write(&dir.join("design.csv"))?;
    write_json(&dir.join("design.json"), &design)?;
    batch.commit()?;
    if a.json {
        super::print_json(&design)?;
    } else {
        eprintln!(
            "{}: {}, damper {:.1} N s/m per element along {} ({} elements; the case has {:.1}) for zeta >= {} over {} speeds; binding {} at {} m/s; {} Floquet curves; wrote {}",
            case.name,
            design.status.name(),
            design.damper_n_s_m,
            design.axis,
            design.elements,
            design.case_damper_n_s_m,
            design.target_zeta,
            speeds.len(),
            design.binding_mode.as_deref().unwrap_or("n/a"),
            design.binding_speed_m_s.map_or("n/a".into(), |v| v.to_string()),
            design.checks,
            dir.display()
        );
    }
    Ok(())
}

/// `design-damper --per-element`: one rate per element ([`smallest_group_dampers`]).
fn run_per_element(
    a: &DesignDamperArgs,
    case: &maglev_damping::case::Case,
    model: &Maglev,
    speeds: &[f64],
    axis: Dof,
    dir: &std::path::Path,
) -> Result<(), AppError> {
    let range = (case.operating.gap_min_m, case.operating.gap_max_m);
    let input = |e: SuspensionDesignError| AppError::Input(e.to_string());
    let groups = per_element_groups(model, axis).map_err(input)?;
    let design = smallest_group_dampers(model, speeds, range, &groups, a.target_zeta, a.rel_tol)
        .map_err(input)?;
    let mut modes = CsvTable::new(["speed_m_s", "mode", "zeta"]);
    for m in &design.modes {
        modes.push(vec![
            m.speed_m_s.into(),
            m.mode.clone().into(),
            m.zeta.into(),
        ]);
    }
    let batch = OutputBatch::begin();
    table(&design.uniform).write(&dir.join("design.csv"))?;
    modes.write(&dir.join("groups.csv"))?;
    write_json(&dir.join("design.json"), &design)?;
    batch.commit()?;
    if a.json {
        return super::print_json(&design);
    }
    let rates: Vec<String> = design
        .groups
        .iter()
        .map(|g| format!("{:.1}", g.damper_n_s_m))
        .collect();
    eprintln!(
        "{}: {}, dampers [{}] N s/m along {} (elements in case order), total {:.1} against {:.1} with one rate ({:.1} each); margin {:.2e}; binding {} at {} m/s; {} LP steps ({} accepted), {} Floquet curves; wrote {}",
        case.name,
        design.status.name(),
        rates.join(", "),
        axis.name(),
        design.total_n_s_m,
        design.uniform_total_n_s_m,
        design.uniform_damper_n_s_m,
        design.margin,
        design.binding_mode.as_deref().unwrap_or("n/a"),
        design.binding_speed_m_s.map_or("n/a".into(), |v| v.to_string()),
        design.iterations,
        design.accepted,
        design.checks,
        dir.display()
    );
    Ok(())
}

fn table(d: &SecondaryDamper) -> CsvTable {
    let mut t = CsvTable::new([
        "speed_m_s",
        "gap_m",
        "mode_without",
        "zeta_without",
        "mode_with",
        "zeta_with",
    ]);
    for p in &d.points {
        let (mw, zw) = p
            .without
            .as_ref()
            .map_or((String::new(), None), |l| (l.mode.clone(), Some(l.zeta)));
        let (m, z) = p
            .with
            .as_ref()
            .map_or((String::new(), None), |l| (l.mode.clone(), Some(l.zeta)));
        t.push(vec![
            CsvValue::from(p.speed_m_s),
            CsvValue::from(p.gap_m),
            CsvValue::from(mw),
            CsvValue::from(zw),
            CsvValue::from(m),
            CsvValue::from(z),
        ]);
    }
    t
}
