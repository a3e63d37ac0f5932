//! CSV files (RFC 4180 quoting): writing a header line of column names, then one line per row;
//! NaN and nulls are empty fields, an empty string is `""`. Reading ([`read_csv`]) infers
//! each column's type and is the inverse of writing.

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

/// Read a CSV file as written by [`write_csv`] (or by pandas, polars, R): a header line,
/// RFC 4180 quoting. Each column's type is inferred from its non-empty fields: all
/// integers → I64, all numbers (`inf`, `NaN` included) → F64, all `true`/`false` → Bool,
/// otherwise Str. An empty unquoted field is missing; `""` is an empty string.
pub fn read_csv(path: &Path) -> Result<Table> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io(path, e))?;
    let records = parse_records(&text).map_err(|message| OutputError::FileColumn {
        path: path.to_path_buf(),
        column: String::new(),
        message,
    })?;
    let mut records = records.into_iter();
    let Some(header) = records.next() else {
        return Ok(Table::new());
    };
    let names: Vec<String> = header.into_iter().map(|f| f.text).collect();
    let rows: Vec<Vec<Field>> = records
        .filter(|r| !(r.len() == 1 && r[0].text.is_empty() && !r[0].quoted))
        .collect();
    for (k, r) in rows.iter().enumerate() {
        if r.len() != names.len() {
            return Err(OutputError::FileColumn {
                path: path.to_path_buf(),
                column: String::new(),
                message: format!(
                    "line {} has {} fields, the header has {}",
                    k + 2,
                    r.len(),
                    names.len()
                ),
            });
        }
    }
    let mut table = Table::new();
    for (c, name) in names.iter().enumerate() {
        let fields: Vec<&Field> = rows.iter().map(|r| &r[c]).collect();
        let missing = |f: &Field| f.text.is_empty() && !f.quoted;
        let present = || fields.iter().filter(|f| !missing(f));
        let valid: Vec<bool> = fields.iter().map(|f| !missing(f)).collect();
        let added = if present().all(|f| !f.quoted && f.text.parse::<i64>().is_ok()) {
            let v: Vec<i64> = fields.iter().map(|f| f.text.parse().unwrap_or(0)).collect();
            table.add_nullable_column(name, v, valid)
        } else if present().all(|f| !f.quoted && parse_f64(&f.text).is_some()) {
            let v: Vec<f64> = fields
                .iter()
                .map(|f| parse_f64(&f.text).unwrap_or(f64::NAN))
                .collect();
            table.add_column(name, v)
        } else if present().all(|f| !f.quoted && matches!(f.text.as_str(), "true" | "false")) {
            let v: Vec<bool> = fields.iter().map(|f| f.text == "true").collect();
            table.add_nullable_column(name, v, valid)
        } else {
            let v: Vec<String> = fields.iter().map(|f| f.text.clone()).collect();
            table.add_nullable_column(name, v, valid)
        };
        added.map_err(|e| OutputError::FileColumn {
            path: path.to_path_buf(),
            column: name.clone(),
            message: e.to_string(),
        })?;
    }
    Ok(table)
}

fn parse_f64(s: &str) -> Option<f64> {
    match s {
        "inf" | "Inf" | "+inf" => Some(f64::INFINITY),
        "-inf" | "-Inf" => Some(f64::NEG_INFINITY),
        "NaN" | "nan" | "NA" => Some(f64::NAN),
        _ => s.parse().ok(),
    }
}

struct Field {
    text: String,
    quoted: bool,
}

/// Split CSV text into records of fields (quotes may span lines; `""` inside quotes is
/// a quote). CRLF line ends are accepted.
fn parse_records(text: &str) -> std::result::Result<Vec<Vec<Field>>, String> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut in_quotes = false;
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while let Some(c) = chars.next() {
        if in_quotes {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => in_quotes = false,
                '\n' => {
                    line += 1;
                    field.push(c);
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if field.is_empty() && !quoted => {
                in_quotes = true;
                quoted = true;
            }
            ',' => record.push(Field {
                text: std::mem::take(&mut field),
                quoted: std::mem::take(&mut quoted),
            }),
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                line += 1;
                record.push(Field {
                    text: std::mem::take(&mut field),
                    quoted: std::mem::take(&mut quoted),
                });
                records.push(std::mem::take(&mut record));
            }
            _ => field.push(c),
        }
    }
    if in_quotes {
        return Err(format!("unterminated quoted field (line {line})"));
    }
    if !field.is_empty() || quoted || !record.is_empty() {
        record.push(Field {
            text: field,
            quoted,
        });
        records.push(record);
    }
    Ok(records)
}

/// Read a table by its file name: `.csv` as CSV, anything else as Parquet.
pub fn read_table(path: &Path) -> Result<Table> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("csv") => read_csv(path),
        _ => super::read_parquet(path),
    }
}
