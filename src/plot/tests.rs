//! Tests of the figures: files exist, have the expected pixel size, are not blank, and
//! degenerate input gives a clear error or is skipped.

use std::f64::consts::PI;
use std::path::PathBuf;

use super::category::render_category_map;
use super::field::render_field_heatmap;
use super::kit::axis::Axis;
use super::kit::canvas::{Image, render};
use super::kit::colormap;
use super::kit::layout::{Frame, Layout, build_chart};
use super::line::render_line_plot;
use super::scatter::{r_squared, render_scatter_parity};
use super::shapes::render_shapes_on_channel;
use super::*;
use plotters::prelude::*;

/// Where the test figures go (kept, and overwritten by the next run, for a look).
fn out_dir() -> PathBuf {
    let dir = std::env::temp_dir().join("ibsweep-plot-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Width and height from the PNG header (IHDR at bytes 16..24).
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

/// The saved file is a PNG of the image's size, a few KB at least, and no temp is left.
fn check_saved(path: &Path, image: &Image) {
    assert_eq!(png_size(path), (image.width, image.height));
    let len = std::fs::metadata(path).unwrap().len();
    assert!(len > 8_000, "{} is only {len} bytes", path.display());
    assert!(!crate::output::temp_path_with_ext(path, "png").exists());
}

fn count_pixels(image: &Image, pred: impl Fn(u8, u8, u8) -> bool) -> usize {
    image
        .rgb
        .chunks(3)
        .filter(|p| pred(p[0], p[1], p[2]))
        .count()
}

fn convergence_series() -> Vec<Series> {
    let cost: Vec<f64> = (0..6).map(|k| 10f64.powi(k) * 3.0).collect();
    let first: Vec<f64> = cost.iter().map(|c| 0.5 / c).collect();
    let second: Vec<f64> = cost.iter().map(|c| 2.0 / (c * c)).collect();
    vec![
        Series::line_points("scheme A (1st order)", cost.clone(), first),
        Series::line_points("scheme B (2nd order)", cost.clone(), second),
        Series::line(
            "reference",
            cost.clone(),
            cost.iter().map(|c| 1.0 / c).collect(),
        ),
    ]
}

#[test]
fn line_plot_writes_png_of_expected_size() {
    let path = out_dir().join("line.png");
    let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.05).collect();
    let mut y2: Vec<f64> = t
        .iter()
        .map(|t| (0.7 * t).cos() * (-0.05 * t).exp())
        .collect();
    y2[100] = f64::NAN; // breaks the line
    let series = vec![
        Series::line(
            "tip displacement",
            t.clone(),
            t.iter().map(|t| (t).sin() * 0.8).collect(),
        ),
        Series::line("damped", t.clone(), y2),
        Series::points(
            "samples",
            t.iter().step_by(20).copied().collect(),
            t.iter().step_by(20).map(|t| 0.1 * t - 1.0).collect(),
        ),
    ];
    let img = render_line_plot(
        &path,
        "Tip displacement over time",
        "time t",
        "y / L",
        &series,
        false,
        false,
    )
    .unwrap();
    line_plot(
        &path,
        "Tip displacement over time",
        "time t",
        "y / L",
        &series,
        false,
        false,
    )
    .unwrap();
    check_saved(&path, &img);
    assert_eq!((img.width, img.height), (1200, 800));
    assert!(img.ink_fraction() > 0.03, "ink {}", img.ink_fraction());
    // The first series colour (Okabe–Ito blue) is present.
    assert!(count_pixels(&img, |r, g, b| (r, g, b) == (0, 114, 178)) > 500);
}

#[test]
fn line_plot_log_axes_skip_non_positive_values() {
    let path = out_dir().join("loglog.png");
    let mut series = convergence_series();
    series[0].ys[2] = 0.0; // cannot be drawn on a log axis: skipped
    series[1].xs[0] = -1.0;
    let img = render_line_plot(
        &path,
        "Error against cost",
        "cost (CPU s)",
        "error",
        &series,
        true,
        true,
    )
    .unwrap();
    line_plot(
        &path,
        "Error against cost",
        "cost (CPU s)",
        "error",
        &series,
        true,
        true,
    )
    .unwrap();
    check_saved(&path, &img);
    assert!(img.ink_fraction() > 0.03);

    let semilog = out_dir().join("semilog.png");
    let s = Series::line("VFF", vec![0.1, 0.2, 0.4, 0.8], vec![1e-3, 5e-3, 2e-2, 0.3]);
    line_plot(
        &semilog,
        "VFF",
        "amplitude",
        "volume flux fraction",
        &[s],
        false,
        true,
    )
    .unwrap();
    assert_eq!(png_size(&semilog), (1200, 800));
}

#[test]
fn line_plot_degenerate_input() {
    let path = out_dir().join("degenerate.png");
    let err = line_plot(&path, "t", "x", "y", &[], false, false).unwrap_err();
    assert!(matches!(err, PlotError::NoData { .. }), "{err}");
    let nan = Series::line("nan", vec![f64::NAN; 3], vec![1.0; 3]);
    let err = line_plot(&path, "t", "x", "y", &[nan], false, false).unwrap_err();
    assert!(err.to_string().contains("degenerate.png"), "{err}");
    let neg = Series::line("neg", vec![1.0, 2.0], vec![-1.0, -2.0]);
    assert!(matches!(
        line_plot(&path, "t", "x", "y", &[neg], false, true),
        Err(PlotError::NoData { .. })
    ));
    let bad = Series::line("short", vec![1.0, 2.0], vec![1.0]);
    let err = line_plot(&path, "t", "x", "y", &[bad], false, false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("short"), "{err}");
    assert!(!path.exists());

    // All-equal values and a single point still make a figure.
    let flat = Series::line("flat", vec![2.0, 2.0, 2.0], vec![5.0, 5.0, 5.0]);
    let one = Series::points("one", vec![0.0], vec![0.0]);
    let img = render_line_plot(
        &path,
        "flat",
        "x",
        "y",
        &[flat, one, Series::line("empty", vec![], vec![])],
        false,
        false,
    )
    .unwrap();
    assert!(img.ink_fraction() > 0.01);
    let flat_log = Series::line("flat", vec![3.0, 3.0], vec![7.0, 7.0]);
    render_line_plot(&path, "flat", "x", "y", &[flat_log], true, true).unwrap();
}

#[test]
fn scatter_parity_writes_square_png_with_r2() {
    let path = out_dir().join("parity.png");
    let targets: Vec<f64> = (0..120)
        .map(|i| (i as f64 * 0.37).sin() * 2.0 + 0.01 * i as f64)
        .collect();
    let preds: Vec<f64> = targets
        .iter()
        .enumerate()
        .map(|(i, t)| t + 0.15 * ((i * 7 % 11) as f64 - 5.0) / 5.0)
        .collect();
    let img =
        render_scatter_parity(&path, "Surrogate: drag coefficient", &targets, &preds).unwrap();
    scatter_parity(&path, "Surrogate: drag coefficient", &targets, &preds).unwrap();
    check_saved(&path, &img);
    assert!(img.ink_fraction() > 0.02);

    let r2 = r_squared(&targets, &preds).unwrap();
    assert!(r2 > 0.9 && r2 < 1.0, "{r2}");
    assert_eq!(r_squared(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), Some(1.0));
    assert_eq!(r_squared(&[1.0, 1.0], &[1.0, 2.0]), None);

    // Constant targets, NaNs, mismatch, nothing.
    let flat = out_dir().join("parity_flat.png");
    scatter_parity(&flat, "flat", &[1.0, 1.0, f64::NAN], &[1.0, 1.1, 2.0]).unwrap();
    assert!(scatter_parity(&flat, "x", &[1.0], &[]).is_err());
    assert!(matches!(
        scatter_parity(&flat, "x", &[], &[]),
        Err(PlotError::NoData { .. })
    ));
}

#[test]
fn category_map_one_marker_per_class() {
    let path = out_dir().join("stability.png");
    let mut points = Vec::new();
    for i in 0..12 {
        for j in 0..8 {
            let re = 10f64.powf(0.25 * i as f64);
            let k = 10f64.powf(-3.0 + 0.5 * j as f64);
            let class = if re * k > 5.0 { "unstable" } else { "stable" };
            points.push((re, k, class.to_string()));
        }
    }
    points.push((f64::NAN, 1.0, "broken".into())); // skipped
    points.push((1.0, 1.0, "tumbling".into()));
    let img = render_category_map(
        &path,
        "Stability map",
        "Reynolds number Re",
        "bending stiffness κ",
        &points,
        true,
        true,
    )
    .unwrap();
    category_map(
        &path,
        "Stability map",
        "Reynolds number Re",
        "bending stiffness κ",
        &points,
        true,
        true,
    )
    .unwrap();
    check_saved(&path, &img);
    // Classes of no known kind take the palette in first-seen order (blue, orange).
    assert!(count_pixels(&img, |r, g, b| (r, g, b) == (0, 114, 178)) > 200);
    assert!(count_pixels(&img, |r, g, b| (r, g, b) == (230, 159, 0)) > 200);

    let lin = out_dir().join("orbits.png");
    let orbits = vec![
        (0.1, 0.2, "periodic".to_string()),
        (0.3, 0.1, "chaotic".to_string()),
        (0.3, 0.1, String::new()),
    ];
    category_map(&lin, "Orbit classes", "a", "b", &orbits, false, false).unwrap();
    assert!(matches!(
        category_map(&lin, "x", "a", "b", &[], false, false),
        Err(PlotError::NoData { .. })
    ));
}

/// A bending filament attached at (0.5, 0.5) at a few times.
fn filament_frames(n: usize) -> Vec<(f64, Vec<Vec<[f64; 2]>>)> {
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.5;
            let amp = 0.25 * (t * 0.8).sin();
            let fil: Vec<[f64; 2]> = (0..=40)
                .map(|i| {
                    let s = i as f64 / 40.0;
                    [0.5 + 0.6 * s, 0.5 + amp * s * s]
                })
                .collect();
            let membrane: Vec<[f64; 2]> = (0..=60)
                .map(|i| {
                    let a = 2.0 * PI * i as f64 / 60.0;
                    [2.5 + 0.2 * t + 0.15 * a.cos(), 0.5 + 0.12 * a.sin()]
                })
                .collect();
            (t, vec![fil, membrane])
        })
        .collect()
}

