//! The checkpoint format inside a case: a JSON header and raw f64 arrays with a CRC-32
//! trailer, written atomically (temp file, fsync, rename, fsync of the folder). The two newest
//! are kept; a truncated or corrupted file fails its checksum and the previous one is used.
//! A case's checkpoint names its arrays (the header's `arrays` list, [`save_named`],
//! [`named`]), so nothing is read back by position.

use crate::sim::snapshot::Named;
use anyhow::{Context, Result, bail};
use std::fs;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"IBSWCKP1";

/// Write `bytes` to `path` atomically (see [`crate::output::atomic_write`]).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::output::atomic_write_bytes(path, bytes)
        .with_context(|| format!("writing {}", path.display()))
}

/// A decoded checkpoint: its header and arrays.
pub type Decoded = (serde_json::Value, Vec<Vec<f64>>);

/// Encode a checkpoint.
pub fn encode(header: &serde_json::Value, arrays: &[&[f64]]) -> Vec<u8> {
    let head = serde_json::to_vec(header).expect("checkpoint header serialises");
    let total: usize = arrays.iter().map(|a| a.len()).sum();
    let mut out = Vec::with_capacity(8 + 4 + head.len() + 4 * arrays.len() + 8 * total + 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(head.len() as u32).to_le_bytes());
    out.extend_from_slice(&head);
    out.extend_from_slice(&(arrays.len() as u32).to_le_bytes());
    for a in arrays {
        out.extend_from_slice(&(a.len() as u64).to_le_bytes());
        for x in a.iter() {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Decode a checkpoint, verifying magic, lengths and checksum.
pub fn decode(bytes: &[u8]) -> Result<(serde_json::Value, Vec<Vec<f64>>)> {
    if bytes.len() < 8 + 4 + 4 + 4 || &bytes[..8] != MAGIC {
        bail!("not an ibsweep checkpoint (bad magic or too short)");
    }
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    let crc = u32::from_le_bytes(tail.try_into().unwrap());
    if crc32fast::hash(body) != crc {
        bail!("checksum mismatch (truncated or corrupted)");
    }
    let mut pos = 8;
    let take = |pos: &mut usize, n: usize| -> Result<&[u8]> {
        let s = body
            .get(*pos..*pos + n)
            .context("checkpoint shorter than its header says")?;
        *pos += n;
        Ok(s)
    };
    let hlen = u32::from_le_bytes(take(&mut pos, 4)?.try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(take(&mut pos, hlen)?)?;
    let n = u32::from_le_bytes(take(&mut pos, 4)?.try_into().unwrap()) as usize;
    let mut arrays = Vec::with_capacity(n);
    for _ in 0..n {
        let len = u64::from_le_bytes(take(&mut pos, 8)?.try_into().unwrap()) as usize;
        let raw = take(&mut pos, 8 * len)?;
        arrays.push(
            raw.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
        );
    }
    Ok((header, arrays))
}

fn checkpoint_files(dir: &Path) -> Vec<(u64, PathBuf)> {
    let mut v: Vec<(u64, PathBuf)> = fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let step = name
                .strip_prefix("ckpt-")?
                .strip_suffix(".bin")?
                .parse()
                .ok()?;
            Some((step, e.path()))
        })
        .collect();
    v.sort();
    v
}

/// The checkpoint folder is ibsweep's own: a regular file (or a dangling link) in its place
/// cannot hold a checkpoint, and left there it would fail every rerun with "File exists". It
/// is renamed to `<dir>.not-a-folder-<unix seconds>` (kept, not deleted) with a note.
fn move_aside_if_not_a_folder(dir: &Path) -> Result<()> {
    let Ok(meta) = fs::symlink_metadata(dir) else {
        return Ok(());
    };
    if meta.is_dir() || (meta.file_type().is_symlink() && dir.is_dir()) {
        return Ok(());
    }
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut aside = dir.as_os_str().to_owned();
    aside.push(format!(".not-a-folder-{secs}"));
    let aside = PathBuf::from(aside);
    fs::rename(dir, &aside).with_context(|| {
        format!(
            "{} is not a folder and could not be moved aside to {} (remove it: ibsweep keeps \
             this case's checkpoints there)",
            dir.display(),
            aside.display()
        )
    })?;
    eprintln!(
        "note: {} was not a folder; moved it to {} and writing checkpoints in a new folder",
        dir.display(),
        aside.display()
    );
    Ok(())
}

/// Save a checkpoint for `step` into `dir` and prune all but the two newest.
pub fn save(dir: &Path, step: u64, header: &serde_json::Value, arrays: &[&[f64]]) -> Result<()> {
    move_aside_if_not_a_folder(dir)?;
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    atomic_write(
        &dir.join(format!("ckpt-{step:012}.bin")),
        &encode(header, arrays),
    )
    .context("saving a checkpoint")?;
    let files = checkpoint_files(dir);
    if files.len() > 2 {
        for (_, p) in &files[..files.len() - 2] {
            let _ = fs::remove_file(p);
        }
    }
    Ok(())
}

/// Save named arrays for `step`: their names go into the header's `arrays` list, in order.
pub fn save_named(dir: &Path, step: u64, header: &serde_json::Value, arrays: &Named) -> Result<()> {
    let mut header = header.clone();
    let names: Vec<&str> = arrays.keys().map(|k| k.as_str()).collect();
    header["arrays"] = serde_json::json!(names);
    let values: Vec<&[f64]> = arrays.values().map(|v| v.as_slice()).collect();
    save(dir, step, &header, &values)
}

/// The named arrays of a checkpoint written by [`save_named`].
pub fn named(decoded: &Decoded) -> std::result::Result<Named, String> {
    let (header, arrays) = decoded;
    let names = header["arrays"]
        .as_array()
        .ok_or("it has no array names (written by an older ibsweep)")?;
    if names.len() != arrays.len() {
        return Err(format!(
            "its header names {} arrays but it holds {}",
            names.len(),
            arrays.len()
        ));
    }
    names
        .iter()
        .zip(arrays)
        .map(|(n, a)| {
            n.as_str()
                .map(|n| (n.to_string(), a.clone()))
                .ok_or_else(|| format!("array name {n} is not a string"))
        })
        .collect()
}

/// The header of the newest checkpoint in `dir` whose header reads (only the header is
/// read, not the arrays or the checksum: for `status` on a running case, cheap however large
/// the grid).
pub fn latest_header(dir: &Path) -> Option<serde_json::Value> {
    use std::io::Read;
    for (_, path) in checkpoint_files(dir).into_iter().rev() {
        let Ok(mut f) = fs::File::open(&path) else {
            continue;
        };
        let mut start = [0u8; 12];
        if f.read_exact(&mut start).is_err() || &start[..8] != MAGIC {
            continue;
        }
        let hlen = u32::from_le_bytes(start[8..12].try_into().unwrap()) as usize;
        let mut head = vec![0u8; hlen.min(1 << 20)];
        if f.read_exact(&mut head).is_ok()
            && let Ok(h) = serde_json::from_slice(&head)
        {
            return Some(h);
        }
    }
    None
}

/// The newest checkpoint in `dir` that passes its checksum, with the reasons any newer one
/// was rejected.
pub fn load_latest(dir: &Path) -> (Option<Decoded>, Vec<String>) {
    load_latest_accepted(dir, |_| Ok(()))
}

/// The newest checkpoint in `dir` that passes its checksum and `accept` (e.g. "belongs to
/// this case"), with the reasons newer ones were skipped: a valid checkpoint of another case
/// must not hide this case's own older one.
pub fn load_latest_accepted(
    dir: &Path,
    accept: impl Fn(&Decoded) -> std::result::Result<(), String>,
) -> (Option<Decoded>, Vec<String>) {
    let mut rejected = Vec::new();
    for (_, path) in checkpoint_files(dir).into_iter().rev() {
        match fs::read(&path)
            .map_err(anyhow::Error::from)
            .and_then(|b| decode(&b))
        {
            Ok(c) => match accept(&c) {
                Ok(()) => return (Some(c), rejected),
                Err(why) => rejected.push(format!("{}: skipped, {why}", path.display())),
            },
            Err(e) => rejected.push(format!("{}: {e}", path.display())),
        }
    }
    (None, rejected)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption_is_detected() {
        let h = serde_json::json!({"step": 3, "t": 0.5});
        let a = [1.0, -2.5, f64::MIN_POSITIVE];
        let b: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let bytes = encode(&h, &[&a, &b]);
        let (h2, arr) = decode(&bytes).unwrap();
        assert_eq!(h2, h);
        assert_eq!(arr[0], a.to_vec());
        assert_eq!(arr[1], b);
        let mut bad = bytes.clone();
        bad[20] ^= 1;
        assert!(decode(&bad).is_err());
        assert!(decode(&bytes[..bytes.len() - 9]).is_err());
    }

    #[test]
    fn named_arrays_round_trip_and_old_files_are_told_apart() {
        let dir = std::env::temp_dir().join(format!("ibsweep-ckpt-named-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let mut a = Named::new();
        a.insert("sim.fluid.u".into(), vec![1.0, f64::NAN]);
        a.insert("rec.times".into(), vec![]);
        save_named(&dir, 7, &serde_json::json!({ "case_id": "x" }), &a).unwrap();
        let (c, _) = load_latest(&dir);
        let c = c.unwrap();
        assert_eq!(c.0["case_id"], "x");
        let back = named(&c).unwrap();
        assert_eq!(
            back.keys().collect::<Vec<_>>(),
            vec!["rec.times", "sim.fluid.u"]
        );
        assert!(back["sim.fluid.u"][1].is_nan());
        let old = (serde_json::json!({ "case_id": "x" }), vec![vec![1.0]]);
        assert!(named(&old).unwrap_err().contains("older"));
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn falls_back_to_the_previous_checkpoint_when_the_newest_is_truncated() {
        let dir = std::env::temp_dir().join(format!("ibsweep-ckpt-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        for step in [10u64, 20, 30] {
            save(
                &dir,
                step,
                &serde_json::json!({ "step": step }),
                &[&[step as f64]],
            )
            .unwrap();
        }
        assert_eq!(
            checkpoint_files(&dir).len(),
            2,
            "only the two newest are kept"
        );
        let newest = dir.join("ckpt-000000000030.bin");
        let bytes = fs::read(&newest).unwrap();
        fs::write(&newest, &bytes[..bytes.len() / 2]).unwrap();
        let (c, rejected) = load_latest(&dir);
        let (h, arr) = c.unwrap();
        assert_eq!(h["step"], 20);
        assert_eq!(arr[0], vec![20.0]);
        assert_eq!(rejected.len(), 1);
        let _ = fs::remove_dir_all(&dir);
    }
}
