//! Subcommands. Each validates all of its input before it writes anything.

mod args;
mod bogies;
mod check;
mod coil;
mod design_damper;
mod equilibrium;
mod forces;
mod map;
mod merge;
mod network;
mod optimize;
mod report;
mod simulate;
mod stability;

#[cfg(test)]
mod fuzz_tests;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// What went wrong, and which exit code it maps to.
#[derive(Debug)]
pub enum AppError {
    /// Bad arguments or case file: exit code 2.
    Input(String),
    /// Output could not be written: exit code 1.
    Output(String),
    /// A computation gave no usable result where the command needs one (a numerical failure,
    /// a non-finite number, no equilibrium where one is required): exit code 1.
    Failed(String),
}

impl From<maglev_damping::case::CaseError> for AppError {
    fn from(e: maglev_damping::case::CaseError) -> Self {
        AppError::Input(e.to_string())
    }
}

impl From<maglev_damping::report::OutputError> for AppError {
    fn from(e: maglev_damping::report::OutputError) -> Self {
        AppError::Output(e.to_string())
    }
}

impl From<maglev_damping::report::PlotError> for AppError {
    fn from(e: maglev_damping::report::PlotError) -> Self {
        AppError::Output(e.to_string())
    }
}

#[derive(Parser)]
#[command(
    name = "maglev-damping",
    version,
    about = "Magnetic damping, stability and force ripple of EDS maglev on a loop-coil guideway"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a case and print what follows from it: coil pitch, R, L, time constant, magnets, MMF, weight, gap range.
    Check(check::CheckArgs),
    /// Guideway coil electrics: resistance, inductances, time constant.
    Coil(coil::CoilArgs),
    /// Time-averaged lift, drag and ripple against speed at a fixed gap (report Figure 6).
    Forces(forces::ForcesArgs),
    /// Equilibrium gap (mean lift = weight) at a speed.
    Equilibrium(equilibrium::EquilibriumArgs),
    /// Damping factor against speed and critical speeds (report Figure 11).
    Stability(stability::StabilityArgs),
    /// Regenerate the report's study: figures, index.html and README.md under reports/.
    Report(report::ReportArgs),
    /// Time-domain run from an offset gap: gap, forces, power, energy balance, fitted damping (report Figures 7-10, 12-15).
    Simulate(simulate::SimulateArgs),
    /// Stability map: least-damped damping factor over speed x case fields, parallel, resumable, shardable.
    Map(map::MapArgs),
    /// Join the shards of a map (`map --shard I/N`) into the tables and figures of one run.
    Merge(merge::MergeArgs),
    /// Smallest secondary damper rate (bogie to car body) giving every mode ζ >= a target over a speed range, with the binding speed and mode.
    DesignDamper(design_damper::DesignDamperArgs),
    /// Geometry that minimises lift and drag ripple (sequential convex programming, Clarabel, several starts).
    Optimize(optimize::OptimizeArgs),
}

/// Parse the command line, run, and map the outcome to an exit code.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    faer_sequential();
    let result = match cli.command {
        Command::Check(a) => check::run(a),
        Command::Coil(a) => coil::run(a),
        Command::Forces(a) => forces::run(a),
        Command::Equilibrium(a) => equilibrium::run(a),
        Command::Stability(a) => stability::run(a),
        Command::Report(a) => report::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Map(a) => map::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Optimize(a) => optimize::run(a),
        Command::DesignDamper(a) => design_damper::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (code, message) = e.exit();
            eprintln!("{message}");
            ExitCode::from(code)
        }
    }
}

impl AppError {
    /// The exit code and the line printed on stderr.
    fn exit(&self) -> (u8, String) {
        match self {
            AppError::Input(msg) => (2, format!("error: {msg}")),
            AppError::Output(msg) => (1, format!("error: {msg}")),
            AppError::Failed(msg) => (1, format!("error: computation failed: {msg}")),
        }
    }
}

/// Prints `value` on stdout as pretty JSON with a final newline: the `--json` output of every
/// command (the same text as its JSON files, [`maglev_damping::report::json_text`]).
pub(crate) fn print_json<T: serde::Serialize + ?Sized>(value: &T) -> Result<(), AppError> {
    let text = maglev_damping::report::json_text(value)
        .map_err(|e| AppError::Output(format!("cannot serialise the JSON output: {e}")))?;
    print!("{text}");
    Ok(())
}

/// A progress bar of `len` steps drawn on stderr with `template` when stderr is a terminal;
/// hidden otherwise (logs and pipes get no control characters).
pub(crate) fn progress_bar(len: u64, template: &str) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    let bar = ProgressBar::new(len);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar
}

/// faer's default parallelism is slower than sequential at our matrix sizes; parallelism comes
/// from sweeping points with rayon instead.
fn faer_sequential() {
    faer::set_global_parallelism(faer::Par::Seq);
}

#[cfg(test)]
mod exit_tests {
    use super::AppError;

    /// Bad input exits 2; output and failed computations exit 1, a failed computation saying
    /// so (it used to be reported as output that could not be written).
    #[test]
    fn each_error_has_its_exit_code_and_words() {
        assert_eq!(AppError::Input("x".into()).exit(), (2, "error: x".into()));
        assert_eq!(AppError::Output("x".into()).exit(), (1, "error: x".into()));
        let (code, line) = AppError::Failed("no equilibrium".into()).exit();
        assert_eq!(code, 1);
        assert_eq!(line, "error: computation failed: no equilibrium");
    }
}