#[test]
fn shapes_on_channel_equal_aspect_with_legend_or_colorbar() {
    let path = out_dir().join("evolution.png");
    let frames = filament_frames(5);
    let img = render_shapes_on_channel(&path, "Filament and membrane evolution", 4.0, 1.0, &frames)
        .unwrap();
    shapes_on_channel(&path, "Filament and membrane evolution", 4.0, 1.0, &frames).unwrap();
    check_saved(&path, &img);
    assert_eq!(img.width, 1200);
    assert!(
        img.height > 300 && img.height < 700,
        "height {}",
        img.height
    );
    // Early frame colour (dark viridis) and wall grey are present.
    assert!(count_pixels(&img, |r, g, b| (r, g, b) == (215, 215, 215)) > 1000);
    assert!(count_pixels(&img, |r, g, b| r < 90 && g < 40 && b > 60 && b < 110) > 50);

    let many = out_dir().join("evolution_many.png");
    let mut frames = filament_frames(20);
    frames[3].1[0][5] = [f64::NAN, 0.0];
    let img = render_shapes_on_channel(&many, "20 frames", 4.0, 1.0, &frames).unwrap();
    shapes_on_channel(&many, "20 frames", 4.0, 1.0, &frames).unwrap();
    check_saved(&many, &img);

    let tall = out_dir().join("evolution_tall.png");
    let img = render_shapes_on_channel(&tall, "tall", 1.0, 3.0, &filament_frames(2)).unwrap();
    assert!(
        img.height <= 1200 && img.width < 1200,
        "{} × {}",
        img.width,
        img.height
    );

    let empty = out_dir().join("channel_only.png");
    shapes_on_channel(&empty, "empty channel", 2.0, 1.0, &[]).unwrap();
    shapes_on_channel(
        &empty,
        "one frame, no bodies",
        2.0,
        1.0,
        &[(0.0, vec![vec![]])],
    )
    .unwrap();
    assert!(matches!(
        shapes_on_channel(&empty, "bad", 0.0, 1.0, &[]),
        Err(PlotError::Input { .. })
    ));
    assert!(shapes_on_channel(&empty, "bad", f64::NAN, 1.0, &[]).is_err());
}

