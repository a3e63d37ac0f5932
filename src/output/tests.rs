//! Tests of tables, Parquet/CSV files and atomic replacement.

use std::fs;
use std::path::PathBuf;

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

fn sample() -> Table {
    let mut t = Table::new();
    t.add_column("x", vec![0.5, f64::NAN, -1.25e-300, f64::INFINITY])
        .unwrap();
    t.add_nullable_column(
        "n",
        vec![1i64, 0, -7, i64::MAX],
        vec![true, false, true, true],
    )
    .unwrap();
    t.add_nullable_column(
        "label",
        vec!["plain", "with, comma", "", "say \"hi\""],
        vec![true, true, false, true],
    )
    .unwrap();
    t.add_nullable_column(
        "ok",
        vec![true, false, false, true],
        vec![true, true, true, false],
    )
    .unwrap();
    t.add_column("count", vec![3i64, 4, 5, 6]).unwrap();
    t
}

/// Equality with NaN == NaN for F64 columns.
fn assert_same(a: &Table, b: &Table) {
    assert_eq!(a.schema(), b.schema());
    assert_eq!(a.num_rows(), b.num_rows());
    for (name, _) in a.schema() {
        for i in 0..a.num_rows() {
            let (va, vb) = (a.value(&name, i).unwrap(), b.value(&name, i).unwrap());
            match (&va, &vb) {
                (Value::F64(x), Value::F64(y)) if x.is_nan() && y.is_nan() => {}
                _ => assert_eq!(va, vb, "column {name} row {i}"),
            }
        }
    }
}

#[test]
fn parquet_round_trip_all_types_with_nan_and_nulls() {
    let dir = test_dir("roundtrip");
    let path = dir.join("t.parquet");
    let t = sample();
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_same(&t, &back);
    assert_eq!(back.num_rows(), 4);
    assert_eq!(
        back.schema(),
        vec![
            ("x".to_string(), ColumnType::F64),
            ("n".to_string(), ColumnType::I64),
            ("label".to_string(), ColumnType::Str),
            ("ok".to_string(), ColumnType::Bool),
            ("count".to_string(), ColumnType::I64),
        ]
    );
    assert!(back.is_null("n", 1).unwrap());
    assert!(back.is_null("label", 2).unwrap());
    assert!(!back.is_null("label", 1).unwrap());
    assert!(back.is_null("ok", 3).unwrap());
    assert!(back.is_null("x", 1).unwrap());
    assert_eq!(back.get_str("label").unwrap()[3], "say \"hi\"");
    assert_eq!(back.get_f64("x").unwrap()[2], -1.25e-300);
    assert_eq!(back.get_i64("n").unwrap()[3], i64::MAX);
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
    let mut t = Table::new();
    t.add_column("a", Vec::<f64>::new()).unwrap();
    t.add_column("s", Vec::<String>::new()).unwrap();
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_eq!(back.num_rows(), 0);
    assert_eq!(back.schema(), t.schema());
}

#[test]
fn parquet_large_table_row_count() {
    let dir = test_dir("large");
    let path = dir.join("big.parquet");
    let n = 200_000;
    let mut t = Table::new();
    t.add_column("i", (0..n as i64).collect::<Vec<_>>())
        .unwrap();
    t.add_column("v", (0..n).map(|i| (i as f64).sin()).collect::<Vec<_>>())
        .unwrap();
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_eq!(back.num_rows(), n);
    assert_eq!(back.get_i64("i").unwrap()[n - 1], n as i64 - 1);
    assert_eq!(back.get_f64("v").unwrap(), t.get_f64("v").unwrap());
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
    let t = Table::from_rows(&rows).unwrap();
    assert_eq!(
        t.column_names(),
        vec!["case", "re", "steps", "stable", "note"]
    );
    assert_eq!(t.num_rows(), 4);
    let re = t.get_f64("re").unwrap();
    assert_eq!(&re[..2], &[10.0, 20.0]);
    assert!(re[2].is_nan() && re[3].is_nan());
    assert_eq!(t.value("steps", 0).unwrap(), Value::I64(5));
    assert_eq!(t.value("steps", 1).unwrap(), Value::Null);
    assert_eq!(t.value("stable", 1).unwrap(), Value::Bool(true));
    assert_eq!(t.value("stable", 0).unwrap(), Value::Null);
    // A column starting with nulls takes the type of its first value.
    assert_eq!(t.column("note").unwrap().column_type(), ColumnType::Str);
    assert_eq!(t.value("note", 2).unwrap(), Value::Null);
    assert_eq!(
        t.value("note", 3).unwrap(),
        Value::Str("late string".into())
    );
    assert_eq!(t.value("case", 3).unwrap(), Value::Null);

    // And it survives Parquet.
    let dir = test_dir("rows");
    let path = dir.join("rows.parquet");
    write_parquet(&t, &path).unwrap();
    assert_same(&t, &read_parquet(&path).unwrap());
}

