//! Tests of frames on disk (Parquet, CSV, atomic replacement), of summary rows and of the
//! diagonal concat with its rule for untyped nulls.

use std::fs;
use std::path::PathBuf;

use polars::prelude::{Column, DataFrame, DataType};

use super::frame::{self, column_names, concat, is_null, schema, value};
use super::*;

/// A fresh directory for one test under the system temp dir, removed when dropped.
struct TestDir(PathBuf);

impl std::ops::Deref for TestDir {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn test_dir(name: &str) -> TestDir {
    let dir = std::env::temp_dir().join(format!("ibsweep-output-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    TestDir(dir)
}

fn sample() -> DataFrame {
    DataFrame::new_infer_height(vec![
        Column::new("x".into(), [0.5, f64::NAN, -1.25e-300, f64::INFINITY]),
        Column::new("n".into(), [Some(1i64), None, Some(-7), Some(i64::MAX)]),
        Column::new(
            "label".into(),
            [Some("plain"), Some("with, comma"), None, Some("say \"hi\"")],
        ),
        Column::new("ok".into(), [Some(true), Some(false), Some(false), None]),
        Column::new("count".into(), [3i64, 4, 5, 6]),
    ])
    .unwrap()
}

fn with_multi(mut t: DataFrame, multi: [&str; 4]) -> DataFrame {
    t.with_column(Column::new("multi".into(), multi)).unwrap();
    t
}

/// Same schema and values, with NaN == NaN (a NaN and a null of a float column both read
/// as `F64(NaN)`).
fn assert_same(a: &DataFrame, b: &DataFrame) {
    assert_eq!(schema(a), schema(b));
    assert_eq!(a.height(), b.height());
    for name in column_names(a) {
        for i in 0..a.height() {
            let (va, vb) = (value(a, &name, i).unwrap(), value(b, &name, i).unwrap());
            match (&va, &vb) {
                (Value::F64(x), Value::F64(y)) if x.is_nan() && y.is_nan() => {}
                _ => assert_eq!(va, vb, "column {name} row {i}"),
            }
        }
    }
}

fn types(t: &DataFrame) -> Vec<(String, Option<ColumnType>)> {
    schema(t)
}

#[test]
fn parquet_round_trip_all_types_with_nan_and_nulls() {
    let dir = test_dir("roundtrip");
    let path = dir.join("t.parquet");
    let t = sample();
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_same(&t, &back);
    assert_eq!(back.height(), 4);
    let want = [
        ("x", ColumnType::F64),
        ("n", ColumnType::I64),
        ("label", ColumnType::Str),
        ("ok", ColumnType::Bool),
        ("count", ColumnType::I64),
    ];
    let want: Vec<_> = want
        .iter()
        .map(|(n, t)| (n.to_string(), Some(*t)))
        .collect();
    assert_eq!(types(&back), want);
    assert!(is_null(&back, "n", 1).unwrap());
    assert!(is_null(&back, "label", 2).unwrap());
    assert!(!is_null(&back, "label", 1).unwrap());
    assert!(is_null(&back, "ok", 3).unwrap());
    // the NaN is a real null in the file
    assert_eq!(back.column("x").unwrap().null_count(), 1);
    assert_eq!(
        value(&back, "label", 3).unwrap(),
        Value::Str("say \"hi\"".into())
    );
    assert_eq!(frame::f64_values(&back, "x").unwrap()[2], -1.25e-300);
    assert_eq!(frame::i64_values(&back, "n").unwrap()[3], Some(i64::MAX));
    // No temporary file is left behind.
    let names: Vec<_> = fs::read_dir(&*dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn parquet_empty_and_zero_row_tables() {
    let dir = test_dir("empty");
    let path = dir.join("zero.parquet");
    let t = DataFrame::new_infer_height(vec![
        Column::new("a".into(), Vec::<f64>::new()),
        Column::new("s".into(), Vec::<String>::new()),
    ])
    .unwrap();
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_eq!(back.height(), 0);
    assert_eq!(types(&back), types(&t));
}

#[test]
fn parquet_large_table_row_count() {
    let dir = test_dir("large");
    let path = dir.join("big.parquet");
    let n = 200_000;
    let v: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
    let t = polars::df!("i" => (0..n as i64).collect::<Vec<_>>(), "v" => &v).unwrap();
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_eq!(back.height(), n);
    assert_eq!(
        frame::i64_values(&back, "i").unwrap()[n - 1],
        Some(n as i64 - 1)
    );
    assert_eq!(frame::f64_values(&back, "v").unwrap(), v);
}

#[test]
fn from_rows_forms_union_in_first_seen_order() {
    let rows = vec![
        Row::new()
            .with("case", "a")
            .with("re", 10.0)
            .with("steps", 5i64),
        Row::new()
            .with("case", "b")
            .with("stable", true)
            .with("re", 20.0),
        Row::new()
            .with("note", Value::Null)
            .with("case", "c")
            .with("steps", 7i64),
        Row::new().with("note", "late string"),
    ];
    let t = from_rows(&rows).unwrap();
    assert_eq!(
        column_names(&t),
        vec!["case", "re", "steps", "stable", "note"]
    );
    assert_eq!(t.height(), 4);
    let re = frame::f64_values(&t, "re").unwrap();
    assert_eq!(&re[..2], &[10.0, 20.0]);
    assert!(re[2].is_nan() && re[3].is_nan());
    assert_eq!(value(&t, "steps", 0).unwrap(), Value::I64(5));
    assert_eq!(value(&t, "steps", 1).unwrap(), Value::Null);
    assert_eq!(value(&t, "stable", 1).unwrap(), Value::Bool(true));
    assert_eq!(value(&t, "stable", 0).unwrap(), Value::Null);
    // A column starting with nulls takes the type of its first value.
    assert_eq!(t.column("note").unwrap().dtype(), &DataType::String);
    assert_eq!(value(&t, "note", 2).unwrap(), Value::Null);
    assert_eq!(
        value(&t, "note", 3).unwrap(),
        Value::Str("late string".into())
    );
    assert_eq!(value(&t, "case", 3).unwrap(), Value::Null);

    // And it survives Parquet.
    let dir = test_dir("rows");
    let path = dir.join("rows.parquet");
    write_parquet(&t, &path).unwrap();
    assert_same(&t, &read_parquet(&path).unwrap());
}

#[test]
fn from_rows_mixes_ints_into_floats_and_refuses_type_clash() {
    let rows = vec![Row::new().with("v", 1i64), Row::new().with("v", 2.5)];
    let t = from_rows(&rows).unwrap();
    assert_eq!(t.column("v").unwrap().dtype(), &DataType::Float64);
    assert_eq!(frame::f64_values(&t, "v").unwrap(), &[1.0, 2.5]);

    let rows = vec![Row::new().with("v", 1.0), Row::new().with("v", "text")];
    let err = from_rows(&rows).unwrap_err().to_string();
    assert!(err.contains("`v`"), "{err}");

    let all_null = from_rows(&[Row::new().with("m", Value::Null)]).unwrap();
    assert_eq!(all_null.column("m").unwrap().dtype(), &DataType::Float64);
    assert_eq!(from_rows(&[]).unwrap().width(), 0);
}

#[test]
fn column_access_names_the_column() {
    let t = sample();
    let err = frame::f64_values(&t, "zz").unwrap_err().to_string();
    assert!(err.contains("zz") && err.contains("x, n, label"), "{err}");
    let err = frame::i64_values(&t, "x").unwrap_err().to_string();
    assert!(err.contains("`x`") && err.contains("f64"), "{err}");
    let err = frame::bool_values(&t, "n").unwrap_err().to_string();
    assert!(err.contains("`n`"), "{err}");
    assert!(value(&t, "x", 4).is_err(), "row out of range");
}

#[test]
fn concat_unions_columns_and_fills_typed_nulls() {
    let a = polars::df!("t" => [0.0, 1.0], "k" => [1i64, 2]).unwrap();
    let b = polars::df!("t" => [2.0], "name" => ["z"], "k" => [3.5]).unwrap();
    let c = concat(&[a, b]).unwrap();
    assert_eq!(column_names(&c), vec!["t", "k", "name"]);
    assert_eq!(c.height(), 3);
    // an integer column meeting a float one is f64; a column one frame lacks is a
    // string column with a real null there
    assert_eq!(c.column("k").unwrap().dtype(), &DataType::Float64);
    assert_eq!(c.column("name").unwrap().dtype(), &DataType::String);
    assert_eq!(c.column("name").unwrap().null_count(), 2);
    assert_eq!(frame::f64_values(&c, "k").unwrap(), vec![1.0, 2.0, 3.5]);
    assert_eq!(value(&c, "name", 0).unwrap(), Value::Null);
    assert_eq!(value(&c, "name", 2).unwrap(), Value::Str("z".into()));

    let s = polars::df!("t" => ["oops"]).unwrap();
    let err = concat(&[c, s]).unwrap_err().to_string();
    assert!(err.contains("`t`"), "{err}");
    assert_eq!(concat(&[]).unwrap().height(), 0);
}

/// Minimal RFC 4180 parser for checking our CSV output.
fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
        } else {
            match c {
                '"' => quoted = true,
                ',' => row.push(std::mem::take(&mut field)),
                '\n' => {
                    row.push(std::mem::take(&mut field));
                    rows.push(std::mem::take(&mut row));
                }
                _ => field.push(c),
            }
        }
    }
    rows
}

#[test]
fn csv_quotes_strings_and_writes_nan_as_empty() {
    let dir = test_dir("csv");
    let path = dir.join("t.csv");
    let t = with_multi(sample(), ["line\nbreak", " pad ", "a", "b"]);
    write_csv(&t, &path).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "x,n,label,ok,count,multi");
    assert!(text.contains(",\"with, comma\","), "{text}");
    assert!(text.contains("\"say \"\"hi\"\"\""), "{text}");
    let rows = parse_csv(&text);
    assert_eq!(rows.len(), 5);
    assert_eq!(
        rows[1],
        vec!["0.5", "1", "plain", "true", "3", "line\nbreak"]
    );
    // NaN and nulls are empty fields
    assert_eq!(rows[2], vec!["", "", "with, comma", "false", "4", " pad "]);
    assert_eq!(&rows[3][1..], &["-7", "", "false", "5", "a"]);
    let parsed: f64 = rows[3][0].parse().unwrap();
    assert_eq!(
        parsed, -1.25e-300,
        "the shortest text that reads back exactly"
    );
    assert_eq!(
        &rows[4][1..],
        &["9223372036854775807", "say \"hi\"", "", "6", "b"]
    );
    assert!(
        rows[4][0].parse::<f64>().unwrap().is_infinite(),
        "{}",
        rows[4][0]
    );
}

#[test]
fn stale_temp_file_does_not_corrupt_existing_file() {
    let dir = test_dir("stale");
    let path = dir.join("t.parquet");
    let a = sample();
    write_parquet(&a, &path).unwrap();

    // A writer that died mid-write leaves a partial temporary file behind (ours or another
    // process's); the existing file is untouched and still reads.
    let stale = temp_path(&path);
    fs::write(&stale, b"PAR1 half a file").unwrap();
    let other = dir.join("t.parquet.tmp-999999999");
    fs::write(&other, b"garbage").unwrap();
    assert_same(&a, &read_parquet(&path).unwrap());

    // The next write replaces the file and reuses (so removes) our stale temp file.
    let b = from_rows(&[Row::new().with("only", 1i64)]).unwrap();
    write_parquet(&b, &path).unwrap();
    assert_same(&b, &read_parquet(&path).unwrap());
    assert!(!stale.exists());
    assert!(other.exists());
}

#[test]
fn failed_write_keeps_old_file_and_removes_temp() {
    let dir = test_dir("failed");
    let path = dir.join("t.csv");
    let t = sample();
    write_csv(&t, &path).unwrap();
    let before = fs::read(&path).unwrap();
    let res = atomic_write(&path, |out| {
        use std::io::Write;
        out.write_all(b"partial").unwrap();
        Err(OutputError::Column {
            column: "x".into(),
            message: "simulated failure".into(),
        })
    });
    assert!(res.is_err());
    assert_eq!(fs::read(&path).unwrap(), before);
    assert!(!temp_path(&path).exists());
}

#[test]
fn errors_name_the_path() {
    let dir = test_dir("errors");
    let missing = dir.join("nope.parquet");
    let err = read_parquet(&missing).unwrap_err().to_string();
    assert!(err.contains("nope.parquet"), "{err}");
    let junk = dir.join("junk.parquet");
    fs::write(&junk, b"not parquet at all").unwrap();
    let err = read_parquet(&junk).unwrap_err().to_string();
    assert!(err.contains("junk.parquet"), "{err}");
}

#[test]
fn writes_create_parent_directories() {
    let dir = test_dir("parents");
    let path = dir.join("a/b/t.parquet");
    write_parquet(&sample(), &path).unwrap();
    assert_eq!(read_parquet(&path).unwrap().height(), 4);
}

#[test]
fn f64_values_converts_ints_and_bools() {
    let t = sample();
    let n = frame::f64_values(&t, "n").unwrap();
    assert_eq!(n[0], 1.0);
    assert!(n[1].is_nan());
    let ok = frame::f64_values(&t, "ok").unwrap();
    assert_eq!(&ok[..3], &[1.0, 0.0, 0.0]);
    assert!(ok[3].is_nan());
    assert!(frame::f64_values(&t, "label").is_err());
    assert_eq!(value(&t, "count", 0).unwrap(), Value::I64(3));
}

#[test]
fn typed_nulls_keep_the_column_type_and_are_nulls_in_the_file() {
    let dir = test_dir("typed_nulls");
    // `Option::None` of a string is a null string: the column is Str however many rows
    let t = from_rows(&[
        Row::new()
            .with("failure", Option::<String>::None)
            .with("x", f64::NAN)
            .with("n", Option::<i64>::None),
        Row::new()
            .with("failure", Option::<&str>::None)
            .with("x", 1.5)
            .with("n", Value::I64(2).to_null()),
    ])
    .unwrap();
    assert_eq!(t.column("failure").unwrap().dtype(), &DataType::String);
    assert_eq!(t.column("n").unwrap().dtype(), &DataType::Int64);
    let path = dir.join("t.parquet");
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_eq!(types(&back), types(&t));
    assert_eq!(value(&back, "failure", 1).unwrap(), Value::Null);
    // a NaN is written as a null (what pandas, polars and DuckDB skip), and reads back missing
    assert_eq!(back.column("x").unwrap().null_count(), 1);
    assert_eq!(back.column("x").unwrap().f64().unwrap().get(1), Some(1.5));
    assert!(is_null(&back, "x", 0).unwrap());
    assert_eq!(value(&back, "x", 1).unwrap(), Value::F64(1.5));
    // an all-null typed column meets an all-null one without a type: the typed one wins
    let untyped = DataFrame::new(
        1,
        vec![Column::full_null("failure".into(), 1, &DataType::Null)],
    )
    .unwrap();
    for pair in [[untyped.clone(), t.clone()], [t, untyped]] {
        let both = concat(&pair).unwrap();
        let failure = both.column("failure").unwrap();
        assert_eq!(failure.dtype(), &DataType::String);
        assert_eq!(failure.null_count(), 3);
    }
}

#[test]
fn all_missing_columns_take_the_type_they_meet() {
    // A summary written before nulls were typed has `failure` None everywhere as an
    // all-null f64 column; concatenating with one that has failure messages gives a Str
    // column with nulls.
    let dir = test_dir("all_missing");
    let ok = from_rows(&[Row::new().with("id", "a").with("failure", Value::Null)]).unwrap();
    let path = dir.join("ok.parquet");
    write_parquet(&ok, &path).unwrap();
    let ok = read_parquet(&path).unwrap();
    assert_eq!(ok.column("failure").unwrap().dtype(), &DataType::Float64);
    let bad = from_rows(&[Row::new().with("id", "b").with("failure", "CFL 1.3 > 1")]).unwrap();
    let all = concat(&[ok.clone(), bad.clone()]).unwrap();
    assert_eq!(all.column("failure").unwrap().dtype(), &DataType::String);
    assert_eq!(value(&all, "failure", 0).unwrap(), Value::Null);
    assert_eq!(
        value(&all, "failure", 1).unwrap(),
        Value::Str("CFL 1.3 > 1".into())
    );
    let other_way = concat(&[bad, ok.clone()]).unwrap();
    assert_eq!(
        other_way.column("failure").unwrap().dtype(),
        &DataType::String
    );
    assert_eq!(value(&other_way, "failure", 1).unwrap(), Value::Null);
    // an old all-null f64 column meets a typed null of another type: the typed null wins
    let typed = from_rows(&[Row::new().with("failure", Option::<i64>::None)]).unwrap();
    for pair in [[ok.clone(), typed.clone()], [typed, ok]] {
        let both = concat(&pair).unwrap();
        assert_eq!(both.column("failure").unwrap().dtype(), &DataType::Int64);
    }

    // Rows: an all-missing column adopts the first typed value's type.
    let t = from_rows(&[
        Row::new().with("steps", f64::NAN),
        Row::new().with("steps", 12i64),
    ])
    .unwrap();
    assert_eq!(t.column("steps").unwrap().dtype(), &DataType::Int64);
    assert_eq!(value(&t, "steps", 0).unwrap(), Value::Null);
    assert_eq!(value(&t, "steps", 1).unwrap(), Value::I64(12));
}

#[test]
fn csv_reads_back_what_it_wrote() {
    let dir = test_dir("csv-read");
    let path = dir.join("t.csv");
    let t = with_multi(sample(), ["line\nbreak", " pad ", "", "b"]);
    write_csv(&t, &path).unwrap();
    let back = read_table(&path).unwrap();
    assert_eq!(types(&back), types(&t));
    for name in column_names(&t) {
        for i in 0..t.height() {
            let (a, b) = (
                value(&t, &name, i).unwrap(),
                value(&back, &name, i).unwrap(),
            );
            let same = match (&a, &b) {
                (Value::F64(x), Value::F64(y)) => x == y || (x.is_nan() && y.is_nan()),
                _ => a == b,
            };
            assert!(same, "{name}[{i}]: wrote {a:?}, read {b:?}");
        }
    }
    fs::write(&path, "a,b\n1,2\n3,4,5\n").unwrap();
    let e = read_csv(&path).unwrap_err().to_string();
    assert!(e.contains("t.csv"), "{e}");
}