#[test]
fn field_heatmap_diverging_with_colorbar() {
    let path = out_dir().join("vorticity.png");
    let (nx, ny, lx, ly) = (256, 64, 4.0, 1.0);
    let mut values = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (
                (i as f64 + 0.5) * lx / nx as f64,
                (j as f64 + 0.5) * ly / ny as f64,
            );
            values[j * nx + i] = (2.0 * PI * x / lx * 2.0).sin() * (PI * y / ly).sin() * 3.0
                + 8.0 * (-((x - 1.0).powi(2) + (y - 0.5).powi(2)) / 0.01).exp();
        }
    }
    values[10] = f64::NAN;
    let overlay = vec![filament_frames(2)[1].1[0].clone()];
    let img = render_field_heatmap(
        &path,
        "Vorticity ω at t = 2.0",
        nx,
        ny,
        lx,
        ly,
        &values,
        &overlay,
    )
    .unwrap();
    field_heatmap(
        &path,
        "Vorticity ω at t = 2.0",
        nx,
        ny,
        lx,
        ly,
        &values,
        &overlay,
    )
    .unwrap();
    check_saved(&path, &img);
    assert_eq!(img.width, 1200);
    let reds = count_pixels(&img, |r, g, b| r > 150 && g < 120 && b < 120);
    let blues = count_pixels(&img, |r, _g, b| b > 150 && r < 120);
    assert!(reds > 5000 && blues > 5000, "reds {reds} blues {blues}");

    let bad = out_dir().join("bad_field.png");
    let err = field_heatmap(&bad, "x", 4, 4, 1.0, 1.0, &[0.0; 15], &[])
        .unwrap_err()
        .to_string();
    assert!(err.contains("15 values"), "{err}");
    assert!(field_heatmap(&bad, "x", 0, 4, 1.0, 1.0, &[], &[]).is_err());
    assert!(matches!(
        field_heatmap(&bad, "x", 2, 2, 1.0, 1.0, &[f64::NAN; 4], &[]),
        Err(PlotError::NoData { .. })
    ));
    let zero = out_dir().join("zero_field.png");
    field_heatmap(&zero, "zero", 8, 8, 1.0, 1.0, &[0.0; 64], &[]).unwrap();
    assert_eq!(png_size(&zero).0, png_size(&zero).0.min(1200));
}

