//! Tests of the SLURM support (`campaign::slurm`, `ibsweep slurm`, `ibsweep merge`) without a
//! SLURM installation: the generated scripts' array, dependency and shard lines, quoting
//! (the scripts are run by bash with fake `ibsweep` and `sbatch` programs), validation,
//! the shard map against the runner's, `--submit` through a fake sbatch, and merge/status
//! of a partly run sharded campaign. The real-SLURM test is scripts/test_slurm.sh.

use ibsweep::campaign::plan::shard_cases;
use ibsweep::campaign::slurm::{self, SlurmJob};
use ibsweep::campaign::sweep::Sweep;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ibsweep-slurm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn job(out: &Path, shards: usize, max_parallel: Option<usize>) -> SlurmJob {
    SlurmJob {
        exe: "/opt/ibsweep/bin/ibsweep".into(),
        sweep: "/home/me/sweeps/quick.toml".into(),
        out: out.to_path_buf(),
        name: "quick".into(),
        shards,
        cpus_per_task: 3,
        time: Some("2:00:00".into()),
        merge_time: Some("00:15:00".into()),
        partition: Some("short".into()),
        max_parallel,
        extra: vec!["--account=proj1".into()],
        max_cases: None,
    }
}

fn directives(script: &str) -> Vec<&str> {
    script
        .lines()
        .filter_map(|l| l.strip_prefix("#SBATCH "))
        .collect()
}

