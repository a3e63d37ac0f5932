//! polars DataFrames: every Parquet and CSV file is written and read here, by polars.
//! Also the frame-level jobs: stacking frames whose columns differ ([`concat_aligned`]),
//! `--filter` conditions ([`filter`]), column extraction for plots and fits, and the
//! conversion to and from the recorder's [`Table`].
//!
//! On disk every column is nullable and of one of four types (f64, i64, string, bool);
//! missing values are real nulls. The Parquet footer's `ARROW:schema` entry is written here
//! (with `polars-parquet`'s encoder) rather than by polars: polars' own names string columns
//! `string_view`, which pyarrow then reports, where the files have always held `string`.

use std::fs::File;
use std::path::Path;

use polars::prelude::*;

use super::atomic::{atomic_write, temp_path};
use super::{Column as TableColumn, Entry, OutputError, Result, Table};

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
pub fn read_parquet_frame(path: &Path) -> Result<DataFrame> {
    let file = File::open(path).map_err(|e| OutputError::io(path, e))?;
    ParquetReader::new(file)
        .read_parallel(ParallelStrategy::None)
        .finish()
        .map_err(|e| polars_error(path, e))
}

/// Write `df` to `path` as Parquet (SNAPPY), atomically. Columns of types other than
/// f64, i64, string and bool (e.g. f32 or i32 from a foreign file) are cast to those first.
pub fn write_parquet_frame(df: &DataFrame, path: &Path) -> Result<()> {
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
pub fn write_csv_frame(df: &DataFrame, path: &Path) -> Result<()> {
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
pub fn read_csv_frame(path: &Path) -> Result<DataFrame> {
    CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(None)
        .with_raise_if_empty(false)
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(|e| polars_error(path, e))
}

/// Read a table file by its name: `.csv` as CSV, anything else as Parquet.
pub fn read_frame(path: &Path) -> Result<DataFrame> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("csv") => read_csv_frame(path),
        _ => read_parquet_frame(path),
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
    Some(match dt {
        DataType::Float64 | DataType::Float32 | DataType::Null => DataType::Float64,
        dt if dt.is_integer() => DataType::Int64,
        DataType::String => DataType::String,
        DataType::Boolean => DataType::Boolean,
        _ => return None,
    })
}

/// `df` with every column cast to its on-disk type (an all-null column without a type
/// becomes f64, as a missing value of unknown type is everywhere else).
fn to_file_types(df: &DataFrame) -> Result<DataFrame> {
    let mut columns = Vec::with_capacity(df.width());
    for c in df.columns() {
        let want = file_type(c.dtype()).ok_or_else(|| {
            column_error(c.name(), format!("type {} has no table type", c.dtype()))
        })?;
        columns.push(if *c.dtype() == want {
            c.clone()
        } else {
            c.cast(&want).map_err(|e| column_error(c.name(), e))?
        });
    }
    DataFrame::new(df.height(), columns).map_err(|e| column_error("*", e))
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

/// Stack frames row-wise with the union of their columns in first-seen order. A column a
/// frame lacks gets typed nulls there; each column gets one dtype: its type where it has
/// values (an integer column meeting a float one becomes f64). A column that holds only
/// nulls in one frame takes the type the others give it. Mismatched types (a string
/// column against a number column) are refused, naming the column.
pub fn concat_aligned(frames: &[DataFrame]) -> Result<DataFrame> {
    // (name, dtype) in first-seen order; a column's type from its non-null frames first
    let mut schema: Vec<(PlSmallStr, Option<DataType>, DataType)> = Vec::new();
    for df in frames {
        for c in df.columns() {
            let has_values = c.null_count() < c.len();
            let dt = c.dtype().clone();
            match schema.iter_mut().find(|(n, _, _)| n == c.name()) {
                None => schema.push((c.name().clone(), has_values.then(|| dt.clone()), dt)),
                Some((_, valued, first)) => {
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
                        // an all-null f64 column may be an untyped null (files written
                        // before nulls were typed): another frame's typed null wins
                        *first = dt;
                    }
                }
            }
        }
    }
    let types: Vec<(PlSmallStr, DataType)> = schema
        .into_iter()
        .map(|(n, valued, first)| {
            let dt = valued.unwrap_or(first);
            let dt = file_type(&dt)
                .ok_or_else(|| column_error(&n, format!("type {dt} has no table type")))?;
            Ok((n, dt))
        })
        .collect::<Result<_>>()?;
    let mut out: Option<DataFrame> = None;
    for df in frames {
        let mut columns = Vec::with_capacity(types.len());
        for (name, dt) in &types {
            columns.push(match df.column(name) {
                Ok(c) if c.dtype() == dt => c.clone(),
                Ok(c) => c.cast(dt).map_err(|e| column_error(name, e))?,
                Err(_) => Column::full_null(name.clone(), df.height(), dt),
            });
        }
        let aligned = DataFrame::new(df.height(), columns).map_err(|e| column_error("*", e))?;
        match &mut out {
            None => out = Some(aligned),
            Some(acc) => {
                acc.vstack_mut_owned(aligned)
                    .map_err(|e| column_error("*", e))?;
            }
        }
    }
    let mut out = out.unwrap_or_default();
    out.rechunk_mut();
    Ok(out)
}

/// A comparison of one `--filter` condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompareOp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// One `--filter` condition: `COLUMN OP VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    pub column: String,
    pub op: CompareOp,
    pub value: String,
}

