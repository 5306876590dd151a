//! Command line of maglev-damping: parse arguments, call the library, print or write results.
//! Exit codes: 0 success, 1 output could not be written or a computation failed, 2 bad input
//! (arguments or case file).

mod commands;

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so `println!` to a closed pipe (`maglev-damping check … | head`)
    // would panic; restore the default action: the process ends quietly, as Unix tools do.
    // SAFETY: called first, before any thread exists; sets a signal disposition only.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    commands::run()
}
