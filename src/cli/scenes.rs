//! `ibsweep scenes`: list the scenes, or show one scene's parameters with their defaults and
//! descriptions — wrapped whole in text (never cut, no line ending on a word that needs the
//! next one), or as JSON for scripts.

use crate::scene::{SceneDef, scene, scene_names};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Show the parameters of this scene only.
    pub name: Option<String>,
    /// Output format: text, or json (every scene's parameters, defaults and descriptions).
    #[arg(long, default_value = "text", value_parser = ["text", "json"])]
    pub format: String,
}

/// Columns of the text output; a description wraps within them.
const WIDTH: usize = 100;

pub fn run(args: Args) -> anyhow::Result<std::process::ExitCode> {
    let names: Vec<String> = match &args.name {
        Some(n) => vec![n.clone()],
        None => scene_names().into_iter().map(String::from).collect(),
    };
    if args.format == "json" {
        let scenes = names
            .iter()
            .map(|n| Ok(scene_json(&scene(n)?)))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let v = match args.name {
            Some(_) => scenes.into_iter().next().unwrap_or_default(),
            None => serde_json::json!({ "scenes": scenes }),
        };
        print(&serde_json::to_string_pretty(&v)?)?;
        return Ok(std::process::ExitCode::SUCCESS);
    }
    let mut out = String::new();
    for n in names {
        let s = scene(&n)?;
        out.push_str(&format!("{}  ({})\n", s.name, s.thesis));
        push_wrapped(&mut out, "  ", "  ", &s.summary);
        if let Some(width) = body_width(&s) {
            push_wrapped(&mut out, "  body: ", "    ", &width);
        }
        if args.name.is_some() {
            out.push_str("  parameters (override with --set key=value):\n");
            for (k, v) in s.defaults.iter() {
                let doc = s.docs.get(k).map(String::as_str).unwrap_or("");
                let head = format!("    {k:<18} = {:<14} ", v.to_string());
                let indent = " ".repeat(head.chars().count().min(40));
                push_wrapped(&mut out, &head, &indent, doc);
            }
        } else {
            let keys: Vec<&str> = s
                .defaults
                .keys()
                .map(String::as_str)
                .filter(|k| !crate::scene::registry::is_common(k))
                .collect();
            push_wrapped(&mut out, "  scene parameters: ", "    ", &keys.join(", "));
        }
        out.push('\n');
    }
    if args.name.is_none() {
        let common = crate::scene::registry::common_keys().join(", ");
        push_wrapped(&mut out, "every scene also has: ", "    ", &common);
        out.push_str("`ibsweep scenes <name>` shows defaults and descriptions.\n");
    }
    print(out.trim_end_matches('\n'))?;
    Ok(std::process::ExitCode::SUCCESS)
}

/// The default body's length `L`, hydrodynamic radius `a` and the kernel it comes from, for
/// scenes whose body has a length on a delta kernel: the width is a stated model parameter
/// (issue 33), so the list says it. `None` for scenes without `L` (the walls of `wavy_channel`).
fn body_radius(s: &SceneDef) -> Option<(f64, f64, crate::ib::Kernel, f64)> {
    let length = s.defaults.f64("L").ok()?;
    let kernel = s.defaults.kernel_spec().ok()?.kernel().ok()?;
    let h = s.defaults.grid().ok()?.spacing().ok()?;
    Some((length, kernel.hydrodynamic_radius(h), kernel, h))
}

/// [`body_radius`] in words.
fn body_width(s: &SceneDef) -> Option<String> {
    let (length, a, kernel, h) = body_radius(s)?;
    let what = match kernel {
        crate::ib::Kernel::Gaussian { sigma } => {
            format!("the Gaussian of σ = 1/{:.0} (a = 1.4986σ)", 1.0 / sigma)
        }
        _ => format!("the 4-point kernel at h = 1/{:.0} (a ≈ 1.04h)", 1.0 / h),
    };
    let thick = s.defaults.f64("thickness").unwrap_or(0.0);
    let ribbon = if thick > 0.0 {
        format!("; thickness = {thick} adds a ribbon of that full width")
    } else {
        String::new()
    };
    Some(format!(
        "a = {a:.4} from {what}, so L/a = {:.1} at L = {length}{ribbon}; the width is a \
         stated parameter (docs/error_budget.md)",
        length / a
    ))
}

