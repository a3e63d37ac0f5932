//! `ibsweep scenes`: list the scenes, or show one scene's parameters with their defaults.

use crate::scene::{scene, scene_names};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Show the parameters of this scene only.
    pub name: Option<String>,
}

pub fn run(args: Args) -> anyhow::Result<std::process::ExitCode> {
    let names: Vec<String> = match &args.name {
        Some(n) => vec![n.clone()],
        None => scene_names().into_iter().map(String::from).collect(),
    };
    for n in names {
        let s = scene(&n)?;
        println!("{}  ({})", s.name, s.thesis);
        println!("  {}", s.summary);
        if args.name.is_some() {
            println!("  parameters (override with --set key=value):");
            for (k, v) in s.defaults.iter() {
                let doc = s.docs.get(k).map(String::as_str).unwrap_or("");
                println!("    {k:<18} = {:<14} {doc}", v.to_string());
            }
        } else {
            let keys: Vec<&str> = s
                .defaults
                .keys()
                .map(String::as_str)
                .filter(|k| !crate::scene::registry::is_common(k))
                .collect();
            println!("  scene parameters: {}", keys.join(", "));
        }
        println!();
    }
    if args.name.is_none() {
        println!(
            "every scene also has: {}",
            crate::scene::registry::common_keys().join(", ")
        );
        println!("`ibsweep scenes <name>` shows defaults and descriptions.");
    }
    Ok(std::process::ExitCode::SUCCESS)
}
