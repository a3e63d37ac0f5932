//! `ibsweep export`: the merged summary of a finished or partial campaign as Parquet or CSV.

use crate::campaign::store;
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
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(args.dir.join("manifest.json")).with_context(|| {
        format!(
            "{} is not a campaign folder (no manifest.json)",
            args.dir.display()
        )
    })?;
    let manifest: serde_json::Value = serde_json::from_str(&text)?;
    let ids: Vec<String> = manifest["cases"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|c| c["case_id"].as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    let table = store::merged_summary(&args.dir, &ids)?;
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
    Ok(ExitCode::SUCCESS)
}
