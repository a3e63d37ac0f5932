//! `ibsweep export`: the merged summary of a finished or partial campaign as Parquet or CSV,
//! or with `--timeseries` every finished case's time series stacked into one long table
//! (keyed by `case_id`).

use crate::campaign::store;
use anyhow::bail;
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
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (ids, table) = if args.timeseries {
        store::campaign_timeseries(&args.dir)?
    } else {
        store::campaign_table(&args.dir)?
    };
    if table.num_rows() == 0 {
        bail!(
            "{}: no finished case yet, nothing to export",
            args.dir.display()
        );
    }
    match args.out.extension().and_then(|e| e.to_str()) {
        Some("parquet") => crate::output::write_parquet(&table, &args.out)?,
        Some("csv") => crate::output::write_csv(&table, &args.out)?,
        _ => bail!(
            "--out {}: use a .parquet or .csv file name",
            args.out.display()
        ),
    }
    if args.timeseries {
        eprintln!(
            "{} rows of {} cases → {}",
            table.num_rows(),
            ids.len(),
            args.out.display()
        );
    } else {
        eprintln!(
            "{} of {} cases → {}",
            table.num_rows(),
            ids.len(),
            args.out.display()
        );
    }
    if !args.timeseries
        && let Some(v) = crate::campaign::audit::verdict(&table)
    {
        eprintln!("{v}");
    }
    Ok(ExitCode::SUCCESS)
}
