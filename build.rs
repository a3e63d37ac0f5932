// Two jobs. The scene registry: `scene_list` pairs src/scene/kinds/<name>.rs with
// scenes/<name>.toml into the generated list the crate includes. Provenance compiled into the
// binary: the git commit (IBSWEEP_GIT_COMMIT), whether the work tree had uncommitted changes
// (IBSWEEP_GIT_DIRTY) and a SHA-256 over the sources that make a case's results
// (IBSWEEP_SOURCE_HASH: the solver, bodies, scenes, observables, the case runner and its
// tables under src/, the campaign's retry rule, and the compiled-in scenes/*.toml without
// their comments), so that results made by different solver code are told apart even when
// the commit is the same (a dirty tree), while an edit to the CLI, plots, surrogates,
// campaign tooling or a scene parameter's description does not make finished cases stale.
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Runs git read-only. `--no-optional-locks` stops `git status` from refreshing `.git/index`
/// (it does so whenever the files' stat data differ from the index's, as in a copied checkout):
/// the index is one of this script's rerun triggers, so a refresh made the next cargo command
/// rebuild the crate, and on CI that second build filled the disk.
fn git(args: &[&str]) -> Option<String> {
    std::process::Command::new("git")
        .arg("--no-optional-locks")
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

/// `src/scene/kinds/<name>.rs` paired with `scenes/<name>.toml` → `$OUT_DIR/scene_list.rs`:
/// one module per scene and the registry's list (see `src/scene/kinds/mod.rs`).
fn scene_list() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let stems = |dir: &Path, ext: &str| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(root.join(dir))
            .expect("reading a scene folder")
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == ext))
            .filter_map(|p| Some(p.file_stem()?.to_str()?.to_string()))
            .filter(|s| s != "mod" && s != "common")
            .collect();
        v.sort();
        v
    };
    let code = stems(Path::new("src/scene/kinds"), "rs");
    let tomls = stems(Path::new("scenes"), "toml");
    if code != tomls {
        panic!(
            "every scene needs src/scene/kinds/<name>.rs and scenes/<name>.toml: \
             code {code:?}, files {tomls:?}"
        );
    }
    let mut out = String::new();
    for s in &code {
        let file = root.join("src/scene/kinds").join(format!("{s}.rs"));
        out.push_str(&format!(
            "#[path = {:?}]\npub mod {s};\n",
            file.display().to_string()
        ));
    }
    out.push_str(
        "/// Every scene, one per file pair, sorted by file name.\n\
                  pub static ENTRIES: &[Entry] = &[\n",
    );
    for s in &code {
        let camel: String = s
            .split('_')
            .map(|w| {
                let mut c = w.chars();
                c.next()
                    .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                    .unwrap_or_default()
            })
            .collect();
        let toml = root.join("scenes").join(format!("{s}.toml"));
        out.push_str(&format!(
            "    Entry {{ name: {s:?}, toml: include_str!({:?}), scene: \
             &Registered::<{s}::{camel}>(PhantomData) }},\n",
            toml.display().to_string()
        ));
    }
    out.push_str("];\n");
    let dest = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR")).join("scene_list.rs");
    std::fs::write(dest, out).expect("writing scene_list.rs");
}

/// The lines of a scene's TOML without their comments (a `#` outside a string starts one),
/// and without the lines left empty.
fn toml_values(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let mut in_string = false;
        let mut end = line.len();
        for (i, c) in line.char_indices() {
            match c {
                '"' => in_string = !in_string,
                '#' if !in_string => {
                    end = i;
                    break;
                }
                _ => {}
            }
        }
        let kept = line[..end].trim_end();
        if !kept.is_empty() {
            out.push_str(kept);
            out.push('\n');
        }
    }
    out
}

fn main() {
    scene_list();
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
        let bytes = std::fs::read(p).expect("reading a source file");
        if p.extension().is_some_and(|x| x == "toml") {
            // a scene's values, not its descriptions: rewording a `# …` comment (the help
            // `ibsweep scenes` shows) changes no result
            h.update(toml_values(&String::from_utf8_lossy(&bytes)).as_bytes());
        } else {
            h.update(bytes);
        }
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
