//! Provenance recorded with every result: git commit of the build, whether its tree was
//! dirty, a hash of the code (the solver sources at build time, or the binary itself when
//! the build had none), host name, times.

/// The git commit the binary was built from (`unknown` outside a git checkout).
pub fn git_commit() -> &'static str {
    option_env!("IBSWEEP_GIT_COMMIT").unwrap_or("unknown")
}

/// Whether the build's git tree had uncommitted changes to tracked files (`None` outside a
/// git checkout).
pub fn git_dirty() -> Option<bool> {
    match option_env!("IBSWEEP_GIT_DIRTY") {
        Some("true") => Some(true),
        Some("false") => Some(false),
        _ => None,
    }
}

/// What identifies the code that computes results: `src:<hash>` (SHA-256 of the solver
/// sources and scene files at build time, first 16 hex digits), or `bin:<hash>` of this
/// executable when no source hash was compiled in. Two folders with different code hashes
/// were made by different code.
pub fn code_hash() -> String {
    static HASH: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HASH.get_or_init(|| match option_env!("IBSWEEP_SOURCE_HASH") {
        Some(h) if !h.is_empty() => format!("src:{h}"),
        _ => {
            use sha2::{Digest, Sha256};
            let bytes = std::env::current_exe()
                .and_then(std::fs::read)
                .unwrap_or_default();
            let d = Sha256::digest(&bytes);
            let hex: String = d.iter().take(8).map(|b| format!("{b:02x}")).collect();
            format!("bin:{hex}")
        }
    })
    .clone()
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
