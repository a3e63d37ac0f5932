//! Figures and the campaign report (issue 18), through the command line: every
//! figure-writing command writes a PNG that decodes, at the size its header states (and the
//! plot module's 1200 × 800 for charts, 1200 × 860 for response surfaces); the report has each
//! section, with its data when they
//! exist and a "not present" sentence when they do not.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

const SWEEP: &str = r#"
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
t_end = 0.2
[axes]
L = [0.2, 0.3]
Kb = [0.1, 1.0]
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ibsweep-figures-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ibsweep(args: &[&str]) -> String {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "ibsweep {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// Decode the PNG fully (every pixel); its decoded size, which must equal its header's.
fn decoded_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let (hw, hh) = (reader.info().width, reader.info().height);
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: does not decode: {e}", path.display()));
    assert_eq!((frame.width, frame.height), (hw, hh), "{}", path.display());
    // Not blank: more than one colour among the pixels.
    let px = frame.buffer_size() / frame.height as usize / frame.width as usize;
    let first = &buf[..px];
    assert!(
        buf[..frame.buffer_size()].chunks(px).any(|p| p != first),
        "{} is one colour",
        path.display()
    );
    (hw, hh)
}

/// A 4-case campaign in `dir/run` (shared by the tests that need one).
fn campaign(dir: &Path) -> PathBuf {
    let sweep = dir.join("tiny.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let run = dir.join("run");
    ibsweep(&[
        "run",
        sweep.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    run
}

#[test]
fn every_figure_command_writes_a_png_that_decodes_at_its_size() {
    let dir = tmp("commands");
    let run = campaign(&dir);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let summary = s(&run.join("summary.parquet"));
    let case = std::fs::read_dir(run.join("cases"))
        .unwrap()
        .flatten()
        .next()
        .unwrap()
        .path();
    // Evolution figure of every case (written by `run`), a panel per frame.
    let evolution = case.join("evolution.png");
    let (w, h) = decoded_size(&evolution);
    assert!(w >= 900 && h >= 300, "evolution {w}×{h}");

    // Sizes as the plot module states them: charts 1200 × 800, response surfaces 1200 × 860.
    let charts = [
        (
            "regime.png",
            vec![
                "plot",
                "regime",
                &summary,
                "--x",
                "VFF",
                "--class",
                "f1_orbit_class",
                "--by",
                "L",
                "--logx",
            ],
        ),
        (
            "surface.png",
            vec![
                "plot",
                "surface",
                &summary,
                "--x",
                "Kb",
                "--y",
                "L",
                "--z",
                "f1_mean_theta_deg",
                "--logx",
            ],
        ),
        (
            "profile.png",
            vec![
                "plot",
                "profile",
                &summary,
                "--x",
                "Kb",
                "--y",
                "f1_mean_theta_deg",
                "--points",
            ],
        ),
    ];
    for (name, mut args) in charts {
        let out = s(&dir.join(name));
        args.extend(["-o", &out]);
        ibsweep(&args);
        let stated = if name == "surface.png" {
            (1200, 860)
        } else {
            (1200, 800)
        };
        assert_eq!(decoded_size(Path::new(&out)), stated, "{name}");
    }
    let series = s(&dir.join("series.png"));
    ibsweep(&[
        "plot",
        "series",
        &s(&case),
        "--y",
        "theta",
        "--y2",
        "d_ee",
        "-o",
        &series,
    ]);
    // Two stacked 1200 × 560 panels.
    assert_eq!(decoded_size(Path::new(&series)), (1200, 1120));

    // One case of the membrane: the evolution figure gains its deflection panel below.
    let m = dir.join("membrane");
    ibsweep(&[
        "case",
        "membrane",
        "--set",
        "nx=64",
        "--set",
        "ny=16",
        "--set",
        "N=14",
        "--set",
        "t_end=0.05",
        "--set",
        "kernel=peskin",
        "--set",
        "kernel_sigma=0",
        "--out",
        &s(&m),
    ]);
    let (mw, mh) = decoded_size(&m.join("evolution.png"));
    assert!(mh > h && mw >= 900, "membrane evolution {mw}×{mh}");

    // Accuracy chart and surrogate parity figure.
    let acc = dir.join("acc");
    ibsweep(&[
        "accuracy",
        "membrane",
        "--grids",
        "32x8,64x16",
        "--dt",
        "2e-3",
        "--scheme",
        "implicit",
        "--reference",
        "128x32:1e-3:implicit",
        "--thesis",
        "64x16:2e-3:implicit",
        "--t-end",
        "0.02",
        "--set",
        "kernel=peskin",
        "--set",
        "kernel_sigma=0",
        "--out",
        &s(&acc),
    ]);
    assert_eq!(decoded_size(&acc.join("accuracy.png")), (1200, 800));
    // The committed coarse membrane campaign: its ratio is dominated by Hy (three levels),
    // so the parity figure has a panel per level, side by side.
    let table =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("results/campaigns/membrane_coarse.parquet");
    let model = dir.join("fit/model.json");
    ibsweep(&[
        "fit",
        "--table",
        &s(&table),
        "--inputs",
        "L,Hy,Kb",
        "--log-inputs",
        "Kb",
        "--target",
        "flow_rate_ratio",
        "--arch",
        "4",
        "--folds",
        "3",
        "--filter",
        "status=done",
        "--out",
        &s(&model),
    ]);
    let (pw, ph) = decoded_size(&dir.join("fit/model.parity.png"));
    assert!(
        pw > 1500 && ph >= 600,
        "parity {pw}×{ph}: expected three level panels"
    );

    let stab = dir.join("stab");
    ibsweep(&[
        "stability",
        "membrane",
        "--dt",
        "1e-3,4e-3",
        "--ks",
        "25000",
        "--steps",
        "5",
        "--set",
        "nx=32",
        "--set",
        "ny=8",
        "--set",
        "N=8",
        "--set",
        "kernel=peskin",
        "--set",
        "kernel_sigma=0",
        "--out",
        &s(&stab),
    ]);
    let maps: Vec<PathBuf> = std::fs::read_dir(&stab)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(!maps.is_empty());
    for p in maps {
        assert_eq!(decoded_size(&p), (1200, 800), "{}", p.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The text of section `id` of the page.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .unwrap_or_else(|| panic!("no section {id}"));
    let end = start + html[start..].find("</section>").expect("closed");
    &html[start..end]
}

#[test]
fn report_has_each_section_and_says_when_its_data_are_missing() {
    let dir = tmp("report");
    let run = campaign(&dir);
    let page = dir.join("out/report.html");
    let stdout = ibsweep(&[
        "report",
        run.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(stdout.contains("report of 4 cases"), "{stdout}");
    let html = std::fs::read_to_string(&page).unwrap();
    for id in ibsweep::report::SECTIONS {
        section(&html, id);
    }
    // Data present: the axes, counts, timing, regime maps and heat maps with figures.
    assert!(section(&html, "sweep").contains("0.1, 1.0"));
    assert!(section(&html, "status").contains("st-done\">done</span></td><td>4"));
    assert!(section(&html, "time").contains("CPU time"));
    for id in ["regime", "heatmaps"] {
        assert!(
            section(&html, id).contains("<img src=\"data:image/png;base64,iVBOR"),
            "section {id} has no embedded PNG"
        );
        assert!(!section(&html, id).contains("Not present"));
    }
    // No audit, no fit, no failure yet: each says so.
    for id in ["convergence", "surrogate", "failures"] {
        assert!(
            section(&html, id).contains("Not present"),
            "section {id} should say its data are not present"
        );
    }
    // Links to the cases' figures, relative to the page (../run/cases/<id>/evolution.png).
    assert_eq!(
        section(&html, "cases").matches("evolution.png</a>").count(),
        4
    );
    assert!(section(&html, "cases").contains("href=\"../run/cases/"));
    // Nothing outside the page is loaded: every image is embedded.
    assert_eq!(
        html.matches("<img src=\"data:").count(),
        html.matches("<img").count()
    );

    // Now give it a convergence table, a surrogate parity figure and a failed case.
    // (a stand-in table under the name `ibsweep converge … --out RUN` writes)
    std::fs::copy(run.join("summary.parquet"), run.join("converge.parquet")).unwrap();
    std::fs::create_dir_all(run.join("fit")).unwrap();
    let case = std::fs::read_dir(run.join("cases"))
        .unwrap()
        .flatten()
        .next()
        .unwrap()
        .path();
    std::fs::copy(case.join("evolution.png"), run.join("fit/model.parity.png")).unwrap();
    // A failed case has neither a summary nor the done marker (done.json).
    std::fs::remove_file(case.join("summary.parquet")).unwrap();
    let _ = std::fs::remove_file(case.join("done.json"));
    std::fs::write(
        case.join("failed.json"),
        r#"{"reason": "length error 0.7 exceeds 0.5 at t = 0.1"}"#,
    )
    .unwrap();
    ibsweep(&[
        "report",
        run.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    let html = std::fs::read_to_string(&page).unwrap();
    let audit = section(&html, "convergence");
    assert!(!audit.contains("Not present") && audit.contains("converge.parquet (4 rows)"));
    let fit = section(&html, "surrogate");
    assert!(!fit.contains("Not present") && fit.contains("data:image/png;base64,"));
    let failures = section(&html, "failures");
    assert!(
        failures.contains("length error 0.7 exceeds 0.5"),
        "{failures}"
    );
    assert!(section(&html, "status").contains("st-failed\">failed</span></td><td>1"));
    let _ = std::fs::remove_dir_all(&dir);
}
