//! Pictures (issue 7): field snapshots of a case (PNG, VTK read back by a tiny parser) do
//! not change the numerics, and `ibsweep plot` figures have the expected size and name a
//! missing column.

use ibsweep::case::snapshots::FieldOptions;
use ibsweep::case::{CaseSpec, Outcome, RunOptions, run_case};
use ibsweep::output::{read_parquet, write_csv, write_parquet};
use ibsweep::plot::tables::{
    ProfileSpec, RegimeSpec, SurfaceSpec, case_series, profile_plot, regime_map, surface,
};
use ibsweep::scene::scene;
use polars::prelude::DataFrame;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ibsweep-pictures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let be = |a: usize| u32::from_be_bytes(bytes[a..a + 4].try_into().unwrap());
    (be(16), be(20))
}

/// A minimal reader of our ASCII VTK XML: an attribute of the first tag that has it, and
/// the numbers of a named `DataArray` inside `<section>` (PointData, CellData, …).
struct Vtk(String);

impl Vtk {
    fn read(path: &Path) -> Vtk {
        Vtk(std::fs::read_to_string(path).unwrap())
    }

    fn attr(&self, name: &str) -> String {
        let key = format!("{name}=\"");
        let at = self.0.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
        self.0[at..at + self.0[at..].find('"').unwrap()].to_string()
    }

    fn array(&self, section: &str, name: &str) -> Vec<f64> {
        let start = self.0.find(&format!("<{section}")).unwrap();
        let end = start + self.0[start..].find(&format!("</{section}>")).unwrap();
        let part = &self.0[start..end];
        let key = format!("Name=\"{name}\"");
        let at = part
            .find(&key)
            .unwrap_or_else(|| panic!("no {section}/{name}"));
        let open = at + part[at..].find('>').unwrap() + 1;
        let close = open + part[open..].find("</DataArray>").unwrap();
        part[open..close]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    }
}

