//! `ibsweep plot`: figures from a campaign's summary table (regime map, response surface),
//! from one case's time series, or x–y profiles from several tables.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::output::frame::{self, read_table};
use crate::plot::tables::{
    ProfileSpec, RegimeSpec, SurfaceSpec, case_series, profile_plot, regime_map, surface,
};
use polars::prelude::{DataFrame, IntoColumn, NamedFrom, PlSmallStr, Series};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub kind: Kind,
}

#[derive(clap::Subcommand, Debug)]
pub enum Kind {
    /// Regime map: a categorical column (colour and marker) over a numeric column, one
    /// row of points per value of --by.
    ///
    /// Example: ibsweep plot regime runs/tf/summary.parquet --x VFF --class f1_orbit_class --by L
    /// --logx -o regime.png
    Regime(RegimeArgs),
    /// Response surface: a numeric column coloured over two others (tiles for a sweep's
    /// lattice of values, discs for scattered points), with a colour bar.
    ///
    /// Example: ibsweep plot surface runs/tf/summary.parquet --x Kb --y K --z
    /// f1_tumbling_half_turns --logx -o surface.png
    Surface(SurfaceArgs),
    /// Time series of one case (CASE_DIR/timeseries.parquet, or a time-series file).
    ///
    /// Example: ibsweep plot series runs/quick/cases/<id> --y theta --y2 d_ee -o series.png
    Series(SeriesArgs),
    /// x–y profile: columns against another column (not t) from one or more tables, one
    /// legend label per file; e.g. velocity profiles u(y) of wavy-channel cases.
    ///
    /// Example: ibsweep plot profile runs/w/cases/<id>/profiles.parquet --x y --y u_crest,u_trough
    /// --label CC -o profile.png
    #[command(alias = "xy")]
    Profile(ProfileArgs),
}