#[test]
fn from_rows_mixes_ints_into_floats_and_refuses_type_clash() {
    let rows = vec![Row::new().with("v", 1i64), Row::new().with("v", 2.5)];
    let t = Table::from_rows(&rows).unwrap();
    assert_eq!(t.get_f64("v").unwrap(), &[1.0, 2.5]);

    let rows = vec![Row::new().with("v", 1.0), Row::new().with("v", "text")];
    let err = Table::from_rows(&rows).unwrap_err().to_string();
    assert!(err.contains("`v`"), "{err}");

    let all_null = Table::from_rows(&[Row::new().with("m", Value::Null)]).unwrap();
    assert_eq!(all_null.column("m").unwrap().column_type(), ColumnType::F64);
}

#[test]
fn push_row_failure_leaves_table_unchanged() {
    let mut t = Table::from_rows(&[Row::new().with("a", 1.0).with("b", "x")]).unwrap();
    let before = t.clone();
    assert!(
        t.push_row(&Row::new().with("a", 2.0).with("b", true))
            .is_err()
    );
    assert_eq!(t, before);
}

#[test]
fn add_column_checks_length_and_duplicates() {
    let mut t = Table::new();
    t.add_column("a", vec![1.0, 2.0]).unwrap();
    let err = t.add_column("b", vec![1i64]).unwrap_err().to_string();
    assert!(err.contains("`b`") && err.contains("1 rows"), "{err}");
    let err = t.add_column("a", vec![1.0, 2.0]).unwrap_err().to_string();
    assert!(err.contains("duplicate"), "{err}");
    let err = t.get_f64("zz").unwrap_err().to_string();
    assert!(err.contains("zz") && err.contains("a"), "{err}");
    let err = t.get_i64("a").unwrap_err().to_string();
    assert!(err.contains("`a`") && err.contains("f64"), "{err}");
}

#[test]
fn concat_aligned_unions_columns_and_fills_typed_nulls() {
    use polars::prelude::DataType;
    let a = Table::new()
        .with_column("t", vec![0.0, 1.0])
        .unwrap()
        .with_column("k", vec![1i64, 2])
        .unwrap()
        .to_frame()
        .unwrap();
    let b = Table::new()
        .with_column("t", vec![2.0])
        .unwrap()
        .with_column("name", vec!["z"])
        .unwrap()
        .with_column("k", vec![3.5])
        .unwrap()
        .to_frame()
        .unwrap();
    let c = frame::concat_aligned(&[a, b]).unwrap();
    assert_eq!(frame::column_names(&c), vec!["t", "k", "name"]);
    assert_eq!(c.height(), 3);
    // an integer column meeting a float one is f64; a column one frame lacks is a
    // string column with a real null there
    assert_eq!(c.column("k").unwrap().dtype(), &DataType::Float64);
    assert_eq!(c.column("name").unwrap().dtype(), &DataType::String);
    assert_eq!(c.column("name").unwrap().null_count(), 2);
    assert_eq!(frame::f64_values(&c, "k").unwrap(), vec![1.0, 2.0, 3.5]);
    let back = Table::from_frame(&c).unwrap();
    assert_eq!(back.value("name", 0).unwrap(), Value::Null);
    assert_eq!(back.value("name", 2).unwrap(), Value::Str("z".into()));

    let s = Table::new()
        .with_column("t", vec!["oops"])
        .unwrap()
        .to_frame()
        .unwrap();
    let err = frame::concat_aligned(&[c, s]).unwrap_err().to_string();
    assert!(err.contains("`t`"), "{err}");
}

