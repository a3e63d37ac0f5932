// Provenance compiled into the binary: the git commit (IBSWEEP_GIT_COMMIT), whether the work
// tree had uncommitted changes (IBSWEEP_GIT_DIRTY) and a SHA-256 over the sources that make a
// case's results (IBSWEEP_SOURCE_HASH: the solver, bodies, scenes, observables, the case
// runner and its tables under src/, the campaign's retry rule, and the compiled-in
// scenes/*.toml), so that results made by different
// solver code are told apart even when the commit is the same (a dirty tree), while an edit
// to the CLI, plots, surrogates or campaign tooling does not make finished cases stale.
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn git(args: &[&str]) -> Option<String> {
    std::process::Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, ext, out);
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=IBSWEEP_GIT_COMMIT={commit}");
    // "unknown" outside a git checkout (e.g. a source tarball)
    let dirty = match git(&["status", "--porcelain", "--untracked-files=no"]) {
        Some(s) => (!s.is_empty()).to_string(),
        None => "unknown".into(),
    };
    println!("cargo:rustc-env=IBSWEEP_GIT_DIRTY={dirty}");

    let mut paths = Vec::new();
    for dir in [
        "grid", "fluid", "ib", "body", "stepper", "sim", "scene", "observe", "case", "output",
    ] {
        files(&Path::new("src").join(dir), "rs", &mut paths);
    }
    // the retry rule (dt halving → dt_used) and the error messages in the summary
    paths.push(PathBuf::from("src/campaign/runner.rs"));
    paths.push(PathBuf::from("src/error.rs"));
    files(Path::new("scenes"), "toml", &mut paths);
    // sorted, names included: a renamed or moved file changes the hash too
    paths.sort();
    let mut h = Sha256::new();
    for p in &paths {
        h.update(p.to_string_lossy().as_bytes());
        h.update([0]);
        h.update(std::fs::read(p).expect("reading a source file"));
        h.update([0]);
    }
    let digest = h.finalize();
    let hex: String = digest.iter().take(8).map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=IBSWEEP_SOURCE_HASH={hex}");

    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=scenes");
    // the commit and the dirty flag follow HEAD and the index
    if let Some(gd) = git(&["rev-parse", "--git-dir"]) {
        for f in ["HEAD", "index", "refs"] {
            println!("cargo:rerun-if-changed={gd}/{f}");
        }
    }
    if let Some(cd) = git(&["rev-parse", "--git-common-dir"]) {
        println!("cargo:rerun-if-changed={cd}/refs");
    }
}
