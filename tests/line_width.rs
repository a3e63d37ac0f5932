//! No line of the crate's Rust sources (src/, tests/, examples/, build.rs) is wider than
//! 100 columns, counted in characters: rustfmt keeps code there, but not string literals,
//! comments or the macros it cannot format, so this is the check that covers them.

use std::path::{Path, PathBuf};

const MAX_COLUMNS: usize = 100;

/// The `.rs` files under `dir`, recursively, sorted.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
}

/// `file:line: N columns` for every line of `text` wider than [`MAX_COLUMNS`].
fn wide_lines(name: &str, text: &str) -> Vec<String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.chars().count() > MAX_COLUMNS)
        .map(|(i, l)| format!("{name}:{}: {} columns", i + 1, l.chars().count()))
        .collect()
}

#[test]
fn no_source_line_is_wider_than_100_columns() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("build.rs")];
    for dir in ["src", "tests", "examples"] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 50, "found only {} files", files.len());
    let wide: Vec<String> = files
        .iter()
        .flat_map(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let name = f.strip_prefix(root).unwrap().display().to_string();
            wide_lines(&name, &text)
        })
        .collect();
    assert!(
        wide.is_empty(),
        "{} lines wider than {MAX_COLUMNS} columns:\n{}",
        wide.len(),
        wide.join("\n")
    );
}

/// The count is of characters, not bytes: 100 of `é` (200 bytes) pass, 101 do not.
#[test]
fn columns_are_characters() {
    let fits = "é".repeat(MAX_COLUMNS);
    let wide = format!("ok\n{fits}é\n");
    assert!(wide_lines("a.rs", &fits).is_empty());
    assert_eq!(wide_lines("a.rs", &wide), ["a.rs:2: 101 columns"]);
}
