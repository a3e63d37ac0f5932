//! Atomic file replacement: write `path.tmp-<host>-<pid>`, fsync it, rename it over `path`,
//! fsync the parent directory. A crash leaves either the old file or the new one, plus at
//! worst a stale temporary file.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::{OutputError, Result};

/// The temporary file written before it is renamed over `path`: `path.tmp-<host>-<pid>`.
pub fn temp_path(path: &Path) -> PathBuf {
    let mut name = OsString::from(path.as_os_str());
    // host and pid: shards on different cluster nodes can share a pid and a folder
    name.push(format!(
        ".tmp-{}-{}",
        crate::provenance::host(),
        std::process::id()
    ));
    PathBuf::from(name)
}

/// Write `path` atomically with `write`, which gets a buffered writer on the temporary
/// file. Missing parent directories are created. On any error the temporary file is
/// removed and `path` is left as it was.
pub fn atomic_write<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    let tmp = temp_path(path);
    let result = write_then_rename(path, &tmp, write);
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn write_then_rename<F>(path: &Path, tmp: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<()>,
{
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent).map_err(|e| OutputError::io(parent, e))?;
    }
    let file = File::create(tmp).map_err(|e| OutputError::io(tmp, e))?;
    let mut out = BufWriter::new(file);
    write(&mut out)?;
    out.flush().map_err(|e| OutputError::io(tmp, e))?;
    let file = out
        .into_inner()
        .map_err(|e| OutputError::io(tmp, e.into_error()))?;
    file.sync_all().map_err(|e| OutputError::io(tmp, e))?;
    drop(file);
    fs::rename(tmp, path).map_err(|e| OutputError::io(path, e))?;
    sync_parent(path)
}

/// fsync the directory holding `path` so that the rename itself is durable.
fn sync_parent(path: &Path) -> Result<()> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let dir = File::open(parent).map_err(|e| OutputError::io(parent, e))?;
    dir.sync_all().map_err(|e| OutputError::io(parent, e))
}
