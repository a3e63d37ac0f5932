//! polars DataFrames on disk and the few rules ibsweep adds to them: every Parquet and CSV
//! file is written and read here ([`write_parquet`], [`read_table`], ...); [`from_rows`]
//! turns summary [`Row`]s into a frame; [`concat`] stacks frames whose columns differ
//! (polars' diagonal concat, after giving each column one type, so that an old file's
//! all-null column without a type takes the type the other frames give it); and typed
//! column access for the readers ([`f64_values`], [`str_values`], [`value`]).
//!
//! On disk every column is nullable and of one of four types (f64, i64, string, bool);
//! missing values are real nulls, a NaN included. The Parquet footer's `ARROW:schema` entry
//! is written here (with `polars-parquet`'s encoder) rather than by polars: polars' own names
//! string columns `string_view`, which pyarrow then reports, where the files have always held
//! `string`.

use std::fs::File;
use std::path::Path;

use polars::prelude::*;

use super::atomic::{atomic_write, temp_path};
use super::{ColumnType, OutputError, Result, Row, Value};

fn polars_error(path: &Path, e: PolarsError) -> OutputError {
    OutputError::Parquet {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn column_error(column: &str, e: impl std::fmt::Display) -> OutputError {
    OutputError::Column {
        column: column.to_string(),
        message: e.to_string(),
    }
}

/// Read a Parquet file into a DataFrame.
pub fn read_parquet(path: &Path) -> Result<DataFrame> {
    let file = File::open(path).map_err(|e| OutputError::io(path, e))?;
    ParquetReader::new(file)
        .read_parallel(ParallelStrategy::None)
        .finish()
        .map_err(|e| polars_error(path, e))
}

/// Write `df` to `path` as Parquet (SNAPPY), atomically. Columns of types other than
/// f64, i64, string and bool (e.g. f32 or i32 from a foreign file) are cast to those first.
pub fn write_parquet(df: &DataFrame, path: &Path) -> Result<()> {
    let mut df = to_file_types(df).map_err(|e| with_path(e, path))?;
    let tmp = temp_path(path);
    atomic_write(path, |out| {
        let mut out = IoRecorder::new(out);
        let written = ParquetWriter::new(&mut out)
            .with_compression(ParquetCompression::Snappy)
            .set_parallel(false)
            .with_key_value_metadata(Some(KeyValueMetadata::Static(vec![arrow_schema(&df)])))
            .finish(&mut df);
        out.result(&tmp, written)
    })
}

/// A writer that keeps the first I/O error it passes on: polars' Parquet writer reports a
/// failed write as "Invalid thrift: transport error", losing the reason (a full disk must
/// say "No space left on device", naming the file).
struct IoRecorder<'a, W: std::io::Write> {
    inner: &'a mut W,
    error: Option<std::io::Error>,
}

impl<'a, W: std::io::Write> IoRecorder<'a, W> {
    fn new(inner: &'a mut W) -> Self {
        IoRecorder { inner, error: None }
    }

    fn keep<T>(&mut self, r: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &r
            && self.error.is_none()
        {
            self.error = Some(match e.raw_os_error() {
                Some(code) => std::io::Error::from_raw_os_error(code),
                None => std::io::Error::new(e.kind(), e.to_string()),
            });
        }
        r
    }

    /// The writer's outcome: the recorded I/O error (naming `tmp`) before polars' own.
    fn result<T>(self, tmp: &Path, written: PolarsResult<T>) -> Result<()> {
        match (written, self.error) {
            (_, Some(e)) => Err(OutputError::io(tmp, e)),
            (Err(e), None) => Err(polars_error(tmp, e)),
            (Ok(_), None) => Ok(()),
        }
    }
}

impl<W: std::io::Write> std::io::Write for IoRecorder<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.inner.write(buf);
        self.keep(r)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.inner.flush();
        self.keep(r)
    }
}

