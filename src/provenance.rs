//! Provenance recorded with every result: git commit of the build, host name, times.

/// The git commit the binary was built from (`unknown` outside a git checkout).
pub fn git_commit() -> &'static str {
    option_env!("IBSWEEP_GIT_COMMIT").unwrap_or("unknown")
}

/// This machine's host name.
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// Seconds since the Unix epoch.
pub fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}
