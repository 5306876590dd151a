//! Argument-parser fuzz: random and mutated argument vectors for every subcommand go through
//! the clap parser and, when they parse, through the command's own input checks (the `plan`
//! functions that run before any computation or output). Nothing may panic or hang, and every
//! rejection is a clean message.
//!
//! Deterministic: fixed proptest seed [`SEED`]; [`ARGV_CASES`] + [`RANGE_CASES`] cases per run.
//! A failure is shrunk and its seed kept in `proptest-regressions/commands/fuzz_tests.txt`.
//! `map` and `stability` go through their `plan` too. `report` takes no input but its output
//! directory and `--quick`, so for it the clap layer is fuzzed here.

use super::{AppError, Cli, Command};
use clap::Parser;
use maglev_damping::case::Case;
use maglev_damping::stability::curve::Method;
use maglev_damping::sweep::{parse_range, Axis, GridSpec, Shard};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::time::{Duration, Instant};

/// proptest seed of every run (reproducible counts).
const SEED: u64 = 0x9_2024_0009;
/// Argument vectors per run.
const ARGV_CASES: u32 = 3000;
/// Direct range / shard / grid strings per run.
const RANGE_CASES: u32 = 3000;
/// Longest an input check may take: checks parse and validate only (the slowest, `optimize`
/// without `--gap`, solves one equilibrium, ~10 ms); far more means a hang.
const CHECK_TIME_LIMIT: Duration = Duration::from_secs(2);
/// Longest message a rejection may produce (the inputs here are < 100 characters; a TOML
/// syntax error adds its source line and a caret).
const MAX_MESSAGE: usize = 2000;

const SUBCOMMANDS: [&str; 10] = [
    "design-damper",
    "coil",
    "forces",
    "equilibrium",
    "stability",
    "report",
    "simulate",
    "map",
    "merge",
    "optimize",
];

/// Every long option of every subcommand (plus a few that exist nowhere).
const FLAGS: [&str; 32] = [
    "--axis",
    "--rel-tol",
    "--speeds",
    "--gap",
    "--speed",
    "--json",
    "--out",
    "--method",
    "--check-time-domain",
    "--target-zeta",
    "--initial-gap",
    "--distance",
    "--duration",
    "--start",
    "--hold",
    "--rtol",
    "--vary",
    "--cut",
    "--shard",
    "--resume",
    "--harmonics",
    "--starts",
    "--max-iterations",
    "--lift-drag-min",
    "--zeta-min",
    "--landscape",
    "--help",
    "--version",
    "--",
    "-",
    "--no-such-flag",
    "--speeds=",
];

const FIELDS: [&str; 8] = [
    "magnets.pole_pitch_m",
    "magnets.count",
    "guideway.coil_length_m",
    "vehicle.mass_kg",
    "vehicle.inertia_kg_m2[1]",
    "numerics.samples_per_period",
    "magnets",
    "no.such.field",
];

/// Numbers that break naive code: zero, signs, tiny and huge, non-finite, edge of a limit.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "0",
            "-0",
            "1",
            "-1",
            "5",
            "10",
            "80",
            "0.2",
            "2000",
            "2001",
            "1e-300",
            "5e-324",
            "1e300",
            "1.8e308",
            "inf",
            "-inf",
            "NaN",
            "nan",
            "1e",
            ".",
            "",
            " 1 ",
            "0x10",
            "18446744073709551616",
            "-18446744073709551616",
            "1_000",
        ])
        .prop_map(String::from),
        any::<f64>().prop_map(|x| x.to_string()),
        (-100.0f64..3000.0).prop_map(|x| x.to_string()),
        any::<i64>().prop_map(|x| x.to_string()),
    ]
}

/// `A:B:STEP`-like strings, comma lists and their mutations.
fn range() -> impl Strategy<Value = String> {
    prop_oneof![
        (number(), number(), number()).prop_map(|(a, b, s)| format!("{a}:{b}:{s}")),
        (number(), number()).prop_map(|(a, b)| format!("{a}:{b}")),
        prop::collection::vec(number(), 0..5).prop_map(|v| v.join(",")),
        (number(), number(), number(), number())
            .prop_map(|(a, b, c, d)| format!("{a}:{b}:{c}:{d}")),
        Just("5:80:1e-300".to_string()),
        Just("1e-300:2000:1e-300".to_string()),
    ]
}

