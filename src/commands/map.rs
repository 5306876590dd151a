//! `maglev-damping map [CASE] --speeds A:B:STEP --vary FIELD=A:B:STEP [--vary ...]
//! [--method floquet|hill|both] [--cut VALUE] [--shard I/N] [--resume] [--out DIR] [--json]`:
//! the least-damped ζ over speed × case fields, in parallel, journalled, resumable, shardable.
//! `--method both` computes every point by Floquet and Hill and marks the points where they
//! differ (`routes_differ`, the reason in `note`, listed on stderr).

use super::args::{load_case, out_dir, parse_speeds};
use super::AppError;
use indicatif::ProgressBar;
use maglev_damping::case::Case;
use maglev_damping::figures::map::{cut_index, other_combinations, zeta_cut, zeta_map};
use maglev_damping::model::Maglev;
use maglev_damping::network::steady::NetworkModel;
use maglev_damping::report::output::OutputBatch;
use maglev_damping::report::{open_output_dir, write_atomic, CsvTable, CsvValue};
use maglev_damping::stability::curve::ROUTE_AGREEMENT;
use maglev_damping::sweep::{
    build_models, check_vary_texts, critical_speeds_of_map, field_value, parse_range, prepare_run,
    run_points, write_manifest, Axis, CriticalSpeed, GridSpec, MapMethod, PointModel, PointRow,
    Shard, ShardManifest, SweepError, SYNC_INTERVAL,
};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Arguments of `map`.
#[derive(clap::Args)]
pub struct MapArgs {
    /// Case file (TOML) or embedded case name; default: the embedded report Table 1 case.
    case: Option<PathBuf>,
    /// Speeds, `A:B:STEP` (m/s) or an increasing comma list.
    #[arg(long, default_value = "5:60:1")]
    speeds: String,
    /// A varied numeric case field by dotted path and its values, e.g.
    /// `magnets.pole_pitch_m=1.6:2.0:0.1`; repeat for more fields (the first is the heat map's y axis).
    #[arg(long, value_name = "FIELD=A:B:STEP", required = true)]
    vary: Vec<String>,
    /// Eigenvalue route; `both`: Floquet, every point checked against Hill (routes_differ).
    #[arg(long, value_enum, default_value_t = MethodArg::Floquet)]
    method: MethodArg,
    /// Take the least-damped ζ over the modes of this free coordinate only (`z`, `pitch`,
    /// `body.z`, ...; repeat for several); default: every mode. With a free surge under
    /// constant thrust the least damped is the surge's static instability: `--mode z` maps
    /// the heave.
    #[arg(long = "mode", value_name = "COORDINATE")]
    modes: Vec<String>,
    /// Value of the first varied field for the ζ-against-speed cut (nearest grid value);
    /// default: the case's own value if in range, else the middle value.
    #[arg(long, allow_negative_numbers = true)]
    cut: Option<f64>,
    /// Compute only shard I of N (points with index mod N = I - 1); join shards with `merge`.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Continue the run in --out: keep its finished points, compute the missing ones.
    #[arg(long)]
    resume: bool,
    /// Output folder (default reports/map/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print map.json on stdout (whole maps only).
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum MethodArg {
    Floquet,
    Hill,
    Both,
}

/// A sweep error as a command error: bad input exits 2, failed writes 1.
pub(super) fn sweep_error(e: SweepError) -> AppError {
    if e.is_input() {
        AppError::Input(e.to_string())
    } else {
        AppError::Output(e.to_string())
    }
}

/// `FIELD=A:B:STEP` as an axis.
fn parse_vary(text: &str) -> Result<Axis, AppError> {
    let (field, range) = text.split_once('=').ok_or_else(|| {
        AppError::Input(format!(
            "--vary `{text}`: expected FIELD=A:B:STEP, e.g. magnets.pole_pitch_m=1.6:2.0:0.1"
        ))
    })?;
    let field = field.trim().to_string();
    let values = parse_range(&format!("--vary {field}"), range).map_err(sweep_error)?;
    Ok(Axis { field, values })
}

/// The first-axis value index of the cut: `--cut` (which must lie in the axis's range), else
/// the case's own value if in range, else the middle value.
pub(super) fn resolve_cut(spec: &GridSpec, cut: Option<f64>) -> Result<usize, AppError> {
    let axis = &spec.vary[0];
    let (lo, hi) = (axis.values[0], axis.values[axis.values.len() - 1]);
    let in_range = |v: f64| v >= lo && v <= hi;
    match cut {
        Some(v) if in_range(v) => Ok(cut_index(spec, v)),
        Some(v) => Err(AppError::Input(format!(
            "--cut {v} is not allowed: must be in [{lo}, {hi}], the range of {}",
            axis.field
        ))),
        None => Ok(field_value(&spec.case, &axis.field)
            .filter(|&v| in_range(v))
            .map_or((axis.values.len() - 1) / 2, |v| cut_index(spec, v))),
    }
}

/// The checked inputs of a map: the grid, the case of every field combination, the shard and
/// the cut index. Reads the case file only; nothing is written.
pub(super) struct MapPlan {
    case: Case,
    spec: GridSpec,
    cases: Vec<Case>,
    shard: Shard,
    cut: usize,
    /// On a `[network]` case, the coil network of every combination (built once, by the
    /// check).
    nets: Option<Vec<NetworkModel>>,
}

/// Every input check of `map`, before any output.
pub(super) fn plan(a: &MapArgs) -> Result<MapPlan, AppError> {
    let case = load_case(&a.case)?;
    let speeds = parse_speeds(&a.speeds)?;
    check_vary_texts(&a.vary).map_err(sweep_error)?;
    let vary = a
        .vary
        .iter()
        .map(|v| parse_vary(v))
        .collect::<Result<Vec<_>, _>>()?;
    let method = match a.method {
        MethodArg::Floquet => MapMethod::Floquet,
        MethodArg::Hill => MapMethod::Hill,
        MethodArg::Both => MapMethod::Both,
    };
    let shard = a
        .shard
        .as_deref()
        .map_or(Ok(Shard::WHOLE), Shard::parse)
        .map_err(sweep_error)?;
    let spec = GridSpec::new(case.clone(), method, speeds, vary)
        .and_then(|g| g.with_modes(a.modes.clone()))
        .map_err(sweep_error)?;
    let cases = spec.cases().map_err(sweep_error)?;
    check_work(&spec, &cases)?;
    let nets = match case.network {
        Some(_) => Some(check_network_map(&spec, &cases)?),
        None => None,
    };
    let cut = resolve_cut(&spec, a.cut)?;
    Ok(MapPlan {
        case,
        spec,
        cases,
        shard,
        cut,
        nets,
    })
}

/// The field values of combination `combo`: `field = value, ...`.
fn combo_label(spec: &GridSpec, combo: usize) -> String {
    let at: Vec<String> = spec
        .vary
        .iter()
        .zip(spec.combo_values(combo))
        .map(|(a, v)| format!("{} = {v}", a.field))
        .collect();
    at.join(", ")
}

/// What a map on a coil network needs (exit 2 otherwise): the propulsion held (either route)
/// and a unit that builds at every field combination (a varied field can make loops
/// meet or a unit lose its meshes; the first such combination is named). Returns the network
/// of every combination, built in parallel, for the points.
fn check_network_map(spec: &GridSpec, cases: &[Case]) -> Result<Vec<NetworkModel>, AppError> {
    let name = &spec.case.name;
    super::network::check_routes(&spec.case, "map")?;
    let built: Vec<_> = cases
        .par_iter()
        .map(maglev_damping::network::from_case::network_model)
        .collect();
    built
        .into_iter()
        .enumerate()
        .map(|(combo, net)| {
            match net {
                Some(Ok(net)) => Ok(net),
                Some(Err(e)) => Err(format!("[network]: {e}")),
                None => Err("has no [network] block".into()),
            }
            .map_err(|why| {
                AppError::Input(format!(
                    "--vary {}: case {name}: {why}",
                    combo_label(spec, combo)
                ))
            })
        })
        .collect()
}

/// The models of the combinations of the points `todo` with the networks of
/// [`check_network_map`] (as [`build_models`], without building the units again).
fn models_with_nets(
    spec: &GridSpec,
    cases: &[Case],
    todo: &[usize],
    nets: Vec<NetworkModel>,
) -> Vec<Option<PointModel>> {
    let mut needed = vec![false; cases.len()];
    for &i in todo {
        needed[spec.split(i).1] = true;
    }
    cases
        .par_iter()
        .zip(nets)
        .zip(needed)
        .map(|((case, net), need)| {
            need.then(|| {
                let mut model = PointModel {
                    maglev: Maglev::from_case(case),
                    network: Some(Ok(net)),
                };
                model.tabulate(case, maglev_damping::sweep::table_speeds(spec));
                model
            })
        })
        .collect()
}

/// The work size of every combination's case ([`maglev_damping::resources`]); the first over a
/// limit is refused naming its field values.
pub(super) fn check_work(spec: &GridSpec, cases: &[Case]) -> Result<(), AppError> {
    for (combo, case) in cases.iter().enumerate() {
        if let Err(m) = maglev_damping::resources::WorkSize::of(case).check() {
            return Err(AppError::Input(format!(
                "--vary {}: {m}",
                combo_label(spec, combo)
            )));
        }
    }
    Ok(())
}

/// Computes the points `todo`, each appended to the journal as it finishes (synced by a
/// background thread each [`SYNC_INTERVAL`] and at the end).
fn compute_points(
    spec: &GridSpec,
    cases: &[Case],
    todo: &[usize],
    nets: Option<Vec<NetworkModel>>,
    journal: maglev_damping::sweep::Journal,
) -> Result<Vec<PointRow>, AppError> {
    let models = match nets {
        Some(nets) => models_with_nets(spec, cases, todo, nets),
        None => build_models(spec, cases, todo),
    };
    let journal = Mutex::new(journal);
    let progress = Progress::new(todo.len());
    let running = AtomicBool::new(true);
    let fresh = std::thread::scope(|scope| {
        // Rows reach the disk within two SYNC_INTERVALs of being written, even when points are
        // slow (a failed sync here is reported by the final one).
        let syncer = scope.spawn(|| {
            while running.load(Ordering::Acquire) {
                std::thread::park_timeout(SYNC_INTERVAL);
                let _ = journal
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .sync_if_due();
            }
        });
        // Stops the syncer however the points end (also on a panic, which the scope would
        // otherwise wait on forever).
        let _stop = StopOnDrop(&running, syncer.thread().clone());
        run_points(spec, cases, &models, todo, |row| {
            journal
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .append(row)?;
            progress.tick();
            Ok::<(), SweepError>(())
        })
    })
    .map_err(sweep_error)?;
    journal
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .sync()
        .map_err(sweep_error)?;
    progress.finish();
    Ok(fresh)
}

/// Run `map`.
pub fn run(a: MapArgs) -> Result<(), AppError> {
    let MapPlan {
        case,
        spec,
        cases,
        shard,
        cut,
        nets,
    } = plan(&a)?;
    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "map", &case), "map")?;
    let (journal, done) = prepare_run(&dir, &spec, shard, a.resume).map_err(sweep_error)?;
    let mine = shard.points(spec.n_points());
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|&i| done.binary_search_by_key(&i, |r| r.index).is_err())
        .collect();
    eprintln!(
        "map: {} points ({} speeds x {} combinations), shard {shard}: {} points, {} already done, {} to compute",
        spec.n_points(),
        spec.speeds_m_s.len(),
        spec.n_combos(),
        mine.len(),
        done.len(),
        todo.len()
    );
    let fresh = compute_points(&spec, &cases, &todo, nets, journal)?;
    let mut rows = done;
    rows.extend(fresh);
    rows.sort_by_key(|r| r.index);
    write_manifest(
        &dir,
        &ShardManifest::new(shard, spec.n_points(), rows.len()),
    )
    .map_err(sweep_error)?;
    if shard.count > 1 {
        eprintln!("shard {shard}: all {} points done in {}; join the shards with `maglev-damping merge DIR...`", rows.len(), dir.display());
        if a.json {
            let status = ShardJson {
                shard: shard.to_string(),
                points: rows.len(),
                dir: dir.display().to_string(),
                journal: dir
                    .join(maglev_damping::sweep::JOURNAL_FILE)
                    .display()
                    .to_string(),
                next: "join the shards with `maglev-damping merge DIR... --json`",
            };
            super::print_json(&status)?;
        }
        return Ok(());
    }
    // All files or none: a failure midway leaves the previous files of `dir` as they were.
    let batch = OutputBatch::begin();
    let json = write_map(&dir, &spec, &cases, &rows, cut)?;
    batch.commit()?;
    finish_map(&dir, &json, a.json);
    Ok(())
}

