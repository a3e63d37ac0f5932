//! Files: polars DataFrames written and read as Parquet or CSV ([`frame`]), atomic
//! replacement of any output file ([`atomic_write`]), VTK snapshots ([`vtk`]), and the one
//! rule ibsweep adds to polars' tables: a missing value can carry its column's type
//! ([`Value::NullOf`]), so a column that is missing in every row still has the type it has
//! when present (one schema whatever failed), while an all-null column of an old file, written
//! before nulls were typed, takes the type the other frames give it ([`frame::concat`]).
//!
//! The summary row is a [`Row`] of [`Value`]s ([`frame::from_rows`] makes it a frame); every
//! other table is built as a DataFrame. In a frame a NaN marks a missing float as a null does;
//! on disk every column is nullable and every missing entry (a NaN included) is a real null,
//! so pandas, polars and DuckDB skip it.

mod atomic;
pub mod frame;
pub mod vtk;

use std::fmt;
use std::path::PathBuf;

use polars::prelude::DataType;

use thiserror::Error;

pub use atomic::{atomic_write, atomic_write_bytes, commit_temp, temp_path, temp_path_with_ext};
pub use frame::{from_rows, read_csv, read_parquet, read_table, write_csv, write_parquet};

/// Why a table operation or a table file failed. File errors name the path, column
/// errors name the column.
#[derive(Debug, Error)]
pub enum OutputError {
    // `error`, not `source`: the reason is in this message, and a source would make
    // `{:#}` print it twice ("(os error 30): … (os error 30)").
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: parquet: {message}")]
    Parquet { path: PathBuf, message: String },
    #[error("{path}: column `{column}`: {message}")]
    FileColumn {
        path: PathBuf,
        column: String,
        message: String,
    },
    #[error("column `{column}`: {message}")]
    Column { column: String, message: String },
    #[error("no column `{column}` (columns: {available})")]
    MissingColumn { column: String, available: String },
}

impl OutputError {
    fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.into(),
            error: source,
        }
    }
}

pub type Result<T> = std::result::Result<T, OutputError>;

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    F64,
    I64,
    Str,
    Bool,
}

impl ColumnType {
    /// The polars dtype of a column of this type.
    pub fn dtype(self) -> DataType {
        match self {
            ColumnType::F64 => DataType::Float64,
            ColumnType::I64 => DataType::Int64,
            ColumnType::Str => DataType::String,
            ColumnType::Bool => DataType::Boolean,
        }
    }

    /// The type of a polars column of dtype `dt` on disk (`None`: not a table type).
    pub fn of(dt: &DataType) -> Option<ColumnType> {
        Some(match dt {
            DataType::Float64 | DataType::Float32 | DataType::Null => ColumnType::F64,
            dt if dt.is_integer() => ColumnType::I64,
            DataType::String => ColumnType::Str,
            DataType::Boolean => ColumnType::Bool,
            _ => return None,
        })
    }
}

impl fmt::Display for ColumnType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            ColumnType::F64 => "f64",
            ColumnType::I64 => "i64",
            ColumnType::Str => "str",
            ColumnType::Bool => "bool",
        };
        f.write_str(s)
    }
}

/// One value of a [`Row`].
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    F64(f64),
    I64(i64),
    Str(String),
    Bool(bool),
    /// Missing, type unknown (a column missing everywhere this way is F64).
    Null,
    /// Missing, in a column of this type.
    NullOf(ColumnType),
}

impl Value {
    /// The type of a present value (`None` when missing).
    fn column_type(&self) -> Option<ColumnType> {
        match self {
            Value::F64(_) => Some(ColumnType::F64),
            Value::I64(_) => Some(ColumnType::I64),
            Value::Str(_) => Some(ColumnType::Str),
            Value::Bool(_) => Some(ColumnType::Bool),
            Value::Null | Value::NullOf(_) => None,
        }
    }

    /// The column type this value asks for, present or a typed null.
    fn type_hint(&self) -> Option<ColumnType> {
        match self {
            Value::NullOf(t) => Some(*t),
            v => v.column_type(),
        }
    }

    /// Whether the value is missing (typed or not).
    pub fn is_null(&self) -> bool {
        matches!(self, Value::Null | Value::NullOf(_))
    }

    /// The same kind of value, but missing: how a physics column of a case that did not
    /// reach its end is written (null, with the column's type kept).
    pub fn to_null(&self) -> Value {
        Value::NullOf(self.type_hint().unwrap_or(ColumnType::F64))
    }
}

/// Rust types that map onto one column type (for typed nulls from `Option<T>`).
pub trait ColumnValue: Into<Value> {
    const TYPE: ColumnType;
}
macro_rules! column_value {
    ($($t:ty => $c:ident),* $(,)?) => {
        $(impl ColumnValue for $t {
            const TYPE: ColumnType = ColumnType::$c;
        })*
    };
}
column_value!(f64 => F64, i64 => I64, i32 => I64, u32 => I64, usize => I64, u64 => I64,
    bool => Bool, String => Str);
impl ColumnValue for &str {
    const TYPE: ColumnType = ColumnType::Str;
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::F64(v)
    }
}
impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value::I64(v)
    }
}
impl From<i32> for Value {
    fn from(v: i32) -> Self {
        Value::I64(v.into())
    }
}
impl From<u32> for Value {
    fn from(v: u32) -> Self {
        Value::I64(v.into())
    }
}
impl From<usize> for Value {
    fn from(v: usize) -> Self {
        Value::I64(v as i64)
    }
}
impl From<u64> for Value {
    fn from(v: u64) -> Self {
        Value::I64(v as i64)
    }
}
impl From<bool> for Value {
    fn from(v: bool) -> Self {
        Value::Bool(v)
    }
}
impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Str(v)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Str(v.to_string())
    }
}
impl<T: ColumnValue> From<Option<T>> for Value {
    fn from(v: Option<T>) -> Self {
        v.map_or(Value::NullOf(T::TYPE), Into::into)
    }
}

/// An ordered list of (column name, value): one row of a summary table.
/// Setting a name twice replaces the earlier value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Row {
    pub entries: Vec<(String, Value)>,
}

impl Row {
    pub fn new() -> Self {
        Row::default()
    }

    /// Set `name` to `value` (builder form).
    pub fn with(mut self, name: &str, value: impl Into<Value>) -> Self {
        self.set(name, value);
        self
    }

    /// Set `name` to `value`, replacing an earlier value of the same name in place.
    pub fn set(&mut self, name: &str, value: impl Into<Value>) {
        let value = value.into();
        match self.entries.iter_mut().find(|(n, _)| n == name) {
            Some(entry) => entry.1 = value,
            None => self.entries.push((name.to_string(), value)),
        }
    }

    pub fn get(&self, name: &str) -> Option<&Value> {
        self.entries.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests;