/// Write `text` and a newline to stdout: an error (a closed pipe, a full disk), not a panic.
fn print(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    writeln!(o, "{text}")
        .and_then(|()| o.flush())
        .map_err(|e| anyhow::anyhow!("writing to stdout: {e}"))
}

/// One scene for scripts: what `scenes NAME` shows, one object per parameter.
fn scene_json(s: &SceneDef) -> serde_json::Value {
    let params: Vec<serde_json::Value> = s
        .defaults
        .iter()
        .map(|(k, v)| {
            serde_json::json!({
                "name": k,
                "default": serde_json::to_value(v).unwrap_or_default(),
                "description": s.docs.get(k).cloned().unwrap_or_default(),
                "common": crate::scene::registry::is_common(k),
            })
        })
        .collect();
    serde_json::json!({
        "name": s.name,
        "thesis": s.thesis,
        "summary": s.summary,
        "parameters": params,
        "body": body_radius(s).map(|(length, a, _, _)| serde_json::json!({
            "L": length,
            "hydrodynamic_radius": a,
            "L_over_a": length / a,
        })),
    })
}

/// `text` after `head`, wrapped to [`WIDTH`] with the lines after the first under `indent`.
fn push_wrapped(out: &mut String, head: &str, indent: &str, text: &str) {
    let width = WIDTH.saturating_sub(indent.chars().count()).max(30);
    let first = WIDTH.saturating_sub(head.chars().count()).max(30);
    let lines = wrap(text, first, width);
    if lines.is_empty() {
        out.push_str(head.trim_end());
        out.push('\n');
    }
    for (i, l) in lines.iter().enumerate() {
        out.push_str(if i == 0 { head } else { indent });
        out.push_str(l);
        out.push('\n');
    }
}

/// Words a line should not end on: each needs the word after it to read.
pub const DANGLING: &[&str] = &[
    "a", "an", "and", "as", "at", "be", "by", "each", "for", "from", "if", "in", "into", "is",
    "its", "not", "of", "on", "or", "per", "so", "than", "that", "the", "their", "this", "to",
    "when", "where", "which", "with", "whose", "—", "–", "=", "≈", "≤", "≥", "<", ">",
];

/// Whether a line ending on `word` leaves its phrase open.
pub fn dangles(word: &str) -> bool {
    let w = word.to_lowercase();
    DANGLING.contains(&w.as_str())
}

/// Greedy word wrap: the first line within `first` columns, the others within `width`. A
/// break never follows a word of [`DANGLING`] (it moves back to the last break that does not),
/// and words are never split (one longer than the line gets a line of its own).
pub fn wrap(text: &str, first: usize, width: usize) -> Vec<String> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut lines = Vec::new();
    let mut start = 0;
    while start < words.len() {
        let limit = if lines.is_empty() { first } else { width };
        // the most words from `start` that fit
        let (mut end, mut len) = (start, 0);
        while end < words.len() {
            let w = words[end].chars().count() + usize::from(end > start);
            if end > start && len + w > limit {
                break;
            }
            len += w;
            end += 1;
        }
        // back off from a dangling last word, but keep at least one word on the line
        let mut cut = end;
        while cut < words.len() && cut > start + 1 && dangles(words[cut - 1]) {
            cut -= 1;
        }
        if cut < words.len() && dangles(words[cut - 1]) {
            cut = end;
        }
        lines.push(words[start..cut].join(" "));
        start = cut;
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_every_word_and_never_ends_a_line_on_a_dangling_word() {
        let text = "stretching coefficient: 4× the thesis's 5000, so that the physical strain \
                    stays below 0.5 % of the length at the coarsest grid of the campaign";
        // the widths `scenes` wraps to (at least 30 columns)
        for width in 30..80 {
            let lines = wrap(text, width, width);
            assert_eq!(lines.join(" "), text, "{width}");
            for (i, l) in lines.iter().enumerate() {
                let last = l.split_whitespace().last().unwrap();
                assert!(
                    i + 1 == lines.len() || !dangles(last),
                    "{width}: {l:?} ends on {last:?}"
                );
                // a line only overflows when it is a single word
                assert!(
                    l.chars().count() <= width || !l.contains(' '),
                    "{width}: {l:?}"
                );
            }
        }
        assert_eq!(wrap("", 10, 10), Vec::<String>::new());
        assert_eq!(
            wrap("averyveryverylongword x", 5, 5),
            ["averyveryverylongword", "x"]
        );
    }
}
