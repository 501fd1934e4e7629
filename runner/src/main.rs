//! `skytop`: see `skytop --help`.

fn main() {
    restore_sigpipe();
    std::process::exit(skytop::cli::main_with_args());
}

/// Rust programs ignore SIGPIPE, so `println!` to a closed pipe
/// (`skytop info X.fmu | head`) panics. A command-line tool should end
/// quietly instead, as the shell expects: restore the default action.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any thread exists;
    // setting a signal's disposition to SIG_DFL has no other effect.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
