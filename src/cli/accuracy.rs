//! `ibsweep accuracy`: error against CPU seconds for grids × dt × schemes of one scene,
//! measured against a refined reference; Parquet + a log–log chart with the Pareto front,
//! the cheapest setting meeting a target, and the time-to-accuracy ratio against the thesis
//! setting.

use crate::accuracy::{Setting, pareto_front, run_all, shape_error};
use crate::output::{Table, write_parquet};
use crate::plot::{Series, line_plot};
use crate::scene::scene;
use anyhow::{Context, bail};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene name.
    pub scene: String,
    /// Grids of the cross product, as NXxNY (e.g. 128x32,256x64).
    #[arg(long, value_delimiter = ',')]
    pub grids: Vec<String>,
    /// Time steps of the cross product.
    #[arg(long, value_delimiter = ',', value_parser = super::check::time)]
    pub dt: Vec<f64>,
    /// Schemes of the cross product (explicit, implicit, implicit_cn).
    #[arg(long, value_delimiter = ',', default_value = "implicit")]
    pub scheme: Vec<String>,
    /// Lagrangian point factors of the cross product (1 = the scene's ds/h, 0.5 = half the
    /// points).
    #[arg(long, value_delimiter = ',', default_value = "1", value_parser = super::check::factor)]
    pub n_factor: Vec<f64>,
    /// Also run every cross-product setting without the advection term.
    #[arg(long)]
    pub also_no_advection: bool,
    /// Extra single settings, NXxNY:dt:scheme[:noadv][:nF] (e.g. 512x128:1e-5:explicit,
    /// 512x128:1e-3:implicit:n0.5).
    #[arg(long = "add", value_delimiter = ',')]
    pub extra: Vec<String>,
    /// The refined reference, NXxNY:dt:scheme.
    #[arg(long, required = true)]
    pub reference: String,
    /// The thesis's setting, for the time-to-accuracy ratio (must be among the settings).
    #[arg(long, default_value = "512x128:1e-5:explicit")]
    pub thesis: String,
    /// The accuracy target: largest accepted shape error (fraction of the length). Default:
    /// the scene's own (0.001 membrane, 0.01 two_filaments_shear, 0.02 otherwise; see
    /// `accuracy::scene_target`).
    #[arg(long, value_parser = super::check::factor)]
    pub target: Option<f64>,
    /// A setting "matches the thesis's accuracy" when its error is at most this many times
    /// the thesis setting's (errors this close are within the reference's own uncertainty).
    #[arg(long, default_value_t = 1.1, value_parser = super::check::factor)]
    pub match_factor: f64,
    /// End time of every run (shapes are compared at `samples` equal intervals up to it).
    #[arg(long, value_parser = super::check::time)]
    pub t_end: f64,
    /// Times the shapes are compared at.
    #[arg(long, default_value_t = 10, value_parser = super::check::count)]
    pub samples: usize,
    /// Parameter overrides for every run, e.g. --set Kb=1.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Runs at once (each is timed on its own thread's CPU clock).
    #[arg(long, value_parser = super::check::jobs)]
    pub jobs: Option<usize>,
    /// Output folder (accuracy.parquet, accuracy.png, accuracy.md).
    #[arg(long)]
    pub out: PathBuf,
}

/// Parse `NXxNY:dt:scheme[:noadv][:nF]`.
fn parse_setting(text: &str) -> anyhow::Result<Setting> {
    let parts: Vec<&str> = text.split(':').collect();
    let usage = || {
        format!(
            "setting `{text}`: expected NXxNY:dt:scheme[:noadv][:nF], e.g. 256x64:1e-4:implicit:n0.5"
        )
    };
    if parts.len() < 3 {
        bail!(usage());
    }
    let (nx, ny) = parse_grid(parts[0])?;
    let dt: f64 = parts[1]
        .parse()
        .with_context(|| format!("setting `{text}`: dt `{}` is not a number", parts[1]))?;
    parts[2]
        .parse::<crate::stepper::Scheme>()
        .with_context(|| format!("setting `{text}`"))?;
    let mut s = Setting::new(nx, ny, dt, parts[2]);
    for extra in &parts[3..] {
        if *extra == "noadv" {
            s.advection = false;
        } else if let Some(f) = extra.strip_prefix('n').and_then(|f| f.parse::<f64>().ok()) {
            s.n_factor = f;
        } else {
            bail!(usage());
        }
    }
    Ok(s)
}

