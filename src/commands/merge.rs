//! `maglev-damping merge DIR... [--cut VALUE] [--out DIR] [--json]`: joins the shards of a map
//! (`map --shard I/N`) into the same tables and figures as one run.

use super::args::out_dir;
use super::map::{check_work, finish_map, resolve_cut, sweep_error, write_map, write_spec_copy};
use super::AppError;
use maglev_damping::case::Case;
use maglev_damping::report::open_output_dir;
use maglev_damping::report::output::OutputBatch;
use maglev_damping::sweep::{merge_dirs, GridSpec, PointRow};
use std::path::PathBuf;

/// Arguments of `merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shard directories (each written by `map --shard I/N --out DIR`), all shards of one map.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Value of the first varied field for the ζ-against-speed cut, as for `map`.
    #[arg(long, allow_negative_numbers = true)]
    cut: Option<f64>,
    /// Output folder (default reports/map/<case>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print map.json on stdout.
    #[arg(long)]
    json: bool,
}

/// Every input of `merge`, checked: the shards (read, never written), their cases and the cut.
pub(super) fn plan(a: &MergeArgs) -> Result<(GridSpec, Vec<PointRow>, Vec<Case>, usize), AppError> {
    let (spec, rows) = merge_dirs(&a.dirs).map_err(sweep_error)?;
    let cases = spec.cases().map_err(sweep_error)?;
    check_work(&spec, &cases)?;
    let cut = resolve_cut(&spec, a.cut)?;
    Ok((spec, rows, cases, cut))
}

/// Run `merge`.
pub fn run(a: MergeArgs) -> Result<(), AppError> {
    let (spec, rows, cases, cut) = plan(&a)?;
    eprintln!(
        "merge: {} shard directories, {} points",
        a.dirs.len(),
        rows.len()
    );
    let (dir, _lock) = open_output_dir(&out_dir(&a.out, "map", &spec.case), "merge")?;
    // All files or none: a failure midway leaves the previous files of `dir` as they were.
    let batch = OutputBatch::begin();
    write_spec_copy(&dir, &spec)?;
    let written = write_map(&dir, &spec, &cases, &rows, cut)?;
    batch.commit()?;
    // What was written, from memory: never a file read back (issue 21 item 5).
    finish_map(&dir, &written, a.json);
    Ok(())
}
