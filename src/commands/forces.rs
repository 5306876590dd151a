//! `maglev-damping forces [CASE] --speeds A:B:STEP --gap G [--out DIR] [--json]` (report Figure 6).

use super::args::{check_gap, load_case, out_dir, parse_speeds};
use super::AppError;
use maglev_damping::case::Case;
use maglev_damping::figures::forces::{forces_figure, ripple_figure};
use maglev_damping::model::Maglev;
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{open_output_dir, CsvTable, CsvValue};
use maglev_damping::steady::{force_curve, ForceRow};
use std::path::PathBuf;

/// Arguments of `forces`.
#[derive(clap::Args)]
pub struct ForcesArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Speeds, `A:B:STEP` (m/s) or a comma list.
    #[arg(long, default_value = "2:120:2")]
    speeds: String,
    /// Gap between magnet and coil planes (m).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    gap: f64,
    /// Coil network cases: height z of the magnets' centres (body origin) in the frame of the
    /// loop centres (m); default: the null line (mean height of the loops' centres) minus 3 cm.
    #[arg(long, allow_negative_numbers = true)]
    z: Option<f64>,
    /// Coil network cases: lateral offset y of the vehicle (m).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    y: f64,
    /// Output folder (default reports/forces/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also print the rows as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Every input of `forces`, checked: the case, the speeds and the gap.
pub(super) fn plan(a: &ForcesArgs) -> Result<(Case, Vec<f64>, f64), AppError> {
    let case = load_case(&a.case)?;
    let speeds = parse_speeds(&a.speeds)?;
    if case.network.is_some() {
        for (name, v) in [("--z", a.z.unwrap_or(0.0)), ("--y", a.y)] {
            if !v.is_finite() || v.abs() > 50.0 {
                return Err(AppError::Input(format!(
                    "{name} = {v:?} m is not allowed: must be a finite number in [-50, 50] m"
                )));
            }
        }
        super::network::check_lateral(&case, a.y)?;
        return Ok((case, speeds, a.z.unwrap_or(f64::NAN)));
    }
    let gap = check_gap("--gap", a.gap, &case)?;
    Ok((case, speeds, gap))
}

/// Run `forces`.
pub fn run(a: ForcesArgs) -> Result<(), AppError> {
    let (case, speeds, gap) = plan(&a)?;
    // The folder is checked and locked before the work, so a bad or busy --out costs nothing.
    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "forces", &case), "forces")?;
    let rows = match super::network::model(&case) {
        Some(net) => {
            let net = net?;
            let z = if gap.is_nan() {
                super::network::null_line_z(&net) - 0.03
            } else {
                gap
            };
            super::network::force_rows(&net, &speeds, a.y, z)
        }
        None => force_curve(&Maglev::from_case(&case), &speeds, gap),
    };
    let gap = rows.first().map_or(gap, |r| r.gap_m);
    check_finite(&rows)?;

    // All files or none: a failure midway leaves the previous files of `dir` as they were.
    let batch = OutputBatch::begin();
    table(&rows).write(&dir.join("forces.csv"))?;
    forces_figure(&rows, &case.name).write(&dir.join("forces"))?;
    ripple_figure(&rows, &case.name).write(&dir.join("ripple"))?;
    batch.commit()?;
    if a.json {
        super::print_json(&rows)?;
    } else {
        let best = rows.iter().map(|r| r.lift_to_drag).fold(f64::MIN, f64::max);
        // On a coil network the height z of the magnets' centres takes the gap's place.
        let what = if case.network.is_some() { "z" } else { "gap" };
        eprintln!(
            "{} speeds, {what} {gap} m: max lift/drag {best:.2}; wrote {}",
            rows.len(),
            dir.display()
        );
    }
    Ok(())
}

/// Every number of every row finite, else an error naming the speed and the quantity (issue 21:
/// a non-finite result is a message, never a number in a table); nothing is written then.
fn check_finite(rows: &[ForceRow]) -> Result<(), AppError> {
    for r in rows {
        let t = table(std::slice::from_ref(r));
        let bad = t
            .header
            .iter()
            .zip(&t.rows[0])
            .find(|(_, v)| matches!(v, CsvValue::Num(x) if !x.is_finite()));
        if let Some((name, CsvValue::Num(x))) = bad {
            return Err(AppError::Failed(format!(
                "no finite result at {} m/s, gap {} m: {name} = {x}; the case is outside what the model computes (nothing written)",
                r.speed_m_s, r.gap_m
            )));
        }
    }
    Ok(())
}

fn table(rows: &[ForceRow]) -> CsvTable {
    let h = rows.first().map_or(0, |r| r.lift_harmonics.len().min(4));
    let mut header: Vec<String> = [
        "speed_m_s",
        "gap_m",
        "lift_n",
        "drag_n",
        "lateral_n",
        "lift_to_drag",
        "lift_ripple_pp",
        "drag_ripple_pp",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend((1..=h).map(|k| format!("lift_h{k}")));
    header.extend((1..=h).map(|k| format!("drag_h{k}")));
    header.extend([
        "resistive_power_w".to_string(),
        "energy_residual".to_string(),
    ]);
    let mut t = CsvTable::new(header);
    for r in rows {
        let mut row: Vec<CsvValue> = [
            r.speed_m_s,
            r.gap_m,
            r.lift_n,
            r.drag_n,
            r.lateral_n,
            r.lift_to_drag,
            r.lift_ripple_pp,
            r.drag_ripple_pp,
        ]
        .into_iter()
        .map(CsvValue::from)
        .collect();
        row.extend(r.lift_harmonics.iter().take(h).map(|&x| CsvValue::from(x)));
        row.extend(r.drag_harmonics.iter().take(h).map(|&x| CsvValue::from(x)));
        row.extend([
            CsvValue::from(r.resistive_power_w),
            CsvValue::from(r.energy_residual),
        ]);
        t.push(row);
    }
    t
}
