//! `ibsweep export`: the merged summary of a finished or partial campaign as Parquet or CSV,
//! or with `--timeseries` every finished case's time series stacked into one long table
//! (keyed by `case_id`). The tables are polars DataFrames throughout; `--filter` keeps the
//! rows where every condition holds.

use crate::campaign::store;
use crate::output::frame;
use anyhow::{Context, bail};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Campaign folder.
    pub dir: PathBuf,
    /// Output file: .parquet or .csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Export the time series of every finished case, one long table, instead of the summary.
    #[arg(long)]
    pub timeseries: bool,
    /// Keep only rows where COLUMN OP VALUE holds, OP one of = != < <= > >=, e.g.
    /// --filter status=done --filter 'Kb>=0.1' (repeatable; all must hold).
    #[arg(long = "filter", value_name = "COLUMN OP VALUE")]
    pub filters: Vec<String>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let conditions = super::filter::parse_all(&args.filters)?;
    let write = match args.out.extension().and_then(|e| e.to_str()) {
        Some("parquet") => frame::write_parquet,
        Some("csv") => frame::write_csv,
        _ => bail!(
            "--out {}: use a .parquet or .csv file name",
            args.out.display()
        ),
    };
    let (ids, table) = if args.timeseries {
        store::campaign_timeseries(&args.dir)?
    } else {
        crate::campaign::audit::campaign_frame(&args.dir)?
    };
    if table.height() == 0 {
        bail!(
            "{}: no finished case yet, nothing to export",
            args.dir.display()
        );
    }
    let before = table.height();
    let table = super::filter::filter(&table, &conditions)
        .with_context(|| format!("{}: --filter", args.dir.display()))?;
    if table.height() == 0 {
        bail!(
            "{}: no row passes --filter {}",
            args.dir.display(),
            args.filters.join(" --filter ")
        );
    }
    if !conditions.is_empty() {
        crate::note!(
            "--filter {}: kept {} of {before} rows",
            args.filters.join(" --filter "),
            table.height()
        );
    }
    write(&table, &args.out)?;
    if args.timeseries {
        // the cases written, not the manifest's: unfinished ones have no series
        let written: std::collections::BTreeSet<String> = frame::str_values(&table, "case_id")?
            .into_iter()
            .flatten()
            .collect();
        crate::note!(
            "{} rows of {} of {} cases → {}",
            table.height(),
            written.len(),
            ids.len(),
            args.out.display()
        );
    } else {
        crate::note!(
            "{} of {} cases → {}",
            table.height(),
            ids.len(),
            args.out.display()
        );
    }
    if !args.timeseries
        && let Some(v) = crate::campaign::audit::verdict(&table)
    {
        crate::note!("{v}");
    }
    Ok(ExitCode::SUCCESS)
}
