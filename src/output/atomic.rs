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

/// [`temp_path`] with `.ext` appended, for writers that choose the format by extension.
pub fn temp_path_with_ext(path: &Path, ext: &str) -> PathBuf {
    let mut name = temp_path(path).into_os_string();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// Make a finished temporary file `tmp` durable and rename it over `path`: fsync `tmp`,
/// rename, fsync the parent directory. For writers that can only write to a path of their
/// own (the PNG encoder); everything else uses [`atomic_write`], which ends here too.
pub fn commit_temp(tmp: &Path, path: &Path) -> std::io::Result<()> {
    File::open(tmp)?.sync_all()?;
    fs::rename(tmp, path)?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    File::open(parent)?.sync_all()
}

/// Write `bytes` to `path` atomically (see [`atomic_write`]).
pub fn atomic_write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    atomic_write(path, |out| {
        out.write_all(bytes)
            .map_err(|e| OutputError::io(temp_path(path), e))
    })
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
    drop(file);
    commit_temp(tmp, path).map_err(|e| OutputError::io(path, e))
}