/// What `map --shard I/N --json` prints: a shard has no map of its own.
#[derive(serde::Serialize)]
struct ShardJson {
    shard: String,
    points: usize,
    dir: String,
    journal: String,
    next: &'static str,
}

/// After the files of a map are in place: `map.json` as written (`json`), or the summary line.
pub(super) fn finish_map(dir: &Path, written: &WrittenMap, json: bool) {
    if json {
        print!("{}", written.json);
    } else {
        eprintln!("{}; wrote {}", written.summary, dir.display());
    }
}

/// What [`write_map`] wrote: the text of `map.json` and a one-line summary.
pub(super) struct WrittenMap {
    json: String,
    summary: String,
}

/// Clears the flag and wakes the thread when dropped.
struct StopOnDrop<'a>(&'a AtomicBool, std::thread::Thread);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
        self.1.unpark();
    }
}

#[derive(serde::Serialize)]
struct MapJson<'a> {
    case: &'a str,
    method: &'a str,
    speeds_m_s: &'a [f64],
    vary: &'a [Axis],
    points: &'a [PointRow],
    critical_speeds: &'a [CriticalSpeed],
    /// Maps by both routes: the agreement tolerance of `routes_differ`.
    #[serde(skip_serializing_if = "Option::is_none")]
    route_agreement: Option<f64>,
    /// Maps by both routes: the largest |ζ_Floquet - ζ_Hill| over the points.
    #[serde(skip_serializing_if = "Option::is_none")]
    max_route_difference: Option<f64>,
    /// Maps by both routes: the indices of the points where the routes differ.
    #[serde(skip_serializing_if = "Option::is_none")]
    routes_differ: Option<Vec<usize>>,
}

