//! CSV writing (RFC 4180 quoting): a header line of column names, then one line per row;
//! NaN and nulls are empty fields, an empty string is `""`.

use std::io::Write;
use std::path::Path;

use super::atomic::atomic_write;
use super::{Column, OutputError, Result, Table};

/// Write `table` as CSV to `path`, atomically.
pub fn write_csv(table: &Table, path: &Path) -> Result<()> {
    let tmp = super::atomic::temp_path(path);
    atomic_write(path, |out| {
        let io = |e| OutputError::io(&tmp, e);
        let header: Vec<String> = table.column_names().iter().map(|n| quote(n)).collect();
        writeln!(out, "{}", header.join(",")).map_err(io)?;
        let mut line = String::new();
        for i in 0..table.num_rows() {
            line.clear();
            for (k, e) in table.entries.iter().enumerate() {
                if k > 0 {
                    line.push(',');
                }
                if e.is_null(i) {
                    continue;
                }
                match &e.data {
                    Column::F64(v) => line.push_str(&format_f64(v[i])),
                    Column::I64(v) => line.push_str(&v[i].to_string()),
                    Column::Str(v) if v[i].is_empty() => line.push_str("\"\""),
                    Column::Str(v) => line.push_str(&quote(&v[i])),
                    Column::Bool(v) => line.push_str(if v[i] { "true" } else { "false" }),
                }
            }
            line.push('\n');
            out.write_all(line.as_bytes()).map_err(io)?;
        }
        Ok(())
    })
}

/// Shortest decimal that reads back to the same f64 (exponent form for very large or small
/// magnitudes); infinities as `inf` / `-inf`.
fn format_f64(x: f64) -> String {
    format!("{x:?}")
}

/// Quote a field if it holds a comma, quote, line break or surrounding space.
fn quote(s: &str) -> String {
    let needs = s.contains([',', '"', '\n', '\r'])
        || s.starts_with(' ')
        || s.ends_with(' ')
        || s.starts_with('\t');
    if needs {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