#[test]
fn layout_matches_the_chart_plotting_area() {
    let path = out_dir().join("layout.png");
    let y = Axis::new(0.0, 1.0, false, 5);
    let layout = Layout::new(Some("sub"), &y, 120);
    let size = layout.size_for_plot(500, 300);
    let frame = Frame {
        size,
        title: "t",
        subtitle: Some("sub"),
        layout,
        x: Axis::new(0.0, 2.0, false, 5),
        y,
        x_label: "x",
        y_label: "y",
        grid: true,
    };
    render(&path, size, |root| {
        let chart = build_chart(root, &path, &frame)?;
        assert_eq!(chart.plotting_area().dim_in_pixel(), (500, 300));
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        assert_eq!(
            (xr.start, yr.start),
            (
                (layout.left + layout.y_area) as i32,
                (layout.title + layout.top) as i32
            )
        );
        Ok(())
    })
    .unwrap();
}

#[test]
fn field_picture_draws_contour_lines_of_the_node_field() {
    let (nx, ny, lx, ly) = (64, 16, 4.0, 1.0);
    let values = vec![0.0; nx * ny];
    let xs: Vec<f64> = (0..=nx).map(|i| i as f64 * lx / nx as f64).collect();
    let ys: Vec<f64> = (0..=ny).map(|j| j as f64 * ly / ny as f64).collect();
    let psi: Vec<f64> = ys.iter().flat_map(|&y| xs.iter().map(move |_| y)).collect();
    let levels = contour::even_levels(&psi, 15);
    assert_eq!(levels.len(), 15);
    let mut picture = FieldPicture {
        title: "ψ = y",
        nx,
        ny,
        lx,
        ly,
        values: &values,
        label: "ω",
        contours: None,
        levels: &levels,
        overlays: &[],
    };
    let path = out_dir().join("contours.png");
    let plain = field::render_field_picture(&path, &picture).unwrap();
    picture.contours = Some(contour::NodeField {
        xs: &xs,
        ys: &ys,
        values: &psi,
    });
    let lined = field::render_field_picture(&path, &picture).unwrap();
    field_picture(&path, &picture).unwrap();
    check_saved(&path, &lined);
    assert_eq!((plain.width, plain.height), (lined.width, lined.height));
    assert_eq!(lined.width, 1200);
    let dark = |img: &Image| count_pixels(img, |r, g, b| r < 150 && g < 150 && b < 150);
    // 15 horizontal lines across a plot about 1000 pixels wide
    let extra = dark(&lined) - dark(&plain);
    assert!(
        extra > 10_000,
        "contour lines added only {extra} dark pixels"
    );
}