#[derive(clap::Args, Debug)]
pub struct RegimeArgs {
    /// Summary table (Parquet, or CSV if the name ends in .csv).
    pub table: PathBuf,
    /// Numeric column along x, e.g. VFF.
    #[arg(long)]
    pub x: String,
    /// Categorical column, e.g. orbit_class (or f1_orbit_class for two filaments).
    #[arg(long)]
    pub class: String,
    /// Group column: one row of points per value (numeric values at their value on the
    /// y axis), e.g. L. `L_over_a` is derived when the table lacks it: the aspect ratio
    /// L/a with a = 2σ·e^{−γ/2} the hydrodynamic radius of the Gaussian blob of width
    /// `kernel_sigma` (docs/stokeslet.md).
    #[arg(long)]
    pub by: Option<String>,
    /// Log10 x axis.
    #[arg(long)]
    pub logx: bool,
    /// Log10 y axis (with --by).
    #[arg(long)]
    pub logy: bool,
    /// Figure title (default: "<class> over <x> [by <by>]").
    #[arg(long)]
    pub title: Option<String>,
    /// Output PNG.
    #[arg(short, long)]
    pub out: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct SurfaceArgs {
    /// Summary table (Parquet, or CSV if the name ends in .csv).
    pub table: PathBuf,
    /// Column along x, e.g. Kb.
    #[arg(long)]
    pub x: String,
    /// Column along y, e.g. K.
    #[arg(long)]
    pub y: String,
    /// Column shown in colour, e.g. tumbling_half_turns.
    #[arg(long)]
    pub z: String,
    /// Log10 x axis.
    #[arg(long)]
    pub logx: bool,
    /// Log10 y axis.
    #[arg(long)]
    pub logy: bool,
    /// Figure title (default: "<z> over <x> × <y>").
    #[arg(long)]
    pub title: Option<String>,
    /// Output PNG.
    #[arg(short, long)]
    pub out: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct SeriesArgs {
    /// A case folder (with timeseries.parquet), or a time-series file.
    pub case_dir: PathBuf,
    /// Columns to draw against t (comma-separated or repeated). A name without its
    /// `_deg` suffix or filament prefix selects every match: `theta` draws theta_deg, or
    /// f1_theta_deg and f2_theta_deg.
    #[arg(long, value_delimiter = ',', required = true)]
    pub y: Vec<String>,
    /// Columns for a second panel below the first (e.g. of other units).
    #[arg(long, value_delimiter = ',')]
    pub y2: Vec<String>,
    /// Output PNG.
    #[arg(short, long)]
    pub out: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct ProfileArgs {
    /// Tables (Parquet, or CSV if the name ends in .csv), e.g. CASE_DIR/profiles.parquet.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Column along x, e.g. y (for u(y)) or Re.
    #[arg(long)]
    pub x: String,
    /// Columns drawn against it (comma-separated or repeated), e.g. u_crest,u_trough.
    #[arg(long, value_delimiter = ',', required = true)]
    pub y: Vec<String>,
    /// Legend label, one per file in order (default: each file name without its extension,
    /// with its folder if two files share a name).
    #[arg(long)]
    pub label: Vec<String>,
    /// Mark the data points too.
    #[arg(long)]
    pub points: bool,
    /// Figure title (default: "<y> against <x>").
    #[arg(long)]
    pub title: Option<String>,
    /// x axis label (default: the x column).
    #[arg(long)]
    pub xlabel: Option<String>,
    /// y axis label (default: the y columns).
    #[arg(long)]
    pub ylabel: Option<String>,
    /// Output PNG.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Cases that `ibsweep refine` added (the campaign's manifest next to the table says which)
/// get their own class label "<class> (refined)", so the map shows them apart from the grid.
/// The derived group column of `--by` (see [`RegimeArgs::by`]).
const ASPECT: &str = "L_over_a";

/// Adds `L_over_a = L / a`, `a` the Gaussian blob's hydrodynamic radius
/// ([`crate::stokeslet::Blob::hydrodynamic_radius`]), unless the table has it already.
fn with_aspect_ratio(mut table: DataFrame) -> anyhow::Result<DataFrame> {
    if frame::column_names(&table).iter().any(|c| c == ASPECT) {
        return Ok(table);
    }
    let (l, sigma) = (
        frame::f64_values(&table, "L")?,
        frame::f64_values(&table, crate::scene::key::KERNEL_SIGMA)?,
    );
    let ratio: Vec<f64> = l
        .iter()
        .zip(&sigma)
        .map(|(l, &s)| {
            anyhow::ensure!(
                s > 0.0,
                "--by {ASPECT} needs kernel_sigma > 0 (the Gaussian kernel); a row has {s}"
            );
            let a = crate::stokeslet::Blob::from_kernel_sigma(s).hydrodynamic_radius();
            // rounded so that one σ gives one row of the map
            Ok((l / a * 100.0).round() / 100.0)
        })
        .collect::<anyhow::Result<_>>()?;
    table.with_column(Series::new(PlSmallStr::from_str(ASPECT), ratio).into_column())?;
    Ok(table)
}

fn mark_refined(
    mut table: DataFrame,
    path: &std::path::Path,
    class: &str,
) -> anyhow::Result<DataFrame> {
    let campaign = path.parent().unwrap_or(std::path::Path::new("."));
    let manifest = crate::campaign::folder::manifest_path(campaign);
    let Ok(m) = crate::campaign::folder::read_manifest(campaign) else {
        return Ok(table);
    };
    let refined: std::collections::BTreeSet<&str> = m
        .cases
        .iter()
        .filter(|c| c.round.is_some_and(|r| r > 0))
        .map(|c| c.case_id.as_str())
        .collect();
    if !frame::is_text(&table, "case_id") {
        return Ok(table);
    }
    let ids = frame::str_values(&table, "case_id")?;
    if refined.is_empty() || table.column(class).is_err() {
        return Ok(table);
    }
    let marked: Vec<bool> = ids
        .iter()
        .map(|id| id.as_deref().is_some_and(|id| refined.contains(id)))
        .collect();
    let labels = crate::plot::tables::label_column(&table, &path.display().to_string(), class)?;
    let labels: Vec<String> = labels
        .into_iter()
        .zip(&marked)
        .map(|(l, &m)| if m { format!("{l} (refined)") } else { l })
        .collect();
    // the class column now holds text labels, in place
    table.with_column(Series::new(PlSmallStr::from_str(class), labels).into_column())?;
    eprintln!(
        "{} cases added by `ibsweep refine` (per {}) are drawn as \"<class> (refined)\"",
        marked.iter().filter(|&&m| m).count(),
        manifest.display()
    );
    Ok(table)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let out = match args.kind {
        Kind::Regime(a) => {
            let source = a.table.display().to_string();
            let mut table = mark_refined(read_table(&a.table)?, &a.table, &a.class)?;
            if a.by.as_deref() == Some(ASPECT) {
                table = with_aspect_ratio(table)?;
            }
            let spec = RegimeSpec {
                x: a.x,
                class: a.class,
                by: a.by,
                log_x: a.logx,
                log_y: a.logy,
                title: a.title,
            };
            regime_map(&table, &source, &spec, &a.out)?;
            a.out
        }
        Kind::Surface(a) => {
            let source = a.table.display().to_string();
            let table = read_table(&a.table)?;
            let spec = SurfaceSpec {
                x: a.x,
                y: a.y,
                z: a.z,
                log_x: a.logx,
                log_y: a.logy,
                title: a.title,
            };
            surface(&table, &source, &spec, &a.out)?;
            a.out
        }
        Kind::Series(a) => {
            case_series(&a.case_dir, &a.y, &a.y2, &a.out)?;
            a.out
        }
        Kind::Profile(a) => {
            let spec = ProfileSpec {
                x: a.x,
                y: a.y,
                labels: a.label,
                points: a.points,
                title: a.title,
                x_label: a.xlabel,
                y_label: a.ylabel,
            };
            profile_plot(&a.files, &spec, &a.out)?;
            a.out
        }
    };
    println!("figure → {}", out.display());
    Ok(ExitCode::SUCCESS)
}
