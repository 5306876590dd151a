//! Command line of maglev-damping: parse arguments, call the library, print or write results.
//! Exit codes: 0 success, 1 output could not be written or a computation failed, 2 bad input
//! (arguments or case file).

mod commands;

fn main() -> std::process::ExitCode {
    commands::run()
}