impl Condition {
    /// Parse `COLUMN=VALUE`, `COLUMN!=VALUE`, `COLUMN<VALUE`, `<=`, `>`, `>=`.
    pub fn parse(text: &str) -> std::result::Result<Condition, String> {
        // two-character operators first, so that `a<=1` is not `a` < `=1`
        const OPS: [(&str, CompareOp); 7] = [
            ("!=", CompareOp::Ne),
            ("<=", CompareOp::Le),
            (">=", CompareOp::Ge),
            ("==", CompareOp::Eq),
            ("=", CompareOp::Eq),
            ("<", CompareOp::Lt),
            (">", CompareOp::Gt),
        ];
        let found = OPS
            .iter()
            .filter_map(|(s, op)| text.find(s).map(|at| (at, s.len(), *op)))
            .min_by_key(|(at, len, _)| (*at, std::cmp::Reverse(*len)));
        let Some((at, len, op)) = found else {
            return Err(format!(
                "`{text}`: expected COLUMN=VALUE (or !=, <, <=, >, >=)"
            ));
        };
        let column = text[..at].trim();
        let value = text[at + len..].trim();
        if column.is_empty() {
            return Err(format!("`{text}`: no column name"));
        }
        Ok(Condition {
            column: column.to_string(),
            op,
            value: value.to_string(),
        })
    }

    /// The rows of `df` where this condition holds (null never does). Text columns compare
    /// as text, number columns numerically, bool columns only with = and !=.
    pub fn mask(&self, df: &DataFrame) -> Result<BooleanChunked> {
        let c = df
            .column(&self.column)
            .map_err(|_| OutputError::MissingColumn {
                column: self.column.clone(),
                available: column_names(df).join(", "),
            })?;
        let bad = |why: String| column_error(&self.column, why);
        let series = c.as_materialized_series();
        let mask = match series.dtype() {
            DataType::String => {
                let ca = series.str().map_err(|e| bad(e.to_string()))?;
                let v = self.value.as_str();
                match self.op {
                    CompareOp::Eq => ca.equal(v),
                    CompareOp::Ne => ca.not_equal(v),
                    CompareOp::Lt => ca.lt(v),
                    CompareOp::Le => ca.lt_eq(v),
                    CompareOp::Gt => ca.gt(v),
                    CompareOp::Ge => ca.gt_eq(v),
                }
            }
            DataType::Boolean => {
                let v: bool = self
                    .value
                    .parse()
                    .map_err(|_| bad(format!("`{}` is not true or false", self.value)))?;
                let ca = series.bool().map_err(|e| bad(e.to_string()))?;
                let v = BooleanChunked::full(PlSmallStr::EMPTY, v, ca.len());
                match self.op {
                    CompareOp::Eq => ca.equal(&v),
                    CompareOp::Ne => ca.not_equal(&v),
                    _ => return Err(bad("a bool column compares only with = or !=".into())),
                }
            }
            dt if dt.is_primitive_numeric() || *dt == DataType::Null => {
                let v: f64 = self
                    .value
                    .parse()
                    .map_err(|_| bad(format!("`{}` is not a number", self.value)))?;
                let f = series
                    .cast(&DataType::Float64)
                    .map_err(|e| bad(e.to_string()))?;
                let ca = f.f64().map_err(|e| bad(e.to_string()))?;
                match self.op {
                    CompareOp::Eq => ca.equal(v),
                    CompareOp::Ne => ca.not_equal(v),
                    CompareOp::Lt => ca.lt(v),
                    CompareOp::Le => ca.lt_eq(v),
                    CompareOp::Gt => ca.gt(v),
                    CompareOp::Ge => ca.gt_eq(v),
                }
            }
            dt => return Err(bad(format!("cannot compare a {dt} column"))),
        };
        // a null compares as null; the filter keeps only true
        mask.fill_null_with_values(false)
            .map_err(|e| bad(e.to_string()))
    }
}

