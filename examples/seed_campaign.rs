//! Seed a campaign folder from a merged summary table (one row per finished case), so that
//! `ibsweep run SWEEP --out DIR` finds those cases done instead of recomputing them. Only
//! valid when the table's case ids are those of the current result version (`run` would
//! otherwise just run every case). Used for results/surrogates/refine/ at result_version 2.
//!
//! cargo run --example seed_campaign -- results/campaigns/orbit_classes_256.parquet runs/oc

use ibsweep::output::{frame, read_parquet, write_parquet};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [table, out] = args.as_slice() else {
        anyhow::bail!("usage: seed_campaign SUMMARY.parquet CAMPAIGN_DIR");
    };
    let t = read_parquet(std::path::Path::new(table))?;
    let ids = frame::text_values(&t, "case_id")?;
    for (i, id) in ids.iter().enumerate() {
        let dir = std::path::Path::new(out).join("cases").join(id);
        std::fs::create_dir_all(&dir)?;
        write_parquet(&t.slice(i as i64, 1), &dir.join("summary.parquet"))?;
    }
    println!("{} cases seeded into {out}", ids.len());
    Ok(())
}