#[test]
fn response_surface_tiles_a_lattice_with_a_colour_bar() {
    let mut points = Vec::new();
    for (i, kb) in [0.01, 0.1, 1.0].iter().enumerate() {
        for (j, k) in [1.0, 2.0, 3.0, 4.0].iter().enumerate() {
            points.push((*kb, *k, (i + j) as f64));
        }
    }
    points.push((0.1, 2.0, f64::NAN)); // repeated (x, y) with a missing z: mean of the rest
    let path = out_dir().join("surface.png");
    let img =
        surface::render_response_surface(&path, "z", "Kb", "K", "z", &points, true, false).unwrap();
    response_surface(&path, "z", "Kb", "K", "z", &points, true, false).unwrap();
    check_saved(&path, &img);
    assert_eq!((img.width, img.height), (1200, 860));
    let (lo, hi) = (colormap::sequential(0.0), colormap::sequential(1.0));
    let at = |c: RGBColor| count_pixels(&img, |r, g, b| (r, g, b) == (c.0, c.1, c.2));
    // the lowest and highest tiles are each about a twelfth of the plot
    assert!(at(lo) > 10_000 && at(hi) > 10_000, "{} {}", at(lo), at(hi));
    // scattered points: discs, no tiles
    let scattered: Vec<(f64, f64, f64)> = (0..7)
        .map(|k| (k as f64 * 1.3, (k * k) as f64 * 0.7, k as f64))
        .collect();
    let img = surface::render_response_surface(&path, "z", "x", "y", "z", &scattered, false, false)
        .unwrap();
    let at = |c: RGBColor| count_pixels(&img, |r, g, b| (r, g, b) == (c.0, c.1, c.2));
    assert!(at(hi) > 100 && at(hi) < 2_000, "{}", at(hi));
    assert!(matches!(
        response_surface(
            &path,
            "z",
            "x",
            "y",
            "z",
            &[(f64::NAN, 1.0, 1.0)],
            false,
            false
        ),
        Err(PlotError::NoData { .. })
    ));
}

#[test]
fn line_plot_panels_stack_vertically() {
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.1).collect();
    let a = Series::line("theta", t.clone(), t.iter().map(|x| x.sin()).collect());
    let b = Series::line("d_ee", t.clone(), t.iter().map(|x| x.cos()).collect());
    let path = out_dir().join("panels.png");
    let panels = vec![
        ("theta".to_string(), vec![a]),
        ("d_ee".to_string(), vec![b]),
    ];
    let img = line::render_line_plot_panels(&path, "series", "t", &panels, false).unwrap();
    line_plot_panels(&path, "series", "t", &panels, false).unwrap();
    check_saved(&path, &img);
    assert_eq!((img.width, img.height), (1200, 1120));
    assert!(line_plot_panels(&path, "series", "t", &[], false).is_err());

    // Tick labels of very different widths: the plot frames still line up.
    let wide = Series::line(
        "big",
        t.clone(),
        t.iter().map(|x| 1.0e6 * (1.0 + x)).collect(),
    );
    let narrow = Series::line("small", t.clone(), t.iter().map(|x| x * 0.5).collect());
    let panels = vec![
        ("big".to_string(), vec![wide]),
        ("small".to_string(), vec![narrow]),
    ];
    let img = line::render_line_plot_panels(&path, "series", "t", &panels, false).unwrap();
    let frame_left = |row: u32| {
        (0..600u32)
            .rev()
            .find(|&x| {
                let k = 3 * (row * img.width + x) as usize;
                img.rgb[k..k + 3] == [0, 0, 0]
            })
            .unwrap()
    };
    assert_eq!(frame_left(300), frame_left(560 + 300));
}