/// The rows of `df` where every condition holds.
pub fn filter(df: &DataFrame, conditions: &[Condition]) -> Result<DataFrame> {
    let mut keep = BooleanChunked::full(PlSmallStr::from_static("keep"), true, df.height());
    for c in conditions {
        keep = &keep & &c.mask(df)?;
    }
    df.filter(&keep).map_err(|e| column_error("*", e))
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

/// Whether column `name` of `df` holds text.
pub fn is_text(df: &DataFrame, name: &str) -> bool {
    df.column(name)
        .is_ok_and(|c| matches!(c.dtype(), DataType::String))
}

impl Table {
    /// This table as a DataFrame: each column nullable, missing entries (NaN for F64)
    /// as nulls.
    pub fn to_frame(&self) -> Result<DataFrame> {
        let mut columns = Vec::with_capacity(self.entries.len());
        for e in &self.entries {
            let name = PlSmallStr::from_str(&e.name);
            let valid = |i: usize| e.valid.as_ref().is_none_or(|m| m[i]);
            let series = match &e.data {
                TableColumn::F64(v) => v
                    .iter()
                    .map(|&x| (!x.is_nan()).then_some(x))
                    .collect::<Float64Chunked>()
                    .with_name(name)
                    .into_series(),
                TableColumn::I64(v) => v
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| valid(i).then_some(x))
                    .collect::<Int64Chunked>()
                    .with_name(name)
                    .into_series(),
                TableColumn::Str(v) => v
                    .iter()
                    .enumerate()
                    .map(|(i, x)| valid(i).then_some(x.as_str()))
                    .collect::<StringChunked>()
                    .with_name(name)
                    .into_series(),
                TableColumn::Bool(v) => v
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| valid(i).then_some(x))
                    .collect::<BooleanChunked>()
                    .with_name(name)
                    .into_series(),
            };
            columns.push(series.into_column());
        }
        DataFrame::new(self.rows, columns).map_err(|e| column_error("*", e))
    }

    /// A DataFrame as a table: floats as F64 (nulls NaN), integers as I64, strings as Str,
    /// bools as Bool, a column of only nulls and no type as F64; other types are refused
    /// with the column named.
    pub fn from_frame(df: &DataFrame) -> Result<Table> {
        let mut entries = Vec::with_capacity(df.width());
        for c in df.columns() {
            let name = c.name().as_str();
            let want = file_type(c.dtype())
                .ok_or_else(|| column_error(name, format!("unsupported type {}", c.dtype())))?;
            let cast = c.cast(&want).map_err(|e| column_error(name, e))?;
            let err = |e: PolarsError| column_error(name, e);
            let (data, valid) = match want {
                DataType::Float64 => {
                    let ca = cast.f64().map_err(err)?;
                    let v = ca.iter().map(|x| x.unwrap_or(f64::NAN)).collect();
                    (TableColumn::F64(v), None)
                }
                DataType::Int64 => {
                    let ca = cast.i64().map_err(err)?;
                    let v = ca.iter().map(|x| x.unwrap_or(0)).collect();
                    (TableColumn::I64(v), mask(ca.iter().map(|x| x.is_some())))
                }
                DataType::String => {
                    let ca = cast.str().map_err(err)?;
                    let v = ca.iter().map(|x| x.unwrap_or("").to_string()).collect();
                    (TableColumn::Str(v), mask(ca.iter().map(|x| x.is_some())))
                }
                _ => {
                    let ca = cast.bool().map_err(err)?;
                    let v = ca.iter().map(|x| x.unwrap_or(false)).collect();
                    (TableColumn::Bool(v), mask(ca.iter().map(|x| x.is_some())))
                }
            };
            entries.push(Entry {
                name: name.to_string(),
                data,
                valid,
            });
        }
        Ok(Table {
            entries,
            rows: df.height(),
        })
    }
}

/// A validity mask, `None` when every entry is present.
fn mask(valid: impl Iterator<Item = bool>) -> Option<Vec<bool>> {
    let m: Vec<bool> = valid.collect();
    (!m.iter().all(|&ok| ok)).then_some(m)
}

/// Write `table` to `path` as Parquet (SNAPPY), atomically, through polars.
pub fn write_parquet(table: &Table, path: &Path) -> Result<()> {
    write_parquet_frame(&table.to_frame().map_err(|e| with_path(e, path))?, path)
}

/// Write `table` as CSV to `path`, atomically, through polars.
pub fn write_csv(table: &Table, path: &Path) -> Result<()> {
    write_csv_frame(&table.to_frame().map_err(|e| with_path(e, path))?, path)
}

/// Read a Parquet file into a [`Table`], through polars.
pub fn read_parquet(path: &Path) -> Result<Table> {
    Table::from_frame(&read_parquet_frame(path)?).map_err(|e| with_path(e, path))
}

/// Read a CSV file into a [`Table`], through polars.
pub fn read_csv(path: &Path) -> Result<Table> {
    Table::from_frame(&read_csv_frame(path)?).map_err(|e| with_path(e, path))
}

/// Read a table file by its name (`.csv` as CSV, anything else as Parquet) into a [`Table`].
pub fn read_table(path: &Path) -> Result<Table> {
    Table::from_frame(&read_frame(path)?).map_err(|e| with_path(e, path))
}
