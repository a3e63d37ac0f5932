//! The `ibsweep` command line: a thin layer over the library (see `src/cli/`).

fn main() -> std::process::ExitCode {
    // Die quietly on a closed pipe (`ibsweep scenes | head`) like other Unix tools.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    ibsweep::cli::main()
}
