//! The files of a finished case folder and its done marker (`done.json`: each output's
//! SHA-256, written last, so a folder with a valid marker is a finished case).

use anyhow::{Context, Result};
use std::path::Path;

/// The done marker: written after every output, with each output's SHA-256.
pub const DONE_FILE: &str = "done.json";

/// Output files of a finished case that the done marker covers (those present).
pub(crate) const OUTPUTS: [&str; 5] = [
    "timeseries.parquet",
    "angle_distribution.parquet",
    "profiles.parquet",
    "evolution.png",
    "summary.parquet",
];

pub(crate) fn sha256_file(path: &Path) -> std::io::Result<String> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path)?;
    Ok(hex::encode(Sha256::digest(&bytes)))
}

/// Write `done.json` for the outputs now in `dir` (call after the last of them).
pub fn write_done_marker(dir: &Path, id: &str) -> Result<()> {
    let mut files = serde_json::Map::new();
    for name in OUTPUTS {
        let p = dir.join(name);
        if p.exists() {
            let d = sha256_file(&p).with_context(|| format!("reading {}", p.display()))?;
            files.insert(name.to_string(), d.into());
        }
    }
    let v = serde_json::json!({ "case_id": id, "sha256": files });
    super::checkpoint::atomic_write(
        &dir.join(DONE_FILE),
        serde_json::to_string_pretty(&v)?.as_bytes(),
    )
}