fn pixels_of(image: &Image, c: RGBColor) -> usize {
    count_pixels(image, |r, g, b| (r, g, b) == (c.0, c.1, c.2))
}

#[test]
fn category_colours_are_equal_across_figures_that_share_a_category() {
    use super::kit::colormap::{CategoryKind, category_color};
    let path = out_dir().join("classes.png");
    let points = |classes: &[&str]| -> Vec<(f64, f64, String)> {
        (0..30)
            .map(|i| {
                let c = classes[i % classes.len()];
                (1.0 + i as f64, (i % 3) as f64, c.to_string())
            })
            .collect()
    };
    // "C" is second of two in one map and third of three in the other: a colour by
    // position would differ.
    let a = render_category_map(
        &path,
        "a",
        "VFF",
        "L",
        &points(&["rigid", "C"]),
        true,
        false,
    )
    .unwrap();
    let b = render_category_map(
        &path,
        "b",
        "VFF",
        "L",
        &points(&["complex", "S", "C"]),
        true,
        false,
    )
    .unwrap();
    let colour = |name| category_color(CategoryKind::OrbitClass, name).unwrap();
    assert!(pixels_of(&a, colour("C")) > 200 && pixels_of(&b, colour("C")) > 200);
    assert!(pixels_of(&a, colour("rigid")) > 200);
    assert_eq!(pixels_of(&b, colour("rigid")), 0, "no rigid point in b");
    assert_eq!(pixels_of(&a, colour("complex")), 0, "no complex point in a");
    assert!(pixels_of(&b, colour("complex")) > 200);
}

#[test]
fn evolution_zooms_to_the_bodies_and_colours_each_body() {
    use super::evolution::{render_evolution, zoom_window};
    use super::kit::colormap::body_color;
    // Two short filaments near the middle of a 4 × 1 channel, seven frames.
    let frames: Vec<(f64, Vec<Vec<[f64; 2]>>)> = (0..7)
        .map(|k| {
            let t = k as f64 * 4.0 / 6.0;
            let a = 0.4 * t;
            let fil = |cx: f64| -> Vec<[f64; 2]> {
                (0..=10)
                    .map(|i| {
                        let s = i as f64 / 10.0 - 0.5;
                        [cx + 0.2 * s * a.cos(), 0.5 + 0.2 * s * a.sin()]
                    })
                    .collect()
            };
            (t, vec![fil(1.8), fil(2.2)])
        })
        .collect();
    let ((x0, x1), (y0, y1)) = zoom_window(4.0, 1.0, &frames);
    assert!(x0 > 1.0 && x1 < 3.0, "x window {x0}..{x1} is not zoomed");
    assert!(
        x0 < 1.7 && x1 > 2.3 && y0 < 0.4 && y1 > 0.6,
        "window cuts the bodies"
    );
    let names = vec!["f1".to_string(), "f2".to_string()];
    let path = out_dir().join("evolution_panels.png");
    let spec = Evolution {
        title: "two_filaments_shear: L = 0.2, Kb = 0.01 · 128×32",
        footer: Some("case 0123456789abcdef"),
        lx: 4.0,
        ly: 1.0,
        body_names: &names,
        frames: &frames,
        deflected: &[],
    };
    let img = render_evolution(&path, &spec).unwrap();
    evolution(&path, &spec).unwrap();
    check_saved(&path, &img);
    // Each body in its own colour, drawn in every panel.
    let (c1, c2) = (body_color(0), body_color(1));
    assert_ne!(c1, c2);
    assert!(pixels_of(&img, c1) > 7 * 40 && pixels_of(&img, c2) > 7 * 40);
    // With a deflected body the figure grows by its deflection panel.
    let deflected = Evolution {
        deflected: &[0],
        ..spec.clone()
    };
    let taller = render_evolution(&path, &deflected).unwrap();
    assert!(taller.height > img.height + 300);
}
