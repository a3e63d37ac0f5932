//! Contact between the two filaments of sweeps/quick.toml's L = 0.3, D = 0.3, Kb = 0.01 case
//! (128×32, Gaussian σ = 1/64, N = 26, stokes at dt = 5e-4, to t = 3, contact_range 0.08 as
//! quick.toml sets it): with the repulsion their gap stays above 0.3 of the scene's default
//! range (0.05 = 3.2σ; 0.3 of it is about 1σ) at every sample, in the quick.toml tilt (−5°) and in
//! the +5°
//! reading; without it (+5°) they end up stacked closer than the touch threshold and the
//! summary flags them. A range inside the Gaussian's 5σ reach is refused.

use ibsweep::output::frame;
use ibsweep::output::read_parquet;
use std::path::PathBuf;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");
const RANGE: f64 = 0.05; // the scene's default contact_range, the yardstick of the gaps

fn run(name: &str, extra: &[&str]) -> PathBuf {
    let out = std::env::temp_dir().join(format!(
        "ibsweep-test-contact-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&out);
    let mut args = vec![
        "case",
        "two_filaments_shear",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in [
        // as sweeps/quick.toml: σ = 1/64 (= h here), N = 26, the scene's Stokes fluid
        "nx=128",
        "ny=32",
        "kernel_sigma=0.015625",
        "contact_range=0.08",
        "scheme=stokes",
        "dt=5e-4",
        "t_end=3",
        "sample_dt=0.02",
        "L=0.3",
        "D=0.3",
        "Kb=0.01",
    ]
    .iter()
    .chain(extra)
    {
        args.push("--set");
        args.push(s);
    }
    let o = Command::new(BIN)
        .args(&args)
        .output()
        .expect("ibsweep runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn gaps(out: &std::path::Path) -> (Vec<f64>, bool) {
    let ts = read_parquet(&out.join("timeseries.parquet")).unwrap();
    let s = read_parquet(&out.join("summary.parquet")).unwrap();
    assert_eq!(
        frame::text_values(&s, "status").unwrap()[0],
        "done",
        "stable at the default dt"
    );
    (
        frame::f64_values(&ts, "min_body_gap").unwrap().to_vec(),
        frame::bool_values(&s, "bodies_touched").unwrap()[0].unwrap(),
    )
}

#[test]
fn quick_filaments_keep_apart_with_contact_and_stack_without() {
    for angle in ["angle=-5", "angle=5"] {
        let (g, touched) = gaps(&run(&format!("on{angle}"), &[angle]));
        assert_eq!(g.len(), 151);
        let min = g.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            min > 0.3 * RANGE,
            "{angle}: gap {min} fell below 0.3 × {RANGE}"
        );
        assert!(!touched);
    }
    let (g, touched) = gaps(&run("off", &["angle=5", "contact=false"]));
    let min = g.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        min < 0.25 * RANGE,
        "without contact the +5° pair stacks: gap {min}"
    );
    assert!(touched, "and the summary says so");
}

/// The scene's default range (0.05) is inside σ = 1/64's reach (5σ = 0.078): there the +5°
/// pair touched (gap 0.003), so the case is refused, naming the field and the remedy.
#[test]
fn a_contact_range_inside_the_gaussian_reach_is_refused() {
    let out =
        std::env::temp_dir().join(format!("ibsweep-test-contact-reach-{}", std::process::id()));
    let o = Command::new(BIN)
        .args(["case", "two_filaments_shear", "--out"])
        .arg(&out)
        .args([
            "--set",
            "nx=128",
            "--set",
            "ny=32",
            "--set",
            "kernel_sigma=0.015625",
        ])
        .output()
        .expect("ibsweep runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("contact_range") && err.contains("0.078125"),
        "{err}"
    );
    assert!(!out.join("summary.parquet").exists());
    let _ = std::fs::remove_dir_all(&out);
}

/// Contact only at contact: with the range in radii (contact_range = 0), a pair whose tips
/// start closer than 3a (inside the range) is refused naming the gap, an overlapping pair
/// (closer than 2a) names D, and a pair 3a apart builds.
#[test]
fn filaments_starting_inside_the_contact_range_are_refused() {
    use ibsweep::scene::{build, scene};
    let a = 2.0 * (-0.5f64 * 0.577_215_664_901_532_9).exp() / 128.0;
    let at = |d: f64| {
        let mut p = scene("two_filaments_shear").unwrap().defaults;
        p.apply_text(&["contact_range=0", "angle=0", "seed_c=0", "L=0.2"].map(String::from))
            .unwrap();
        p.set("D", d).unwrap();
        build("two_filaments_shear", &p).map(|_| ())
    };
    let e = at(0.2 + 2.5 * a).unwrap_err();
    assert_eq!(e.field, "contact_gap", "{e}");
    let text = e.to_string();
    assert!(text.contains("0.5") && text.contains("radii"), "{text}");
    let e = at(0.2 + 1.5 * a).unwrap_err();
    assert_eq!(e.field, "D", "{e}");
    assert!(e.to_string().contains("overlap"), "{e}");
    at(0.2 + 3.01 * a).unwrap();
    // with the repulsion off, only an overlap is refused
    let mut p = scene("two_filaments_shear").unwrap().defaults;
    p.apply_text(
        &[
            "contact_range=0",
            "contact=false",
            "angle=0",
            "seed_c=0",
            "L=0.2",
            "D=0.225",
        ]
        .map(String::from),
    )
    .unwrap();
    build("two_filaments_shear", &p).unwrap();
}

/// The ch. 7 campaign, converged in every knob (sweeps/two_filaments.toml), builds all of its
/// 144 cases: none starts inside the one-radius contact range, every filament has ds ≤ 0.26σ
/// (the same resolution at every L), and with the thesis's D = 0.3 its L = 0.3 cases would be
/// refused, which is why that file moves them to D = 0.33.
#[test]
fn the_two_filament_campaign_starts_outside_contact_at_one_resolution() {
    use ibsweep::campaign::sweep::Sweep;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sweeps")
        .join("two_filaments.toml");
    let sweep = Sweep::load(&path).unwrap();
    let cases = sweep.expand().unwrap();
    assert_eq!(cases.len(), 144);
    let sigma = 1.0 / 128.0;
    let mut ratios = Vec::new();
    for case in &cases {
        let built = case
            .build()
            .unwrap_or_else(|e| panic!("{}: {e}", case.id()));
        for body in &built.sim.bodies {
            let ds_over_sigma = body.spacing() / sigma;
            assert!(
                ds_over_sigma <= 0.26 + 1e-12,
                "{}: ds = {ds_over_sigma}σ",
                case.id()
            );
            ratios.push(ds_over_sigma);
        }
    }
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &r| (a.min(r), b.max(r)));
    assert!(
        hi - lo < 0.01,
        "ds/σ spans {lo:.4}–{hi:.4} over the lengths"
    );
    let at_thesis_d = cases
        .iter()
        .find(|c| c.params.f64("L").ok() == Some(0.3))
        .map(|c| {
            let mut p = c.params.clone();
            p.set("D", 0.3).unwrap();
            ibsweep::scene::build(&c.scene, &p).map(|_| ())
        })
        .unwrap();
    let e = at_thesis_d.unwrap_err();
    assert_eq!(e.field, "contact_gap", "{e}");
}