/// The `ARROW:schema` footer entry for a frame of table types: every field nullable,
/// strings as plain `string` (arrow `Utf8`), as pyarrow and the files before polars have them.
fn arrow_schema(df: &DataFrame) -> polars_parquet::write::KeyValue {
    let schema: ArrowSchema = df
        .columns()
        .iter()
        .map(|c| {
            let dtype = match c.dtype() {
                DataType::Float64 => ArrowDataType::Float64,
                DataType::Int64 => ArrowDataType::Int64,
                DataType::Boolean => ArrowDataType::Boolean,
                _ => ArrowDataType::Utf8,
            };
            let field = ArrowField::new(c.name().clone(), dtype, true);
            (c.name().clone(), field)
        })
        .collect();
    polars_parquet::arrow::write::schema_to_metadata_key(&schema)
}

/// Write `df` as CSV (header line, RFC 4180 quoting, nulls as empty fields), atomically.
pub fn write_csv(df: &DataFrame, path: &Path) -> Result<()> {
    let mut df = to_file_types(df).map_err(|e| with_path(e, path))?;
    let tmp = temp_path(path);
    atomic_write(path, |out| {
        let mut out = IoRecorder::new(out);
        let written = CsvWriter::new(&mut out)
            .include_header(true)
            .finish(&mut df);
        out.result(&tmp, written)
    })
}

/// Read a CSV file (a header line; each column's type inferred from all its rows; empty
/// fields are nulls).
pub fn read_csv(path: &Path) -> Result<DataFrame> {
    CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(None)
        .with_raise_if_empty(false)
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(|e| polars_error(path, e))
}

/// Read a table file by its name: `.csv` as CSV, anything else as Parquet.
pub fn read_table(path: &Path) -> Result<DataFrame> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("csv") => read_csv(path),
        _ => read_parquet(path),
    }
}

fn with_path(e: OutputError, path: &Path) -> OutputError {
    match e {
        OutputError::Column { column, message } => OutputError::FileColumn {
            path: path.to_path_buf(),
            column,
            message,
        },
        other => other,
    }
}

/// The on-disk type of a column of dtype `dt` (`None`: not a table type).
fn file_type(dt: &DataType) -> Option<DataType> {
    ColumnType::of(dt).map(ColumnType::dtype)
}

/// `df` with every column cast to its on-disk type (an all-null column without a type
/// becomes f64, as a missing value of unknown type is everywhere else) and every NaN a null.
fn to_file_types(df: &DataFrame) -> Result<DataFrame> {
    let mut columns = Vec::with_capacity(df.width());
    for c in df.columns() {
        let want = file_type(c.dtype()).ok_or_else(|| {
            column_error(c.name(), format!("type {} has no table type", c.dtype()))
        })?;
        let c = if *c.dtype() == want {
            c.clone()
        } else {
            c.cast(&want).map_err(|e| column_error(c.name(), e))?
        };
        columns.push(nan_as_null(c));
    }
    DataFrame::new(df.height(), columns).map_err(|e| column_error("*", e))
}

/// A float column with each NaN made a null (a NaN is how the recorder marks a missing
/// value); any other column as it is.
fn nan_as_null(c: Column) -> Column {
    let Ok(ca) = c.f64() else { return c };
    if !ca.iter().any(|x| x.is_some_and(f64::is_nan)) {
        return c;
    }
    let nulled: Float64Chunked = ca.iter().map(|x| x.filter(|v| !v.is_nan())).collect();
    nulled.with_name(c.name().clone()).into_column()
}

/// The one dtype that column values of types `a` and `b` share: an all-null (`Null`) column
/// takes the other's type, integers meet floats as f64; anything else does not stack.
fn common_type(a: &DataType, b: &DataType) -> Option<DataType> {
    match (file_type(a)?, file_type(b)?) {
        (x, y) if x == y => Some(x),
        (DataType::Int64, DataType::Float64) | (DataType::Float64, DataType::Int64) => {
            Some(DataType::Float64)
        }
        _ => None,
    }
}

