//! `ibsweep verify`: prints one line per check and fails if any check fails.

use crate::verify::{self, Suite};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which checks: `fluid` (solver core) or `all`.
    #[arg(long, default_value = "all", value_parser = ["fluid", "ib", "all"])]
    pub suite: String,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let suite = match args.suite.as_str() {
        "fluid" => Suite::Fluid,
        "ib" => Suite::Ib,
        _ => Suite::All,
    };
    println!(
        "{:4}  {:<34} {:<20} {:<18} detail",
        "", "check", "measured", "tolerance"
    );
    let checks = verify::run(suite, |c| println!("{c}"));
    let failed = checks.iter().filter(|c| !c.pass()).count();
    println!("{} passed, {} failed", checks.len() - failed, failed);
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