/// Most points listed one by one on stderr where the routes differ (the rest are counted; all
/// are in map.csv and map.json).
const LISTED_DIFFERENCES: usize = 20;

/// `speed, field = value, ...` of a row.
fn point_label(spec: &GridSpec, row: &PointRow) -> String {
    let fields: Vec<String> = spec
        .vary
        .iter()
        .zip(&row.values)
        .map(|(a, v)| format!("{} = {v}", a.field))
        .collect();
    format!("{} m/s, {}", row.speed_m_s, fields.join(", "))
}

/// `critical.csv`: a row per critical speed with its combination's field values.
fn critical_table(fields: &[String], critical: &[CriticalSpeed]) -> CsvTable {
    let mut crit = CsvTable::new(
        ["combo".to_string()]
            .into_iter()
            .chain(fields.iter().cloned())
            .chain(["branch".into(), "critical_speed_m_s".into()]),
    );
    for c in critical {
        let mut row: Vec<CsvValue> = vec![c.combo.into()];
        row.extend(c.values.iter().map(|&v| CsvValue::from(v)));
        row.extend([c.branch.into(), c.speed_m_s.into()]);
        crit.push(row);
    }
    crit
}

/// The summary lines of a written map: points, critical speeds and where the routes differ.
fn summary_text(
    spec: &GridSpec,
    rows: &[PointRow],
    critical: &[CriticalSpeed],
    differ: &[&PointRow],
    max_difference: f64,
) -> String {
    let list: Vec<String> = critical
        .iter()
        .map(|c| format!("{:.3}", c.speed_m_s))
        .collect();
    let no_result = rows.iter().filter(|r| r.zeta.is_none()).count();
    let mut summary = format!(
        "map: {} points ({no_result} without a damping factor); critical speeds [{}] m/s",
        rows.len(),
        list.join(", "),
    );
    if spec.method.check().is_some() {
        summary.push_str(&format!(
            "\nmap: Floquet and Hill differ by more than {ROUTE_AGREEMENT:e} (or one has no modes) at {} of {} points; largest |ζ_Floquet - ζ_Hill| {max_difference:.2e}",
            differ.len(),
            rows.len()
        ));
        for r in differ.iter().take(LISTED_DIFFERENCES) {
            summary.push_str(&format!(
                "\nroutes differ at {}: {}",
                point_label(spec, r),
                r.note
            ));
        }
        if differ.len() > LISTED_DIFFERENCES {
            summary.push_str(&format!(
                "\n... and {} more (routes_differ in map.csv)",
                differ.len() - LISTED_DIFFERENCES
            ));
        }
    }
    summary
}