fn parse_grid(text: &str) -> anyhow::Result<(usize, usize)> {
    let (a, b) = text
        .split_once('x')
        .with_context(|| format!("grid `{text}`: expected NXxNY, e.g. 256x64"))?;
    Ok((
        a.parse()
            .with_context(|| format!("grid `{text}`: `{a}` is not a count"))?,
        b.parse()
            .with_context(|| format!("grid `{text}`: `{b}` is not a count"))?,
    ))
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let def = scene(&args.scene)?;
    let mut base = def.defaults.clone();
    base.apply_text(&args.sets)?;
    let lx = base.f64("Lx").unwrap_or(f64::INFINITY);
    let mut settings = Vec::new();
    for g in &args.grids {
        let (nx, ny) = parse_grid(g)?;
        for &dt in &args.dt {
            for s in &args.scheme {
                s.parse::<crate::stepper::Scheme>()?;
                for &nf in &args.n_factor {
                    for adv in [true, false] {
                        if adv || args.also_no_advection {
                            let mut st = Setting::new(nx, ny, dt, s);
                            st.advection = adv;
                            st.n_factor = nf;
                            settings.push(st);
                        }
                    }
                }
            }
        }
    }
    for e in &args.extra {
        settings.push(parse_setting(e)?);
    }
    let reference = parse_setting(&args.reference)?;
    let target = args
        .target
        .unwrap_or_else(|| crate::accuracy::scene_target(&args.scene));
    let thesis = parse_setting(&args.thesis)?;
    if !settings.contains(&thesis) {
        settings.push(thesis.clone());
    }
    settings.retain(|s| s != &reference);
    settings.insert(0, reference.clone());
    if args.samples == 0 || args.t_end.is_nan() || args.t_end <= 0.0 {
        bail!("--t-end must be positive and --samples at least 1");
    }
    let samples: Vec<f64> = (1..=args.samples)
        .map(|i| args.t_end * i as f64 / args.samples as f64)
        .collect();
    let jobs = args.jobs.unwrap_or_else(super::cores);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    eprintln!(
        "{}: {} settings (reference {}) to t = {} on {jobs} threads",
        args.scene,
        settings.len(),
        reference.label(),
        args.t_end
    );
    let bar = indicatif::ProgressBar::new(settings.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs {elapsed} {msg}")
            .expect("template"),
    );
    // The reference is the costliest run: reuse it when the same one was run before here.
    let cache_path = args.out.join("reference.json");
    let cache_key = serde_json::json!({
        "scene": args.scene, "reference": reference.label(), "t_end": args.t_end,
        "samples": args.samples, "sets": args.sets, "result_version": crate::campaign::id::RESULT_VERSION,
    });
    let cached: Option<crate::accuracy::RunResult> = std::fs::read(&cache_path)
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .filter(|v| v["key"] == cache_key)
        .and_then(|v| serde_json::from_value(v["result"].clone()).ok());
    if cached.is_some() {
        eprintln!("reusing the reference from {}", cache_path.display());
        settings.remove(0);
        bar.set_length(settings.len() as u64);
    }
    let mut results = run_all(&base, &args.scene, &settings, &samples, jobs, |r| {
        bar.set_message(format!("{} {:.1}s", r.setting.label(), r.cpu_seconds));
        bar.inc(1);
    });
    match cached {
        Some(r) => results.insert(0, r),
        None if results[0].ok() => {
            let doc = serde_json::json!({"key": cache_key, "result": &results[0]});
            crate::output::atomic_write(&cache_path, |w| {
                serde_json::to_writer(w, &doc).map_err(|e| crate::output::OutputError::Io {
                    path: cache_path.clone(),
                    error: e.into(),
                })
            })?;
        }
        None => {}
    }
    bar.finish_and_clear();
    let refr = &results[0];
    if !refr.ok() {
        bail!(
            "the reference {} failed: {}",
            reference.label(),
            refr.status
        );
    }
    let errors: Vec<f64> = results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            if i == 0 {
                f64::NAN
            } else {
                shape_error(r, refr, lx)
            }
        })
        .collect();
    let cpu: Vec<f64> = results.iter().map(|r| r.cpu_seconds).collect();
    let front = pareto_front(&cpu, &errors);

    let mut t = Table::new();
    let col = |f: &dyn Fn(&crate::accuracy::RunResult) -> f64| -> Vec<f64> {
        results.iter().map(f).collect()
    };
    t.add_column(
        "setting",
        results
            .iter()
            .map(|r| r.setting.label())
            .collect::<Vec<_>>(),
    )?;
    t.add_column("nx", col(&|r| r.setting.nx as f64))?;
    t.add_column("ny", col(&|r| r.setting.ny as f64))?;
    t.add_column("N", col(&|r| r.n_points as f64))?;
    t.add_column("dt", col(&|r| r.setting.dt))?;
    t.add_column(
        "scheme",
        results
            .iter()
            .map(|r| r.setting.scheme.clone())
            .collect::<Vec<_>>(),
    )?;
    t.add_column(
        "advection",
        results
            .iter()
            .map(|r| r.setting.advection)
            .collect::<Vec<_>>(),
    )?;
    t.add_column(
        "status",
        results.iter().map(|r| r.status.clone()).collect::<Vec<_>>(),
    )?;
    t.add_column("cpu_seconds", cpu.clone())?;
    t.add_column("steps", col(&|r| r.steps as f64))?;
    t.add_column("shape_error", errors.clone())?;
    t.add_column("max_length_error", col(&|r| r.max_length_error))?;
    t.add_column("gmres_iterations_mean", col(&|r| r.mean_gmres_iterations))?;
    t.add_column(
        "pareto",
        (0..results.len())
            .map(|i| front.contains(&i))
            .collect::<Vec<_>>(),
    )?;
    t.add_column(
        "reference",
        (0..results.len()).map(|i| i == 0).collect::<Vec<_>>(),
    )?;
    write_parquet(&t, &args.out.join("accuracy.parquet"))?;

    // Chart: one series per scheme (+ no-advection) in the scheme's fixed colour, each point
    // labelled with its grid, scheme and dt; the front as a line; the thesis's setting as a
    // black-edged star; the scene's target as a dashed grey line.
    let mut series = Vec::new();
    let kind = |r: &crate::accuracy::RunResult| {
        let mut name = r.setting.scheme.clone();
        if !r.setting.advection {
            name.push_str(", no advection");
        }
        if r.setting.n_factor != 1.0 {
            name.push_str(&format!(", N×{}", r.setting.n_factor));
        }
        name
    };
    let point_label = |r: &crate::accuracy::RunResult| {
        let s = &r.setting;
        let scheme = match s.scheme.as_str() {
            "explicit" => "expl",
            "implicit" => "BE",
            "implicit_cn" => "CN",
            other => other,
        };
        format!("{}×{} {scheme} dt {:.0e}", s.nx, s.ny, s.dt)
    };
    let mut kinds: Vec<String> = results.iter().skip(1).map(kind).collect();
    kinds.sort();
    kinds.dedup();
    for name in &kinds {
        let idx: Vec<usize> = (1..results.len())
            .filter(|&i| &kind(&results[i]) == name)
            .collect();
        let scheme = name.split(',').next().unwrap_or(name);
        let mut s = Series::points(
            name,
            idx.iter().map(|&i| cpu[i]).collect(),
            idx.iter().map(|&i| errors[i]).collect(),
        )
        .with_labels(idx.iter().map(|&i| point_label(&results[i])).collect());
        if let Some(c) = crate::plot::category_color(crate::plot::CategoryKind::Scheme, scheme) {
            s = s.with_color((c.0, c.1, c.2));
        }
        series.push(s);
    }
    let mut fr = front.clone();
    fr.sort_by(|&a, &b| cpu[a].total_cmp(&cpu[b]));
    series.push(
        Series::line(
            "Pareto front",
            fr.iter().map(|&i| cpu[i]).collect(),
            fr.iter().map(|&i| errors[i]).collect(),
        )
        .with_color((0, 0, 0)),
    );
    let ti = results.iter().position(|r| r.setting == thesis);
    if let Some(i) = ti {
        series.push(
            Series::points(
                &format!("thesis setting ({})", thesis.label()),
                vec![cpu[i]],
                vec![errors[i]],
            )
            .with_color((255, 255, 255))
            .with_marker(crate::plot::Marker::Star, 9),
        );
    }
    series.push(
        Series::line(
            &format!("target of {}: {}", args.scene, target),
            vec![
                cpu.iter()
                    .copied()
                    .filter(|c| *c > 0.0)
                    .fold(f64::INFINITY, f64::min),
                cpu.iter().copied().fold(0.0, f64::max),
            ],
            vec![target, target],
        )
        .with_color((120, 120, 120)),
    );
    let png = args.out.join("accuracy.png");
    line_plot(
        &png,
        &format!(
            "{} — shape error vs CPU time (reference {})",
            args.scene,
            reference.label()
        ),
        "CPU time (s)",
        "shape error / L (dimensionless)",
        &series,
        true,
        true,
    )?;

    // Report.
    let mut md = String::new();
    md.push_str(&format!(
        "# Accuracy against cost: {}\n\nReference: {} to t = {} ({:.1} CPU s). Shape error = \
         largest distance between matching arc-length points over {} samples, over L.\n\n\
         | setting | N | status | CPU s | shape error | max ε | GMRES its | Pareto |\n\
         |---|---|---|---|---|---|---|---|\n",
        args.scene,
        reference.label(),
        args.t_end,
        refr.cpu_seconds,
        args.samples
    ));
    let mut order: Vec<usize> = (1..results.len()).collect();
    order.sort_by(|&a, &b| cpu[a].total_cmp(&cpu[b]));
    for &i in &order {
        let r = &results[i];
        md.push_str(&format!(
            "| {} | {} | {} | {:.2} | {:.2e} | {:.2e} | {:.1} | {} |\n",
            r.setting.label(),
            r.n_points,
            r.status.split(':').next().unwrap_or(""),
            cpu[i],
            errors[i],
            r.max_length_error,
            r.mean_gmres_iterations,
            if front.contains(&i) { "●" } else { "" }
        ));
    }
    let cheapest = |bound: f64| {
        order
            .iter()
            .copied()
            .filter(|&i| errors[i].is_finite() && errors[i] <= bound)
            .min_by(|&a, &b| cpu[a].total_cmp(&cpu[b]))
    };
    md.push('\n');
    match cheapest(target) {
        Some(i) => md.push_str(&format!(
            "Cheapest setting meeting the target {}: **{}**, error {:.2e}, {:.2} CPU s.\n",
            target,
            results[i].setting.label(),
            errors[i],
            cpu[i]
        )),
        None => md.push_str(&format!("No setting met the target {}.\n", target)),
    }
    if let Some(ti) = ti {
        let r = &results[ti];
        if r.ok() {
            md.push_str(&format!(
                "Thesis setting {}: error {:.2e}, {:.2} CPU s.\n",
                r.setting.label(),
                errors[ti],
                cpu[ti]
            ));
            if let Some(i) = cheapest(errors[ti] * args.match_factor) {
                md.push_str(&format!(
                    "Time to the thesis's accuracy (error ≤ {}× the thesis setting's): {} in \
                     {:.2} CPU s, **{:.1}×** faster.\n",
                    args.match_factor,
                    results[i].setting.label(),
                    cpu[i],
                    cpu[ti] / cpu[i]
                ));
            }
        } else {
            md.push_str(&format!(
                "Thesis setting {}: {} — it has no accuracy to match.\n",
                r.setting.label(),
                r.status
            ));
        }
    }
    crate::output::atomic_write_bytes(&args.out.join("accuracy.md"), md.as_bytes())
        .with_context(|| format!("writing {}", args.out.join("accuracy.md").display()))?;
    print!("{md}");
    println!(
        "→ {} and {}",
        args.out.join("accuracy.parquet").display(),
        png.display()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_parse_and_bad_ones_name_the_fault() {
        let s = parse_setting("256x64:1e-4:implicit").unwrap();
        assert_eq!((s.nx, s.ny, s.dt, s.advection), (256, 64, 1e-4, true));
        assert!(
            !parse_setting("256x64:1e-4:implicit:noadv")
                .unwrap()
                .advection
        );
        let e = parse_setting("256x64:1e-4:magic").unwrap_err();
        assert!(format!("{e:#}").contains("magic"), "{e:#}");
        let e = parse_setting("256:1e-4:implicit").unwrap_err();
        assert!(format!("{e:#}").contains("NXxNY"), "{e:#}");
        assert_eq!(
            parse_setting("512x128:1e-3:implicit:n0.5")
                .unwrap()
                .n_factor,
            0.5
        );
        assert!(parse_setting("512x128:1e-3:implicit:bogus").is_err());
    }
}