#[test]
fn filter_conditions_compare_by_column_type() {
    let t = Table::from_rows(&[
        Row::new()
            .with("id", "a")
            .with("Kb", 0.1)
            .with("n", 3i64)
            .with("ok", true),
        Row::new()
            .with("id", "b")
            .with("Kb", 1.0)
            .with("n", 5i64)
            .with("ok", false),
        Row::new()
            .with("id", "c")
            .with("Kb", Option::<f64>::None)
            .with("n", 7i64)
            .with("ok", true),
    ])
    .unwrap()
    .to_frame()
    .unwrap();
    let ids = |conds: &[&str]| -> Vec<String> {
        let c: Vec<_> = conds
            .iter()
            .map(|s| frame::Condition::parse(s).unwrap())
            .collect();
        let df = frame::filter(&t, &c).unwrap();
        frame::str_values(&df, "id")
            .unwrap()
            .into_iter()
            .flatten()
            .collect()
    };
    assert_eq!(ids(&["Kb>=0.1"]), vec!["a", "b"], "a null Kb never passes");
    assert_eq!(ids(&["Kb<1"]), vec!["a"]);
    assert_eq!(ids(&["n!=5", "ok=true"]), vec!["a", "c"]);
    assert_eq!(ids(&["id=b"]), vec!["b"]);
    assert_eq!(ids(&["n > 4", "n <= 7"]), vec!["b", "c"]);
    assert_eq!(ids(&["n=3.0"]), vec!["a"], "integers compare numerically");
    let parse = frame::Condition::parse;
    assert_eq!(parse("a<=1").unwrap().op, frame::CompareOp::Le);
    assert!(parse("no operator").unwrap_err().contains("COLUMN=VALUE"));
    let bad = |c: &str| {
        frame::filter(&t, &[parse(c).unwrap()])
            .unwrap_err()
            .to_string()
    };
    assert!(bad("Kb=soft").contains("`Kb`"), "{}", bad("Kb=soft"));
    assert!(bad("ok<true").contains("`ok`"));
    let missing = bad("nope=1");
    assert!(
        missing.contains("`nope`") && missing.contains("id, Kb, n, ok"),
        "{missing}"
    );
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
    let mut t = sample();
    t.add_column("multi", vec!["line\nbreak", " pad ", "a", "b"])
        .unwrap();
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
    let b = Table::from_rows(&[Row::new().with("only", 1i64)]).unwrap();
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
    assert_eq!(read_parquet(&path).unwrap().num_rows(), 4);
}

#[test]
fn to_f64_vec_converts_ints_and_bools() {
    let t = sample();
    let n = t.to_f64_vec("n").unwrap();
    assert_eq!(n[0], 1.0);
    assert!(n[1].is_nan());
    let ok = t.to_f64_vec("ok").unwrap();
    assert_eq!(&ok[..3], &[1.0, 0.0, 0.0]);
    assert!(ok[3].is_nan());
    assert!(t.to_f64_vec("label").is_err());
    assert_eq!(t.row(0).unwrap().get("count"), Some(&Value::I64(3)));
}