/// A value for any option.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        number(),
        range(),
        (prop::sample::select(FIELDS.to_vec()), range()).prop_map(|(f, r)| format!("{f}={r}")),
        (number(), number()).prop_map(|(i, n)| format!("{i}/{n}")),
        prop::sample::select(vec![
            "floquet",
            "hill",
            "both",
            "FLOQUET",
            "steady",
            "zero-currents",
            "cold",
            "argonne-two-scm",
            "argonne-one-scm",
            "/dev/null",
            "/dev/zero",
            "/",
            ".",
            "Cargo.toml",
            "tests/cases/bad/not-toml.toml",
            "/no/such/dir",
        ])
        .prop_map(String::from),
        "[ -~]{0,16}",
    ]
}

/// An argument vector: program, (mostly) a subcommand, then options and values.
fn argv() -> impl Strategy<Value = Vec<String>> {
    let sub = prop_oneof![
        9 => prop::sample::select(SUBCOMMANDS.to_vec()).prop_map(String::from),
        1 => "[ -~]{0,8}",
    ];
    let token = prop_oneof![
        3 => (prop::sample::select(FLAGS.to_vec()), value()).prop_map(|(f, v)| vec![f.to_string(), v]),
        1 => prop::sample::select(FLAGS.to_vec()).prop_map(|f| vec![f.to_string()]),
        1 => value().prop_map(|v| vec![v]),
    ];
    (sub, prop::collection::vec(token, 0..7)).prop_map(|(sub, tokens)| {
        let mut v = vec!["maglev-damping".to_string(), sub];
        v.extend(tokens.into_iter().flatten());
        v
    })
}

/// Run the input checks of a parsed command (no computation, no output).
fn check(command: Command) -> Result<(), AppError> {
    match command {
        Command::Check(a) => super::check::plan(&a).map(drop),
        Command::Coil(a) => super::coil::plan(&a).map(drop),
        Command::Forces(a) => super::forces::plan(&a).map(drop),
        Command::Equilibrium(a) => super::equilibrium::plan(&a).map(drop),
        Command::Simulate(a) => super::simulate::plan(&a).map(drop),
        Command::Optimize(a) => super::optimize::problem(&a).map(drop),
        Command::Merge(a) => super::merge::plan(&a).map(drop),
        // Their checks live inside `run` with the computation: clap layer only.
        Command::Map(a) => super::map::plan(&a).map(drop),
        Command::Stability(a) => super::stability::plan(&a).map(drop),
        Command::Report(_) => Ok(()),
        Command::DesignDamper(a) => super::design_damper::plan(&a).map(drop),
    }
}

/// A rejection is clean: a non-empty message of bounded length, no panic text.
fn assert_clean(msg: &str) -> Result<(), TestCaseError> {
    prop_assert!(!msg.trim().is_empty(), "empty message");
    prop_assert!(msg.len() <= MAX_MESSAGE, "message of {} bytes", msg.len());
    prop_assert!(!msg.contains("panicked"), "{msg}");
    Ok(())
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(SEED),
        ..ProptestConfig::default()
    }
}

#[test]
fn clap_definitions_are_consistent() {
    // clap's own checks of every subcommand's definition (conflicts, groups, defaults).
    <Cli as clap::CommandFactory>::command().debug_assert();
}