/// The dtype each column of `frames` gets when they are stacked, in first-seen order: its
/// type where it has values (an integer column meeting a float one becomes f64); a column
/// that holds only nulls everywhere keeps its first type, except that an all-null f64 (or
/// untyped) column may be an untyped null from a file written before nulls were typed, so
/// another frame's typed null wins. Mismatched types are refused, naming the column.
fn stacked_types(frames: &[DataFrame]) -> Result<Vec<(PlSmallStr, DataType)>> {
    // (name, type from the frames where it has values, type from its first frame)
    let mut schema: Vec<(PlSmallStr, Option<DataType>, DataType)> = Vec::new();
    for c in frames.iter().flat_map(|df| df.columns()) {
        let has_values = c.null_count() < c.len();
        let dt = c.dtype().clone();
        let Some((_, valued, first)) = schema.iter_mut().find(|(n, _, _)| n == c.name()) else {
            schema.push((c.name().clone(), has_values.then(|| dt.clone()), dt));
            continue;
        };
        if has_values {
            *valued = Some(match valued.take() {
                None => dt,
                Some(v) => common_type(&v, &dt).ok_or_else(|| {
                    column_error(
                        c.name(),
                        format!("cannot stack a {dt} column onto a {v} column"),
                    )
                })?,
            });
        } else if matches!(first, DataType::Null | DataType::Float64) {
            *first = dt;
        }
    }
    schema
        .into_iter()
        .map(|(n, valued, first)| {
            let dt = valued.unwrap_or(first);
            let dt = file_type(&dt)
                .ok_or_else(|| column_error(&n, format!("type {dt} has no table type")))?;
            Ok((n, dt))
        })
        .collect()
}

/// Stack frames row-wise with the union of their columns in first-seen order (polars'
/// diagonal concat): a column a frame lacks gets typed nulls there, and each column gets
/// the one type [`stacked_types`] gives it.
pub fn concat(frames: &[DataFrame]) -> Result<DataFrame> {
    if frames.is_empty() {
        return Ok(DataFrame::empty());
    }
    let types = stacked_types(frames)?;
    let mut cast = Vec::with_capacity(frames.len());
    for df in frames {
        let mut df = df.clone();
        for (name, dt) in &types {
            if let Ok(c) = df.column(name)
                && c.dtype() != dt
            {
                let c = c.cast(dt).map_err(|e| column_error(name, e))?;
                df.with_column(c).map_err(|e| column_error(name, e))?;
            }
        }
        cast.push(df);
    }
    let mut out = polars::functions::concat_df_diagonal(&cast).map_err(|e| column_error("*", e))?;
    out.rechunk_mut();
    Ok(out)
}

/// One column of one row: a NaN is a null (as everywhere in the tables), an untyped null
/// an f64 null, a typed null a null of its type.
fn value_column(name: &str, value: &Value) -> Column {
    let name = PlSmallStr::from_str(name);
    let null = |t: ColumnType| Column::full_null(name.clone(), 1, &t.dtype());
    match value {
        Value::F64(x) if x.is_nan() => null(ColumnType::F64),
        Value::F64(x) => Column::new(name, [*x]),
        Value::I64(x) => Column::new(name, [*x]),
        Value::Str(x) => Column::new(name, [x.as_str()]),
        Value::Bool(x) => Column::new(name, [*x]),
        Value::Null => null(ColumnType::F64),
        Value::NullOf(t) => null(*t),
    }
}

/// A frame of summary rows: the union of their columns in first-seen order, typed as
/// [`concat`] types them (a column missing in every row is f64 unless a typed null says
/// otherwise).
pub fn from_rows(rows: &[Row]) -> Result<DataFrame> {
    let frames = rows
        .iter()
        .map(|row| {
            let columns = row
                .entries
                .iter()
                .map(|(n, v)| value_column(n, v))
                .collect();
            DataFrame::new(1, columns).map_err(|e| column_error("*", e))
        })
        .collect::<Result<Vec<_>>>()?;
    concat(&frames)
}

/// The column names of `df`, in order.
pub fn column_names(df: &DataFrame) -> Vec<String> {
    df.get_column_names()
        .into_iter()
        .map(|s| s.to_string())
        .collect()
}

fn require<'a>(df: &'a DataFrame, name: &str) -> Result<&'a Column> {
    df.column(name).map_err(|_| OutputError::MissingColumn {
        column: name.to_string(),
        available: column_names(df).join(", "),
    })
}

