//! scripts/readme_examples.sh reads its commands from the README's ```sh blocks (every line
//! starting with `ibsweep` or `cargo run`), runs them on tiny cases, and fails when one fails.
//! Checked on small READMEs written here, and on the real README: every command a newcomer
//! reads there runs (on tiny cases) with the binary under test.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn script(readme: &Path, extra: &[&str]) -> std::process::Output {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    Command::new("bash")
        .arg(repo.join("scripts/readme_examples.sh"))
        .args(["--readme", readme.to_str().unwrap()])
        .args(extra)
        .env("IBSWEEP", BIN)
        .output()
        .expect("bash runs")
}

fn have_tools() -> bool {
    ["bash", "python3"].iter().all(|t| {
        Command::new(t)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

#[test]
fn the_readme_commands_are_listed_run_tiny_and_a_failing_one_fails_the_script() {
    if !have_tools() {
        eprintln!("skipped: needs bash and python3");
        return;
    }
    let dir = std::env::temp_dir().join(format!("ibsweep-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let readme = dir.join("README.md");
    let good = "# t\n\n```sh\ncargo run --release -- run sweeps/quick.toml --out runs/q   # \
                note\ncargo test\nibsweep status runs/q\nibsweep scenes \\\n  membrane\n```\n\n\
                ```toml\nibsweep not-a-command\n```\n";
    std::fs::write(&readme, good).unwrap();
    // the list: the three commands of the sh block, the continuation joined, no `cargo test`
    let o = script(&readme, &["--list"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let list = String::from_utf8_lossy(&o.stdout).into_owned();
    let lines: Vec<&str> = list.lines().collect();
    assert_eq!(lines.len(), 3, "{list}");
    assert!(lines[0].starts_with("cargo run --release -- run sweeps/quick.toml"));
    let joined: Vec<&str> = lines[2].split_whitespace().collect();
    assert_eq!(joined, ["ibsweep", "scenes", "membrane"]);
    // run tiny: quick.toml cut to 4 cases of 40 steps, then its status
    assert_every_command_ran(&readme, 3);
    // a failing command fails the script and is named
    std::fs::write(
        &readme,
        good.replace("scenes \\\n  membrane", "scenes no_such_scene"),
    )
    .unwrap();
    let o = script(&readme, &[]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("FAILED: ibsweep scenes no_such_scene"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The script runs every command of `readme` on tiny cases, succeeds and says it ran `n`.
fn assert_every_command_ran(readme: &Path, n: usize) {
    let o = script(readme, &[]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains(&format!("{n} README commands ran (on tiny cases)")),
        "{out}"
    );
}

#[test]
fn every_command_of_the_real_readme_runs_on_a_tiny_case() {
    if !have_tools() {
        eprintln!("skipped: needs bash and python3");
        return;
    }
    let readme = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let listed = script(&readme, &["--list"]);
    assert!(listed.status.success());
    let n = String::from_utf8_lossy(&listed.stdout).lines().count();
    // the two first-run commands and the things to try
    assert!(n >= 10, "only {n} commands found in README.md");
    assert_every_command_ran(&readme, n);
}
