//! `ibsweep report`: a campaign's self-contained HTML page (see [`crate::report`]).

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Campaign folder (made by `ibsweep run`), e.g. runs/quick.
    pub dir: PathBuf,
    /// Output HTML file, e.g. report.html (links to the cases' figures are relative to it).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.out.extension().and_then(|e| e.to_str()) != Some("html") {
        anyhow::bail!("--out {}: use a .html file name", args.out.display());
    }
    let info = crate::report::write_report(&args.dir, &args.out)?;
    crate::say!(
        "report of {} cases, {} figures embedded ({} KB) → {}",
        info.cases,
        info.figures,
        info.bytes / 1024,
        args.out.display()
    )?;
    Ok(ExitCode::SUCCESS)
}
