//! `ibsweep export`: the merged summary of a finished or partial campaign as Parquet or CSV.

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
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (ids, table) = store::campaign_table(&args.dir)?;
    match args.out.extension().and_then(|e| e.to_str()) {
        Some("parquet") => crate::output::write_parquet(&table, &args.out)?,
        Some("csv") => crate::output::write_csv(&table, &args.out)?,
        _ => bail!(
            "--out {}: use a .parquet or .csv file name",
            args.out.display()
        ),
    }
    eprintln!(
        "{} of {} cases → {}",
        table.num_rows(),
        ids.len(),
        args.out.display()
    );
    if let Some(v) = crate::campaign::audit::verdict(&table) {
        eprintln!("{v}");
    }
    Ok(ExitCode::SUCCESS)
}