#[test]
fn typed_nulls_keep_the_column_type_and_are_nulls_in_the_file() {
    let dir = test_dir("typed_nulls");
    // `Option::None` of a string is a null string: the column is Str however many rows
    let t = Table::from_rows(&[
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
    assert_eq!(t.column("failure").unwrap().column_type(), ColumnType::Str);
    assert_eq!(t.column("n").unwrap().column_type(), ColumnType::I64);
    let path = dir.join("t.parquet");
    write_parquet(&t, &path).unwrap();
    let back = read_parquet(&path).unwrap();
    assert_eq!(back.schema(), t.schema());
    assert_eq!(back.value("failure", 1).unwrap(), Value::Null);
    // a NaN is written as a null (what pandas, polars and DuckDB skip), and reads back missing
    let df = frame::read_parquet_frame(&path).unwrap();
    assert_eq!(df.column("x").unwrap().null_count(), 1);
    assert_eq!(df.column("x").unwrap().f64().unwrap().get(1), Some(1.5));
    assert_eq!(
        df.column("failure").unwrap().dtype(),
        &polars::prelude::DataType::String
    );
    assert!(back.is_null("x", 0).unwrap());
    assert_eq!(back.value("x", 1).unwrap(), Value::F64(1.5));
    // an all-null typed column meets an all-null one without a type: the typed one wins
    let untyped = polars::prelude::DataFrame::new(
        1,
        vec![polars::prelude::Column::full_null(
            "failure".into(),
            1,
            &polars::prelude::DataType::Null,
        )],
    )
    .unwrap();
    let typed = t.to_frame().unwrap();
    for pair in [[untyped.clone(), typed.clone()], [typed, untyped]] {
        let both = frame::concat_aligned(&pair).unwrap();
        let failure = both.column("failure").unwrap();
        assert_eq!(failure.dtype(), &polars::prelude::DataType::String);
        assert_eq!(failure.null_count(), 3);
    }
}

#[test]
fn all_missing_columns_take_the_type_they_meet() {
    // A summary written before nulls were typed has `failure` None everywhere as an
    // all-null f64 column; concatenating with one that has failure messages gives a Str
    // column with nulls.
    let dir = test_dir("all_missing");
    let ok = Table::from_rows(&[Row::new().with("id", "a").with("failure", Value::Null)]).unwrap();
    let path = dir.join("ok.parquet");
    write_parquet(&ok, &path).unwrap();
    let ok = frame::read_parquet_frame(&path).unwrap();
    assert_eq!(
        ok.column("failure").unwrap().dtype(),
        &polars::prelude::DataType::Float64
    );
    let bad = Table::from_rows(&[Row::new().with("id", "b").with("failure", "CFL 1.3 > 1")])
        .unwrap()
        .to_frame()
        .unwrap();
    let all =
        Table::from_frame(&frame::concat_aligned(&[ok.clone(), bad.clone()]).unwrap()).unwrap();
    assert_eq!(
        all.column("failure").unwrap().column_type(),
        ColumnType::Str
    );
    assert_eq!(all.value("failure", 0).unwrap(), Value::Null);
    assert_eq!(
        all.value("failure", 1).unwrap(),
        Value::Str("CFL 1.3 > 1".into())
    );
    let other_way = Table::from_frame(&frame::concat_aligned(&[bad, ok]).unwrap()).unwrap();
    assert_eq!(other_way.value("failure", 1).unwrap(), Value::Null);

    // Pushing rows: an all-missing column adopts the first typed value's type.
    let mut t = Table::from_rows(&[Row::new().with("steps", f64::NAN)]).unwrap();
    t.push_row(&Row::new().with("steps", 12i64)).unwrap();
    assert_eq!(t.column("steps").unwrap().column_type(), ColumnType::I64);
    assert_eq!(t.value("steps", 0).unwrap(), Value::Null);
    assert_eq!(t.value("steps", 1).unwrap(), Value::I64(12));
}

#[test]
fn csv_reads_back_what_it_wrote() {
    let dir = test_dir("csv-read");
    let path = dir.join("t.csv");
    let mut t = sample();
    t.add_column("multi", vec!["line\nbreak", " pad ", "", "b"])
        .unwrap();
    write_csv(&t, &path).unwrap();
    let back = read_table(&path).unwrap();
    assert_eq!(back.schema(), t.schema());
    for name in t.column_names() {
        for i in 0..t.num_rows() {
            let (a, b) = (t.value(name, i).unwrap(), back.value(name, i).unwrap());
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