/// Writes the tables and figures of a complete map (`rows` ordered by point index) into `dir`:
/// `map.csv`, `map.json`, `critical.csv`, `zeta-map[-K].{svg,png}`, `zeta-cut.{svg,png}`.
/// Shared by `map` and `merge`, so that a merged map gives the same files as one run. Call it
/// inside an [`OutputBatch`] and print with [`finish_map`] after the commit.
pub(super) fn write_map(
    dir: &Path,
    spec: &GridSpec,
    cases: &[Case],
    rows: &[PointRow],
    cut: usize,
) -> Result<WrittenMap, AppError> {
    eprintln!(
        "map: root-finding the critical speeds of {} field combinations",
        spec.n_combos()
    );
    let critical = critical_speeds_of_map(spec, cases, rows);
    let fields: Vec<String> = spec.vary.iter().map(|a| a.field.clone()).collect();
    let mut table = CsvTable::new(PointRow::header(&fields));
    table.rows = rows.iter().map(PointRow::csv_values).collect();
    table.write(&dir.join("map.csv"))?;
    let crit = critical_table(&fields, &critical);
    crit.write(&dir.join("critical.csv"))?;
    let both = spec.method.check().is_some();
    let differ: Vec<&PointRow> = rows
        .iter()
        .filter(|r| r.routes_differ == Some(true))
        .collect();
    let max_difference = rows
        .iter()
        .filter_map(|r| r.route_difference)
        .fold(0.0, f64::max);
    let summary = MapJson {
        case: &spec.case.name,
        method: spec.method.name(),
        speeds_m_s: &spec.speeds_m_s,
        vary: &spec.vary,
        points: rows,
        critical_speeds: &critical,
        route_agreement: both.then_some(ROUTE_AGREEMENT),
        max_route_difference: both.then_some(max_difference),
        routes_differ: both.then(|| differ.iter().map(|r| r.index).collect()),
    };
    let json = maglev_damping::report::json_text(&summary).map_err(|e| {
        AppError::Output(format!(
            "cannot serialise {}: {e}",
            dir.join("map.json").display()
        ))
    })?;
    write_atomic(&dir.join("map.json"), json.as_bytes())?;
    let maps = other_combinations(spec);
    for (k, others) in maps.iter().enumerate() {
        let stem = if maps.len() == 1 {
            "zeta-map".to_string()
        } else {
            format!("zeta-map-{}", k + 1)
        };
        zeta_map(spec, rows, &critical, others).write(&dir.join(stem))?;
    }
    zeta_cut(spec, rows, &critical, cut).write(&dir.join("zeta-cut"))?;
    let summary = summary_text(spec, rows, &critical, &differ, max_difference);
    Ok(WrittenMap { json, summary })
}

