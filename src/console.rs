//! Writing to the terminal without panicking: `println!` and `eprintln!` panic when stdout or
//! stderr cannot be written (a full disk, `> /dev/full`), which would end a command with a
//! panic and a campaign case as failed. [`say!`](crate::say) writes a line of a command's
//! output to stdout and returns the error; [`note!`](crate::note) writes a line to stderr
//! best-effort (a log that cannot be written never stops a run).

use std::io::Write;

/// Write one line to stdout; an error names stdout.
pub fn stdout_line(args: std::fmt::Arguments) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{args}")
        .and_then(|()| out.flush())
        .map_err(|e| anyhow::anyhow!("writing to stdout: {e}"))
}

/// Write one line to stderr, ignoring errors.
pub fn stderr_line(args: std::fmt::Arguments) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// `println!` that returns `anyhow::Result<()>` instead of panicking.
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => { $crate::console::stdout_line(format_args!($($t)*)) };
}

/// `eprintln!` that never panics (errors are ignored).
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => { $crate::console::stderr_line(format_args!($($t)*)) };
}