/// Column `name` as f64 values for plotting and fitting: floats as they are, integers
/// converted, bools as 0/1, nulls as NaN. A text column is refused.
pub fn f64_values(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    let c = require(df, name)?;
    if !(c.dtype().is_primitive_numeric()
        || matches!(c.dtype(), DataType::Boolean | DataType::Null))
    {
        return Err(column_error(
            name,
            format!("is {}, not a number", c.dtype()),
        ));
    }
    let f = c
        .cast(&DataType::Float64)
        .map_err(|e| column_error(name, e))?;
    let ca = f.f64().map_err(|e| column_error(name, e))?;
    Ok(ca.iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Column `name` as text (`None` where null): strings as they are, other types formatted.
pub fn str_values(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>> {
    let c = require(df, name)?;
    let s = c
        .cast(&DataType::String)
        .map_err(|e| column_error(name, e))?;
    let ca = s.str().map_err(|e| column_error(name, e))?;
    Ok(ca.iter().map(|x| x.map(String::from)).collect())
}

/// Text column `name`, a null as "" (a column of another type is refused).
pub fn text_values(df: &DataFrame, name: &str) -> Result<Vec<String>> {
    let ca = require(df, name)?
        .str()
        .map_err(|e| column_error(name, e))?;
    Ok(ca
        .iter()
        .map(|x| x.unwrap_or_default().to_string())
        .collect())
}

/// Whether column `name` of `df` holds text.
pub fn is_text(df: &DataFrame, name: &str) -> bool {
    df.column(name)
        .is_ok_and(|c| matches!(c.dtype(), DataType::String))
}

/// Column `name` as integers (`None` where null); a float column is refused.
pub fn i64_values(df: &DataFrame, name: &str) -> Result<Vec<Option<i64>>> {
    let c = require(df, name)?;
    if !c.dtype().is_integer() {
        return Err(column_error(
            name,
            format!("is {}, not an integer", c.dtype()),
        ));
    }
    let c = c
        .cast(&DataType::Int64)
        .map_err(|e| column_error(name, e))?;
    let ca = c.i64().map_err(|e| column_error(name, e))?;
    Ok(ca.iter().collect())
}

/// Column `name` as bools (`None` where null); any other type is refused.
pub fn bool_values(df: &DataFrame, name: &str) -> Result<Vec<Option<bool>>> {
    let ca = require(df, name)?
        .bool()
        .map_err(|e| column_error(name, e))?;
    Ok(ca.iter().collect())
}

/// Entry `row` of column `name` as a [`Value`]: a missing entry of a float (or untyped)
/// column is `F64(NaN)`, of any other column `Null`.
pub fn value(df: &DataFrame, name: &str, row: usize) -> Result<Value> {
    let c = require(df, name)?;
    let av = c.get(row).map_err(|e| column_error(name, e))?;
    let float = matches!(file_type(c.dtype()), Some(DataType::Float64));
    Ok(match av {
        AnyValue::Null if float => Value::F64(f64::NAN),
        AnyValue::Null => Value::Null,
        AnyValue::Boolean(b) => Value::Bool(b),
        AnyValue::String(s) => Value::Str(s.to_string()),
        AnyValue::StringOwned(s) => Value::Str(s.to_string()),
        av if float => Value::F64(av.extract::<f64>().unwrap_or(f64::NAN)),
        av if c.dtype().is_integer() => av.extract::<i64>().map_or(Value::Null, Value::I64),
        av => return Err(column_error(name, format!("unsupported value {av}"))),
    })
}

/// Whether entry `row` of column `name` is missing (null, or NaN in a float column).
pub fn is_null(df: &DataFrame, name: &str, row: usize) -> Result<bool> {
    Ok(match value(df, name, row)? {
        Value::F64(x) => x.is_nan(),
        v => v.is_null(),
    })
}

/// (name, type) of each column of `df`, in order (`None`: not a table type).
pub fn schema(df: &DataFrame) -> Vec<(String, Option<ColumnType>)> {
    df.columns()
        .iter()
        .map(|c| (c.name().to_string(), ColumnType::of(c.dtype())))
        .collect()
}
