//! `ibsweep scenes NAME` reads whole: every parameter of every scene has a description, the
//! text output wraps it without a line left on a word that needs the next one (or a cut
//! comment: "… so that the physical"), and `--format json` carries the same descriptions.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn stdout(args: &[&str]) -> String {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// Words a description line must not end on (it would stop mid-phrase).
const DANGLING: &[&str] = &[
    "a", "an", "and", "as", "at", "by", "for", "from", "in", "into", "is", "its", "of", "on", "or",
    "so", "than", "that", "the", "their", "to", "with", "which", "where", "when", "=",
];

#[test]
fn every_scene_parameter_has_a_description_and_no_line_stops_mid_phrase() {
    let all: serde_json::Value =
        serde_json::from_str(&stdout(&["scenes", "--format", "json"])).unwrap();
    let scenes = all["scenes"].as_array().unwrap();
    assert!(scenes.len() >= 7);
    for s in scenes {
        let name = s["name"].as_str().unwrap();
        let one: serde_json::Value =
            serde_json::from_str(&stdout(&["scenes", name, "--format", "json"])).unwrap();
        assert_eq!(
            &one, s,
            "{name}: the one-scene JSON differs from the list's"
        );
        let params = s["parameters"].as_array().unwrap();
        let text = stdout(&["scenes", name]);
        // the text lists the parameters from its "parameters" line on, one or more lines each
        let lines: Vec<&str> = text
            .lines()
            .skip_while(|l| !l.contains("parameters (override"))
            .skip(1)
            .collect();
        for p in params {
            let key = p["name"].as_str().unwrap();
            let doc = p["description"].as_str().unwrap();
            assert!(!doc.trim().is_empty(), "{name}: {key} has no description");
            // a unit or a range: a number, a unit word, or the values it takes
            let says_what = doc.chars().any(|c| c.is_ascii_digit())
                || [
                    "unit",
                    "degree",
                    "radian",
                    "fraction",
                    "count",
                    "points",
                    "dimensionless",
                    " or ",
                ]
                .iter()
                .any(|w| doc.contains(w));
            assert!(says_what, "{name}: {key}: no unit or range in {doc:?}");
            let last = doc.split_whitespace().last().unwrap().to_lowercase();
            assert!(
                !DANGLING.contains(&last.as_str()),
                "{name}: {key}'s description stops mid-phrase: {doc:?}"
            );
            assert!(
                lines
                    .iter()
                    .any(|l| l.trim_start().starts_with(&format!("{key} "))),
                "{name}: {key} not listed"
            );
        }
        for l in &lines {
            assert!(
                l.chars().count() <= 100 || !l.trim().contains(' '),
                "{name}: {l:?}"
            );
            let last = l.split_whitespace().last().unwrap_or("").to_lowercase();
            assert!(
                !DANGLING.contains(&last.as_str()),
                "{name}: a line ends mid-phrase: {l:?}"
            );
        }
        // every word of every description is printed: the text is the descriptions wrapped
        let printed: String = lines.join(" ");
        let printed: Vec<&str> = printed.split_whitespace().collect();
        let printed = printed.join(" ");
        for p in params {
            let doc: Vec<&str> = p["description"]
                .as_str()
                .unwrap()
                .split_whitespace()
                .collect();
            assert!(
                printed.contains(&doc.join(" ")),
                "{name}: the description of {} is not printed whole",
                p["name"]
            );
        }
    }
}

/// The body's width is a stated parameter (issue 33 item 7): the list gives each filament
/// scene's hydrodynamic radius and aspect ratio, from its kernel and length. The free filament
/// is the Gaussian of σ = 1/128 (a = 1.4986σ) at L = 0.1: L/a = 8.54; `wavy_channel` has no L.
#[test]
fn the_scene_list_states_each_default_bodys_aspect_ratio() {
    let all: serde_json::Value =
        serde_json::from_str(&stdout(&["scenes", "--format", "json"])).unwrap();
    let body = |name: &str| {
        let s = all["scenes"].as_array().unwrap().iter();
        s.clone().find(|s| s["name"] == name).unwrap()["body"].clone()
    };
    let free = body("free_filament_shear");
    let expected = 0.1 / (1.4986 / 128.0);
    let got = free["L_over_a"].as_f64().unwrap();
    assert!(
        (got / expected - 1.0).abs() < 1e-3,
        "L/a {got}, expected {expected}"
    );
    assert!(body("wavy_channel").is_null());
    // the 4-point tethered filament: a ≈ 1.043h at its default h
    let tethered = body("tethered_filament");
    let a = tethered["hydrodynamic_radius"].as_f64().unwrap();
    let h = 1.0 / 64.0;
    assert!((a / (1.043 * h) - 1.0).abs() < 1e-3, "a {a}");
    let text = stdout(&["scenes"]);
    assert!(text.contains("so L/a = 8.5 at L = 0.1"), "{text}");
}
