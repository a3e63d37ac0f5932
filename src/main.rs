//! The `ibsweep` command line: a thin layer over the library (see `src/cli/`).

fn main() -> std::process::ExitCode {
    ibsweep::cli::main()
}