/// An executable shell script at `path`.
fn write_exe(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn array_line_with_and_without_throttle() {
    let out = Path::new("/scratch/runs/c");
    let d = job(out, 4, Some(2)).array_script();
    assert!(directives(&d).contains(&"--array=0-3%2"), "{d}");
    let d = job(out, 4, None).array_script();
    assert!(directives(&d).contains(&"--array=0-3"), "{d}");
    let d = job(out, 1, None).array_script();
    assert!(directives(&d).contains(&"--array=0-0"), "{d}");
    assert_eq!(slurm::array_spec(10, Some(3)), "0-9%3");
}

#[test]
fn directives_of_both_scripts() {
    let j = job(Path::new("/scratch/runs/c"), 4, Some(2));
    let a = j.array_script();
    let da = directives(&a);
    for want in [
        "--job-name=ibsweep-quick",
        "--cpus-per-task=3",
        "--ntasks=1",
        "--time=2:00:00",
        "--partition=short",
        "--account=proj1",
        "--chdir=\"/scratch/runs/c\"",
        "--output=\"/scratch/runs/c/slurm/shard-%a.job-%A_%a.out\"",
    ] {
        assert!(
            da.contains(&want),
            "array script lacks #SBATCH {want}:\n{a}"
        );
    }
    assert!(a.starts_with("#!/bin/bash\n"));
    let m = j.merge_script();
    let dm = directives(&m);
    for want in [
        "--job-name=ibsweep-quick-merge",
        "--cpus-per-task=1",
        "--time=00:15:00",
        "--partition=short",
        "--account=proj1",
        "--output=\"/scratch/runs/c/slurm/merge.job-%j.out\"",
    ] {
        assert!(
            dm.contains(&want),
            "merge script lacks #SBATCH {want}:\n{m}"
        );
    }
    // the dependency is given at submission (the array id is not known before)
    assert!(!dm.iter().any(|l| l.starts_with("--array")), "{m}");
    assert!(
        m.contains("exec '/opt/ibsweep/bin/ibsweep' merge '/scratch/runs/c'\n"),
        "{m}"
    );
}

#[test]
fn shard_arguments_of_the_task_command() {
    let j = job(Path::new("/scratch/runs/c"), 4, Some(2));
    let a = j.array_script();
    let exec: Vec<&str> = a.lines().filter(|l| l.starts_with("exec ")).collect();
    assert_eq!(
        exec,
        [
            "exec '/opt/ibsweep/bin/ibsweep' run '/home/me/sweeps/quick.toml' --out \
             '/scratch/runs/c' \
             --shard \"${SLURM_ARRAY_TASK_ID}/4\" --jobs 3"
        ],
        "{a}"
    );
}

#[test]
fn dependency_line_and_job_ids() {
    assert_eq!(slurm::dependency_arg("4242"), "--dependency=afterany:4242");
    let s = job(Path::new("/r"), 2, None).submit_script();
    assert!(
        s.contains("sbatch --parsable --dependency=afterany:\"$array_id\" '/r/slurm/merge.sbatch'"),
        "{s}"
    );
    assert!(
        s.contains("sbatch --parsable '/r/slurm/array.sbatch'"),
        "{s}"
    );
    assert_eq!(slurm::parse_job_id("123\n").unwrap(), "123");
    assert_eq!(slurm::parse_job_id("123;cluster1\n").unwrap(), "123");
    assert_eq!(
        slurm::parse_job_id("sbatch: warning: x\n77\n").unwrap(),
        "77"
    );
    assert!(slurm::parse_job_id("").is_err());
    assert!(slurm::parse_job_id("Submitted batch job 5").is_err());
}

#[test]
fn quoting_for_bash_and_for_sbatch() {
    assert_eq!(slurm::shell_quote("a b"), "'a b'");
    assert_eq!(slurm::shell_quote("it's"), r"'it'\''s'");
    assert_eq!(slurm::shell_quote("$HOME`x`"), "'$HOME`x`'");
    assert_eq!(slurm::sbatch_quote(r#"a b"c#d\e"#), r#""a b\"c\#d\\e""#);
    // `%` is SLURM's file-name pattern character: a literal one in the folder is doubled
    let d = job(Path::new("/r/100% run"), 2, None).array_script();
    assert!(
        directives(&d).contains(&"--output=\"/r/100%% run/slurm/shard-%a.job-%A_%a.out\""),
        "{d}"
    );
}

/// Run the generated scripts with bash: paths with spaces, quotes and `$` reach the
/// programs as single, unchanged arguments.
#[test]
fn generated_scripts_pass_awkward_paths_intact() {
    let base = tmp("quote");
    let odd = base.join("it's a $dir `x`");
    std::fs::create_dir_all(&odd).unwrap();
    let args_file = base.join("args.txt");
    let fake = odd.join("fake ibsweep");
    write_exe(
        &fake,
        &format!(
            "#!/bin/bash\nprintf '%s\\n' \"$@\" > '{}'\n",
            args_file.display()
        ),
    );
    let mut j = job(&odd.join("out dir"), 3, None);
    j.exe = fake.clone();
    j.sweep = odd.join("my sweep.toml");
    j.write().unwrap();

    let st = Command::new("bash")
        .arg(j.array_script_path())
        .env("SLURM_ARRAY_TASK_ID", "2")
        .status()
        .unwrap();
    assert!(st.success());
    let got = std::fs::read_to_string(&args_file).unwrap();
    let want = [
        "run",
        &j.sweep.display().to_string(),
        "--out",
        &j.out.display().to_string(),
        "--shard",
        "2/3",
        "--jobs",
        "3",
    ]
    .join("\n")
        + "\n";
    assert_eq!(got, want);

    let st = Command::new("bash")
        .arg(j.merge_script_path())
        .status()
        .unwrap();
    assert!(st.success());
    let got = std::fs::read_to_string(&args_file).unwrap();
    assert_eq!(got, format!("merge\n{}\n", j.out.display()));

    // submit.sh with a fake sbatch: the merge job depends on the array's id
    let bin = base.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let calls = base.join("calls.txt");
    write_exe(
        &bin.join("sbatch"),
        &format!(
            "#!/bin/bash\nprintf '%s|' \"$@\" >> '{c}'; echo >> '{c}'\n\
             if grep -q afterany <<<\"$*\"; then echo '902;clusterA'; else echo '901;clusterA'; \
                 fi\n",
            c = calls.display()
        ),
    );
    let out = Command::new("bash")
        .arg(j.submit_script_path())
        .env("PATH", format!("{}:/usr/bin:/bin", bin.display()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("array job 901 (3 tasks), merge job 902")
    );
    let calls = std::fs::read_to_string(&calls).unwrap();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(
        lines,
        [
            format!("--parsable|{}|", j.array_script_path().display()),
            format!(
                "--parsable|--dependency=afterany:901|{}|",
                j.merge_script_path().display()
            )
        ]
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn validation_names_the_bad_option() {
    let out = Path::new("/scratch/c");
    let err = |j: SlurmJob| format!("{:#}", j.validate().unwrap_err());
    assert!(err(job(out, 0, None)).contains("--shards 0"));
    assert!(err(job(out, 2, Some(0))).contains("--max-parallel 0"));
    let mut j = job(out, 2, None);
    j.cpus_per_task = 0;
    assert!(err(j).contains("--cpus-per-task 0"));
    let mut j = job(out, 2, None);
    j.time = Some("2h".into());
    assert!(err(j).contains("--time `2h`"));
    let mut j = job(out, 2, None);
    j.partition = Some("a b".into());
    assert!(err(j).contains("--partition"));
    let mut j = job(out, 2, None);
    j.extra = vec!["account=x".into()];
    assert!(err(j).contains("--sbatch-option"));
    let mut j = job(Path::new("runs/c"), 2, None);
    j.out = "runs/c".into();
    assert!(err(j).contains("absolute"));
    assert!(job(out, 2, Some(5)).validate().is_ok());
    for t in [
        "30",
        "30:00",
        "4:00:00",
        "1-0",
        "1-12:00",
        "2-00:00:00",
        "UNLIMITED",
    ] {
        assert!(slurm::valid_time(t), "{t}");
    }
    for t in ["", "1h", "1:2:3:4", "-1", "1-", "a-1", "1:-2", "4:00 "] {
        assert!(!slurm::valid_time(t), "{t:?}");
    }
}

/// The shard map used for progress is the runner's: cases by sorted id, index % N.
#[test]
fn shard_progress_uses_the_runners_shard_map() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/two_filaments.toml");
    let sweep = Sweep::load(&path).unwrap();
    let cases = sweep.expand().unwrap();
    let mut ids: Vec<String> = cases.iter().map(|c| c.id()).collect();
    ids.reverse(); // any order in; the map sorts
    for n in 1..=5 {
        // mark the cases of shard n-1 "done", the rest "pending"
        let mine: Vec<String> = shard_cases(cases.clone(), Some((n - 1, n)))
            .into_iter()
            .map(|c| c.0)
            .collect();
        let states: Vec<&str> = ids
            .iter()
            .map(|i| if mine.contains(i) { "done" } else { "pending" })
            .collect();
        let p = slurm::shard_progress(&ids, &states, n);
        assert_eq!(p.len(), n);
        assert_eq!(p.iter().map(|s| s.cases).sum::<usize>(), ids.len());
        for s in &p {
            let expect = shard_cases(cases.clone(), Some((s.shard, n))).len();
            assert_eq!(s.cases, expect);
            if s.shard == n - 1 {
                assert!(s.finished() && s.count("done") == expect, "{s:?}");
            } else {
                assert!(!s.finished() && s.count("done") == 0, "{s:?}");
            }
        }
    }
}

const TINY: &str = r#"
scene = "two_filaments_shear"
[params]
nx = 64
ny = 16
N = 10
kernel = "peskin"
kernel_sigma = 0.0
spacing_filter = 8.0
scheme = "implicit_cn"
dt = 2.0e-4
t_end = 0.1
sample_dt = 0.02
[axes]
Kb = [0.1, 1.0, 10.0]
"#;

fn ibsweep(args: &[&str], path_env: Option<&str>) -> std::process::Output {
    let mut c = Command::new(BIN);
    c.args(args);
    if let Some(p) = path_env {
        c.env("PATH", p);
    }
    c.output().expect("ibsweep runs")
}

fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn cli_errors_are_clear() {
    let base = tmp("errors");
    let sweep = base.join("tiny.toml");
    std::fs::write(&sweep, TINY).unwrap();
    let out = base.join("c");
    let (s, o) = (sweep.to_str().unwrap(), out.to_str().unwrap());
    let r = ibsweep(&["slurm", s, "--out", o, "--shards", "0"], None);
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r).contains("--shards 0"), "{}", text(&r));
    assert!(!out.exists(), "nothing is created for bad options");
    let r = ibsweep(
        &[
            "slurm",
            s,
            "--out",
            o,
            "--shards",
            "2",
            "--max-parallel",
            "0",
        ],
        None,
    );
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r).contains("--max-parallel 0"), "{}", text(&r));
    let missing = base.join("nope.toml");
    let r = ibsweep(
        &[
            "slurm",
            missing.to_str().unwrap(),
            "--out",
            o,
            "--shards",
            "2",
        ],
        None,
    );
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r).contains("not found"), "{}", text(&r));
    let empty = base.join("empty-bin");
    std::fs::create_dir_all(&empty).unwrap();
    let r = ibsweep(
        &["slurm", s, "--out", o, "--shards", "2", "--submit"],
        Some(empty.to_str().unwrap()),
    );
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r).contains("`sbatch` is not on PATH"), "{}", text(&r));
    let r = ibsweep(&["merge", base.join("none").to_str().unwrap()], None);
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r).contains("not a campaign folder"), "{}", text(&r));
    let _ = std::fs::remove_dir_all(&base);
}