/// Writes the grid spec of a merged map into its output folder.
pub(super) fn write_spec_copy(dir: &Path, spec: &GridSpec) -> Result<(), AppError> {
    Ok(write_atomic(
        &dir.join("grid.toml"),
        spec.to_toml().as_bytes(),
    )?)
}

/// Progress on stderr: a bar with rate and ETA on a terminal, otherwise a plain line every
/// [`PLAIN_EVERY`] or tenth of the run.
struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
    done: AtomicUsize,
    start: Instant,
    last_line: Mutex<Instant>,
}

/// Longest interval between plain progress lines.
const PLAIN_EVERY: Duration = Duration::from_secs(10);

impl Progress {
    fn new(total: usize) -> Progress {
        // Not a terminal: plain lines instead (below), no bar.
        let bar = std::io::stderr().is_terminal().then(|| {
            super::progress_bar(
                total as u64,
                "{elapsed_precise} {wide_bar} {pos}/{len} points, {per_sec}, ETA {eta}",
            )
        });
        let now = Instant::now();
        Progress {
            bar,
            total,
            done: AtomicUsize::new(0),
            start: now,
            last_line: Mutex::new(now),
        }
    }

    fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(bar) = &self.bar {
            bar.inc(1);
            return;
        }
        let tenth = (self.total / 10).max(1);
        let mut last = self.last_line.lock().unwrap_or_else(|e| e.into_inner());
        if done.is_multiple_of(tenth) || last.elapsed() >= PLAIN_EVERY || done == self.total {
            *last = Instant::now();
            let rate = done as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
            let eta = (self.total - done) as f64 / rate;
            eprintln!(
                "map: {done}/{} points, {rate:.2} points/s, ETA {eta:.0} s",
                self.total
            );
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        let (done, secs) = (
            self.done.load(Ordering::Relaxed),
            self.start.elapsed().as_secs_f64(),
        );
        if done > 0 {
            eprintln!(
                "map: computed {done} points in {secs:.1} s ({:.2} points/s)",
                done as f64 / secs.max(1e-9)
            );
        }
    }
}