fn small_case() -> CaseSpec {
    let mut p = scene("two_filaments_shear").unwrap().defaults;
    let sets: Vec<String> = [
        "nx=128",
        "ny=32",
        "N=20",
        "L=0.3",
        "kernel=peskin",
        "kernel_sigma=0",
        "spacing_filter=8",
        "scheme=implicit_cn",
        "Kb=0.01",
        "dt=1e-4",
        "t_end=0.05",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    p.apply_text(&sets).unwrap();
    CaseSpec {
        scene: "two_filaments_shear".into(),
        params: p,
    }
}

fn run(spec: &CaseSpec, dir: &Path, fields: Option<FieldOptions>) {
    let opts = RunOptions {
        figures: false,
        fields,
        ..Default::default()
    };
    let stop = AtomicBool::new(false);
    let (outcome, _) = run_case(spec, &spec.id(), dir, &opts, &stop, |_, _| {}).unwrap();
    assert!(matches!(outcome, Outcome::Finished(_)), "{outcome:?}");
}

#[test]
fn field_snapshots_png_and_vtk_and_the_numerics_are_unchanged() {
    let spec = small_case();
    let root = temp_dir("fields");
    let (with, without) = (root.join("with"), root.join("without"));
    run(
        &spec,
        &with,
        Some(FieldOptions::parse("png,vtk", Some(0.025)).unwrap()),
    );
    run(&spec, &without, None);
    let a = read_parquet(&with.join("timeseries.parquet")).unwrap();
    let b = read_parquet(&without.join("timeseries.parquet")).unwrap();
    assert_eq!(a, b, "writing fields changed the time series");

    let fields = with.join("fields");
    for t in ["000.000000", "000.025000", "000.050000"] {
        for f in ["vorticity_t{}.png", "flow_t{}.vtr", "bodies_t{}.vtp"] {
            let name = f.replace("{}", t);
            assert!(fields.join(&name).exists(), "missing {name}");
        }
    }
    let (w, h) = png_size(&fields.join("vorticity_t000.025000.png"));
    assert_eq!(w, 1200);
    assert!(h > 200 && h < 600, "a 4:1 channel picture is wide: {w}×{h}");

    // t = 0 is the developed shear flow: Couette between walls at ±U.
    let built = spec.build().unwrap();
    let flow = built.sim.fluid.flow;
    let (ub, ut, ly) = (flow.wall_bottom, flow.wall_top, built.sim.grid.ly);
    assert!(ut - ub > 0.0);
    let vtr = Vtk::read(&fields.join("flow_t000.000000.vtr"));
    assert_eq!(vtr.attr("WholeExtent"), "0 128 0 32 0 0");
    assert_eq!(vtr.array("Coordinates", "x").len(), 129);
    assert_eq!(vtr.array("Coordinates", "y").len(), 33);
    assert_eq!(vtr.array("CellData", "pressure").len(), 128 * 32);
    let vel = vtr.array("CellData", "velocity");
    assert_eq!(vel.len(), 3 * 128 * 32);
    let w_exact = -(ut - ub) / ly;
    let w = vtr.array("PointData", "vorticity");
    assert_eq!(w.len(), 129 * 33);
    assert!(
        w.iter().all(|x| (x - w_exact).abs() < 1e-9 * w_exact.abs()),
        "ω ≠ {w_exact}"
    );
    assert!(
        vtr.array("CellData", "vorticity")
            .iter()
            .all(|x| (x - w_exact).abs() < 1e-9)
    );
    // u at the first cell centre row is the Couette value at y = hy/2
    let hy = ly / 32.0;
    let u0 = ub + (ut - ub) * 0.5 * hy / ly;
    assert!((vel[0] - u0).abs() < 1e-12, "u = {} vs {u0}", vel[0]);
    // ψ: zero on the bottom wall; on the top wall the flow rate (ub + ut)·ly/2
    let psi = vtr.array("PointData", "psi");
    assert!(psi[..129].iter().all(|&p| p == 0.0));
    let q = 0.5 * (ub + ut) * ly;
    assert!(psi[32 * 129..].iter().all(|p| (p - q).abs() < 1e-12));
    assert_eq!(vtr.array("FieldData", "TimeValue"), vec![0.0]);

    let vtp = Vtk::read(&fields.join("bodies_t000.050000.vtp"));
    assert_eq!(
        vtp.attr("NumberOfLines"),
        built.sim.bodies.len().to_string()
    );
    assert_eq!(vtp.array("Lines", "offsets"), vec![20.0, 40.0]);

    let pvd = std::fs::read_to_string(fields.join("fields.pvd")).unwrap();
    let listed: Vec<&str> = pvd
        .lines()
        .filter_map(|l| l.split("file=\"").nth(1))
        .map(|r| r.trim_end_matches("\"/>"))
        .collect();
    assert_eq!(
        listed,
        [
            "flow_t000.000000.vtr",
            "bodies_t000.000000.vtp",
            "flow_t000.025000.vtr",
            "bodies_t000.025000.vtp",
            "flow_t000.050000.vtr",
            "bodies_t000.050000.vtp"
        ]
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn unknown_field_format_is_named_by_the_cli() {
    let dir = temp_dir("cli");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ibsweep"))
        .args([
            "case",
            "two_filaments_shear",
            "--fields",
            "png,gif",
            "--out",
        ])
        .arg(dir.join("case"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`gif`") && err.contains("png, vtk"), "{err}");
    assert!(
        !dir.join("case").exists(),
        "nothing is run after a bad option"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn summary_table() -> DataFrame {
    let (mut vff, mut l, mut kb, mut k, mut class, mut tumbles) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for &li in &[0.2, 0.3] {
        for &kbi in &[0.01, 0.1, 1.0] {
            for &ki in &[8.0, 16.0] {
                let v: f64 = ki * li * li * li / kbi;
                vff.push(v);
                l.push(li);
                kb.push(kbi);
                k.push(ki);
                class.push(if v > 1.0 { "springy" } else { "rigid" });
                tumbles.push((v.ln().max(0.0)).round() as i64);
            }
        }
    }
    polars::df!(
        "VFF" => vff,
        "L" => l,
        "Kb" => kb,
        "K" => k,
        "orbit_class" => class,
        "tumbling_half_turns" => tumbles,
    )
    .unwrap()
}

#[test]
fn plot_figures_from_tables_and_missing_columns() {
    let dir = temp_dir("plot");
    let t = summary_table();
    let csv = dir.join("summary.csv");
    write_csv(&t, &csv).unwrap();
    let table = ibsweep::output::frame::read_table(&csv).unwrap();
    let src = csv.display().to_string();

    let regime = RegimeSpec {
        x: "VFF".into(),
        class: "orbit_class".into(),
        by: Some("L".into()),
        log_x: true,
        ..Default::default()
    };
    let out = dir.join("regime.png");
    regime_map(&table, &src, &regime, &out).unwrap();
    assert_eq!(png_size(&out), (1200, 800));

    let spec = SurfaceSpec {
        x: "Kb".into(),
        y: "K".into(),
        z: "tumbling_half_turns".into(),
        log_x: true,
        ..Default::default()
    };
    let out = dir.join("surface.png");
    surface(&table, &src, &spec, &out).unwrap();
    assert_eq!(png_size(&out), (1200, 860));

    let bad = RegimeSpec {
        class: "class".into(),
        ..regime.clone()
    };
    let err = regime_map(&table, &src, &bad, &dir.join("x.png"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("no column `class`"), "{err}");
    assert!(err.contains("did you mean orbit_class"), "{err}");
    assert!(
        err.contains("VFF, L, Kb, K, orbit_class, tumbling_half_turns"),
        "{err}"
    );
    let bad = SurfaceSpec {
        z: "tumbles".into(),
        ..spec
    };
    let err = surface(&table, &src, &bad, &dir.join("x.png"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("`tumbles`") && err.contains("summary.csv"),
        "{err}"
    );
    assert!(!dir.join("x.png").exists());

    // a case folder with a two-filament time series
    let case = dir.join("case");
    let tt: Vec<f64> = (0..40).map(|k| k as f64 * 0.05).collect();
    let ts = polars::df!(
        "t" => tt.clone(),
        "f1_theta_deg" => tt.iter().map(|x| 10.0 * x).collect::<Vec<_>>(),
        "f2_theta_deg" => tt.iter().map(|x| -5.0 * x).collect::<Vec<_>>(),
        "separation" => tt.iter().map(|x| 1.0 + x).collect::<Vec<_>>(),
    )
    .unwrap();
    write_parquet(&ts, &case.join("timeseries.parquet")).unwrap();
    let out = dir.join("series.png");
    case_series(&case, &["theta".into()], &["separation".into()], &out).unwrap();
    assert_eq!(png_size(&out), (1200, 1120));
    case_series(&case, &["f1_theta_deg".into()], &[], &out).unwrap();
    assert_eq!(png_size(&out), (1200, 560));
    let err = case_series(&case, &["beta".into()], &[], &out)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no column `beta`") && err.contains("f1_theta_deg, f2_theta_deg"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn profile_plot_draws_columns_against_y_and_names_a_missing_column() {
    let dir = temp_dir("profile");
    let ys: Vec<f64> = (0..50).map(|k| (k as f64 + 0.5) / 50.0).collect();
    let mut files = Vec::new();
    for (k, name) in ["cc", "ct"].iter().enumerate() {
        let peak = 0.3 + 0.1 * k as f64;
        let u = |c: f64| {
            ys.iter()
                .map(|y| peak * 4.0 * y * (1.0 - y) * c)
                .collect::<Vec<_>>()
        };
        let t = polars::df!(
            "y" => ys.clone(),
            "u_crest" => u(1.0),
            "u_trough" => u(0.5),
        )
        .unwrap();
        let file = dir.join(name).join("profiles.parquet");
        write_parquet(&t, &file).unwrap();
        files.push(file);
    }
    let spec = ProfileSpec {
        x: "y".into(),
        y: vec!["u_crest".into(), "u_trough".into()],
        labels: vec!["CC".into(), "CT".into()],
        points: true,
        ..Default::default()
    };
    let out = dir.join("profile.png");
    profile_plot(&files, &spec, &out).unwrap();
    assert_eq!(png_size(&out), (1200, 800));

    let bad = ProfileSpec {
        y: vec!["u_crest".into(), "u_inlet".into()],
        ..spec
    };
    let missing = dir.join("missing.png");
    let err = profile_plot(&files, &bad, &missing)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no column `u_inlet`") && err.contains("y, u_crest, u_trough"),
        "{err}"
    );
    assert!(err.contains("profiles.parquet"), "{err}");
    assert!(!missing.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn interrupted_and_resumed_case_writes_the_same_snapshots() {
    let spec = small_case();
    let root = temp_dir("resume");
    let fields = || Some(FieldOptions::parse("vtk", Some(0.025)).unwrap());
    let (whole, parts) = (root.join("whole"), root.join("parts"));
    run(&spec, &whole, fields());
    let opts = RunOptions {
        figures: false,
        fields: fields(),
        ..Default::default()
    };
    let stop = AtomicBool::new(false);
    let (outcome, _) = run_case(&spec, &spec.id(), &parts, &opts, &stop, |s, _| {
        if s >= 320 {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    })
    .unwrap();
    assert!(matches!(outcome, Outcome::Interrupted), "{outcome:?}");
    assert!(!parts.join("fields/flow_t000.050000.vtr").exists());
    run(&spec, &parts, fields());
    let listing = |d: &Path| {
        let mut names: Vec<String> = std::fs::read_dir(d.join("fields"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        names.sort();
        names
    };
    assert_eq!(listing(&whole), listing(&parts));
    for name in listing(&whole) {
        let a = std::fs::read_to_string(whole.join("fields").join(&name)).unwrap();
        let b = std::fs::read_to_string(parts.join("fields").join(&name)).unwrap();
        assert!(a == b, "{name} differs after the resume");
    }
    let _ = std::fs::remove_dir_all(&root);
}