/// `--submit` through a fake sbatch; then only shard 0 of 2 runs: `merge` writes the
/// summary of what finished, exits 4 and names the shard to resubmit; `status` shows the
/// shards; running shard 1 and merging again completes the campaign.
#[test]
fn submit_merge_and_status_of_a_partly_run_campaign() {
    let base = tmp("merge");
    let sweep = base.join("tiny.toml");
    std::fs::write(&sweep, TINY).unwrap();
    let out = base.join("camp");
    let (s, o) = (sweep.to_str().unwrap(), out.to_str().unwrap());
    let bin = base.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let calls = base.join("calls.txt");
    write_exe(
        &bin.join("sbatch"),
        &format!(
            "#!/bin/bash\necho \"$*\" >> '{c}'\n\
             if grep -q afterany <<<\"$*\"; then echo 12; else echo '11;c'; fi\n",
            c = calls.display()
        ),
    );
    let path_env = format!("{}:/usr/bin:/bin", bin.display());
    let r = ibsweep(
        &["slurm", s, "--out", o, "--shards", "2", "--submit"],
        Some(&path_env),
    );
    assert!(r.status.success(), "{}", text(&r));
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(
        stdout.contains("array_job_id=11\nmerge_job_id=12\n"),
        "{stdout}"
    );
    let calls = std::fs::read_to_string(&calls).unwrap();
    let real_out = out.canonicalize().unwrap();
    assert_eq!(
        calls,
        format!(
            "--parsable {d}/slurm/array.sbatch\n--parsable --dependency=afterany:11 \
                {d}/slurm/merge.sbatch\n",
            d = real_out.display()
        )
    );
    let record = slurm::read_record(&out).unwrap();
    assert_eq!(record.shards, 2);
    assert_eq!(record.array_job_id.as_deref(), Some("11"));
    assert_eq!(record.merge_job_id.as_deref(), Some("12"));
    let script = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    assert!(
        script.contains(&format!(
            "exec '{}' run",
            Path::new(BIN).canonicalize().unwrap().display()
        )),
        "the tasks run this binary by absolute path:\n{script}"
    );

    let run = |shard: &str| {
        let r = ibsweep(
            &[
                "run",
                s,
                "--out",
                o,
                "--shard",
                shard,
                "--jobs",
                "1",
                "--no-figures",
            ],
            None,
        );
        assert!(r.status.success(), "{}", text(&r));
    };
    run("0/2"); // 2 of the 3 cases (positions 0 and 2)
    let r = ibsweep(&["merge", o], None);
    assert_eq!(r.status.code(), Some(4), "{}", text(&r));
    let t = text(&r);
    assert!(t.contains("merged 2 of 3 cases"), "{t}");
    assert!(t.contains("shard 0: 2 cases: done 2"), "{t}");
    assert!(t.contains("shard 1: 1 case: pending 1"), "{t}");
    assert!(t.contains("sbatch --array=1 "), "{t}");
    let merged = ibsweep::output::read_parquet(&out.join("summary.parquet")).unwrap();
    assert_eq!(merged.height(), 2);

    let r = ibsweep(&["status", o], None);
    let t = text(&r);
    assert!(
        t.contains("SLURM: 2 shards, array job 11, merge job 12"),
        "{t}"
    );
    assert!(t.contains("shard 1: 1 case: pending 1"), "{t}");
    let r = ibsweep(&["status", o, "--format", "json"], None);
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["slurm"]["shards"], 2);
    assert_eq!(v["slurm"]["progress"][0]["finished"], true);
    assert_eq!(v["slurm"]["progress"][1]["finished"], false);

    run("1/2");
    let r = ibsweep(&["merge", o], None);
    assert!(r.status.success(), "{}", text(&r));
    assert!(text(&r).contains("merged 3 of 3 cases"), "{}", text(&r));
    let merged = ibsweep::output::read_parquet(&out.join("summary.parquet")).unwrap();
    assert_eq!(merged.height(), 3);
    let _ = std::fs::remove_dir_all(&base);
}