proptest! {
    #![proptest_config(config(ARGV_CASES))]

    #[test]
    fn random_argument_vectors_never_panic_or_hang(argv in argv()) {
        match Cli::try_parse_from(&argv) {
            Err(e) => {
                // Usage errors exit 2, --help and --version 0 (clap's conventions).
                prop_assert!(matches!(e.exit_code(), 0 | 2), "{argv:?}: exit {}", e.exit_code());
                if e.exit_code() == 2 {
                    assert_clean(&e.render().to_string())?;
                }
            }
            Ok(cli) => {
                let clock = Instant::now();
                let result = check(cli.command);
                prop_assert!(clock.elapsed() < CHECK_TIME_LIMIT, "{argv:?}: {:?}", clock.elapsed());
                match result {
                    Ok(()) => {}
                    Err(AppError::Input(msg)) | Err(AppError::Output(msg)) | Err(AppError::Failed(msg)) => assert_clean(&msg)?,
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(config(RANGE_CASES))]

    #[test]
    fn range_shard_and_grid_arguments_are_checked_without_hanging(
        speeds in range(), vary in range(), shard in (number(), number()), field in prop::sample::select(FIELDS.to_vec())
    ) {
        let clock = Instant::now();
        match super::args::parse_speeds(&speeds) {
            Ok(v) => prop_assert!(!v.is_empty() && v.len() <= super::args::MAX_SPEEDS
                && v.iter().all(|s| *s > 0.0 && *s <= 2000.0), "{speeds}: {v:?}"),
            Err(AppError::Input(m)) => {
                assert_clean(&m)?;
                prop_assert!(m.contains("--speeds") && m.contains(&speeds), "{m}");
            }
            Err(AppError::Output(m)) | Err(AppError::Failed(m)) => prop_assert!(false, "not an input error: {m}"),
        }
        let axis = parse_range(&format!("--vary {field}"), &vary);
        if let Err(e) = &axis {
            let m = e.to_string();
            assert_clean(&m)?;
            prop_assert!(m.contains(field) && m.contains(vary.trim()), "{m}");
        }
        let shard_text = format!("{}/{}", shard.0, shard.1);
        match Shard::parse(&shard_text) {
            Ok(s) => prop_assert!(s.index >= 1 && s.index <= s.count),
            Err(e) => assert_clean(&e.to_string())?,
        }
        // The grid check of `map`, on small axes (the cases of a grid are built one by one:
        // see the report for the limit this needs).
        if let (Ok(values), Ok(speeds)) = (axis, super::args::parse_speeds(&speeds)) {
            if values.len() * speeds.len() <= 10_000 && !speeds.windows(2).any(|w| w[1] <= w[0]) {
                let spec = GridSpec::new(Case::default_case(), Method::Hill, speeds, vec![Axis { field: field.to_string(), values }]);
                if let Err(e) = spec.and_then(|s| s.cases().map(drop)) {
                    assert_clean(&e.to_string())?;
                }
            }
        }
        prop_assert!(clock.elapsed() < CHECK_TIME_LIMIT, "{:?}", clock.elapsed());
    }
}

/// Hand-picked hostile arguments that must be refused, naming the argument and its value.
#[test]
fn hostile_arguments_are_refused_by_name() {
    let cases: [(&[&str], &str); 9] = [
        (
            &["forces", "--speeds", "5:80:1e-300"],
            "--speeds `5:80:1e-300`",
        ),
        (&["forces", "--speeds", "1:2000:1e-3"], "1.999e6 speeds"),
        (&["forces", "--gap", "1e300"], "--gap = 1e300"),
        (&["equilibrium", "--speed", "inf"], "--speed = inf"),
        (&["coil", "/dev/zero"], "larger than 1048576 bytes"),
        (
            &[
                "simulate",
                "--speed",
                "10",
                "--initial-gap",
                "0.2",
                "--distance",
                "1e20",
            ],
            "--distance = 1e20 m is not allowed",
        ),
        (
            &[
                "optimize",
                "--vary",
                "magnets.pole_pitch_m=1.6:2",
                "--gap",
                "0.2",
                "--max-iterations",
                "18446744073709551615",
            ],
            "--max-iterations = 18446744073709551615",
        ),
        (
            &[
                "optimize",
                "--vary",
                "magnets.pole_pitch_m=1.6:2",
                "--gap",
                "0.2",
                "--speeds",
                "1:200:1",
            ],
            "at most 100",
        ),
        (&["merge", "/no/such/shard"], "/no/such/shard"),
    ];
    for (args, want) in cases {
        let argv = std::iter::once("maglev-damping").chain(args.iter().copied());
        let cli = Cli::try_parse_from(argv).unwrap_or_else(|e| panic!("{args:?}: {e}"));
        match check(cli.command) {
            Err(AppError::Input(msg)) | Err(AppError::Output(msg)) | Err(AppError::Failed(msg)) => {
                assert!(msg.contains(want), "{args:?}: `{msg}` lacks `{want}`")
            }
            Ok(()) => panic!("{args:?} accepted"),
        }
    }
}
