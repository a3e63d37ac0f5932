//! Tables: [`Table`], the small columnar store of named, typed columns that the recorder
//! and the summary rows fill (cheap appends, typed nulls), and [`frame`], where polars
//! DataFrames do everything else — every Parquet and CSV file is written and read by
//! polars, and merging, export, `--filter` and the plot and fit readers work on
//! DataFrames. Each file is written atomically.
//!
//! Missing values: an `F64` entry is missing when it is NaN; `I64`, `Str` and `Bool`
//! columns carry an optional validity mask. In a DataFrame and on disk every column is
//! nullable and every missing entry (a NaN included) is a real null, so pandas, polars and
//! DuckDB skip it.
//! A missing value can carry its column's type ([`Value::NullOf`]), so a column that is
//! missing in every row still has the type it has when present: one schema whatever failed.

mod atomic;
pub mod frame;
pub mod vtk;

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

pub use atomic::{atomic_write, atomic_write_bytes, commit_temp, temp_path, temp_path_with_ext};
pub use frame::{read_csv, read_parquet, read_table, write_csv, write_parquet};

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
    fn column(column: &str, message: impl Into<String>) -> Self {
        OutputError::Column {
            column: column.to_string(),
            message: message.into(),
        }
    }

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

/// The values of one column. Missing `F64` entries are NaN; missing entries of the other
/// types are marked in the table's validity mask for that column (see [`Table::is_null`]),
/// and hold a placeholder (0, "", false) here.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    F64(Vec<f64>),
    I64(Vec<i64>),
    Str(Vec<String>),
    Bool(Vec<bool>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::I64(v) => v.len(),
            Column::Str(v) => v.len(),
            Column::Bool(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn column_type(&self) -> ColumnType {
        match self {
            Column::F64(_) => ColumnType::F64,
            Column::I64(_) => ColumnType::I64,
            Column::Str(_) => ColumnType::Str,
            Column::Bool(_) => ColumnType::Bool,
        }
    }

    fn empty(ty: ColumnType) -> Column {
        match ty {
            ColumnType::F64 => Column::F64(Vec::new()),
            ColumnType::I64 => Column::I64(Vec::new()),
            ColumnType::Str => Column::Str(Vec::new()),
            ColumnType::Bool => Column::Bool(Vec::new()),
        }
    }

    /// Append `n` missing entries (NaN or placeholders).
    fn push_missing(&mut self, n: usize) {
        match self {
            Column::F64(v) => v.extend(std::iter::repeat_n(f64::NAN, n)),
            Column::I64(v) => v.extend(std::iter::repeat_n(0, n)),
            Column::Str(v) => v.extend(std::iter::repeat_n(String::new(), n)),
            Column::Bool(v) => v.extend(std::iter::repeat_n(false, n)),
        }
    }
}

impl From<Vec<f64>> for Column {
    fn from(v: Vec<f64>) -> Self {
        Column::F64(v)
    }
}
impl From<Vec<i64>> for Column {
    fn from(v: Vec<i64>) -> Self {
        Column::I64(v)
    }
}
impl From<Vec<String>> for Column {
    fn from(v: Vec<String>) -> Self {
        Column::Str(v)
    }
}
impl From<Vec<&str>> for Column {
    fn from(v: Vec<&str>) -> Self {
        Column::Str(v.into_iter().map(String::from).collect())
    }
}
impl From<Vec<bool>> for Column {
    fn from(v: Vec<bool>) -> Self {
        Column::Bool(v)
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

#[derive(Debug, Clone, PartialEq)]
struct Entry {
    name: String,
    data: Column,
    /// `Some(mask)` with `mask[i] == false` where entry `i` is null (never for F64).
    valid: Option<Vec<bool>>,
}

impl Entry {
    fn new(name: &str, ty: ColumnType) -> Entry {
        Entry {
            name: name.to_string(),
            data: Column::empty(ty),
            valid: None,
        }
    }

    /// Give an all-missing column the type `ty`, keeping its length.
    fn retype(&mut self, ty: ColumnType) {
        let n = self.data.len();
        self.data = Column::empty(ty);
        self.valid = None;
        self.push_missing(n);
    }

    /// Whether every entry is missing. Such a column (e.g. a summary field that was `None`
    /// in every row so far) takes the type of the first real value that meets it.
    fn all_missing(&self) -> bool {
        (0..self.data.len()).all(|i| self.is_null(i))
    }

    fn is_null(&self, row: usize) -> bool {
        match &self.data {
            Column::F64(v) => v[row].is_nan(),
            _ => self.valid.as_ref().is_some_and(|m| !m[row]),
        }
    }

    /// Append `n` missing entries.
    fn push_missing(&mut self, n: usize) {
        if n == 0 {
            return;
        }
        let len = self.data.len();
        self.data.push_missing(n);
        if !matches!(self.data, Column::F64(_)) {
            let mask = self.valid.get_or_insert_with(|| vec![true; len]);
            mask.extend(std::iter::repeat_n(false, n));
        }
    }

    /// Append one value; an I64 value goes into an F64 column as f64, an F64 value turns
    /// an I64 column into an F64 column (nulls becoming NaN).
    fn push_value(&mut self, value: &Value) -> Result<()> {
        // an all-missing column takes the type of a real value, and a typed null's type
        // if it is still the untyped default (F64)
        if let Some(ty) = value.type_hint()
            && ty != self.data.column_type()
            && self.all_missing()
            && (!value.is_null() || self.data.column_type() == ColumnType::F64)
        {
            self.retype(ty);
        }
        if value.is_null() {
            self.push_missing(1);
            return Ok(());
        }
        if let (Column::I64(_), Value::F64(_)) = (&self.data, value) {
            self.promote_to_f64();
        }
        match (&mut self.data, value) {
            (Column::F64(v), Value::F64(x)) => v.push(*x),
            (Column::F64(v), Value::I64(x)) => v.push(*x as f64),
            (Column::I64(v), Value::I64(x)) => v.push(*x),
            (Column::Str(v), Value::Str(x)) => v.push(x.clone()),
            (Column::Bool(v), Value::Bool(x)) => v.push(*x),
            (data, value) => {
                let found = value
                    .column_type()
                    .map_or("null".to_string(), |t| t.to_string());
                return Err(OutputError::column(
                    &self.name,
                    format!(
                        "cannot put a {found} value into a {} column",
                        data.column_type()
                    ),
                ));
            }
        }
        if let Some(mask) = &mut self.valid {
            mask.push(true);
        }
        Ok(())
    }

    fn promote_to_f64(&mut self) {
        if let Column::I64(v) = &self.data {
            let valid = self.valid.take();
            let f = v
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    if valid.as_ref().is_some_and(|m| !m[i]) {
                        f64::NAN
                    } else {
                        x as f64
                    }
                })
                .collect();
            self.data = Column::F64(f);
        }
    }
}

/// A table of equally long named columns, in insertion order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    entries: Vec<Entry>,
    rows: usize,
}

impl Table {
    pub fn new() -> Self {
        Table::default()
    }

    pub fn num_rows(&self) -> usize {
        self.rows
    }

    pub fn num_columns(&self) -> usize {
        self.entries.len()
    }

    pub fn column_names(&self) -> Vec<&str> {
        self.entries.iter().map(|e| e.name.as_str()).collect()
    }

    /// (name, type) of each column, in order.
    pub fn schema(&self) -> Vec<(String, ColumnType)> {
        self.entries
            .iter()
            .map(|e| (e.name.clone(), e.data.column_type()))
            .collect()
    }

    pub fn has_column(&self, name: &str) -> bool {
        self.entry(name).is_some()
    }

    fn entry(&self, name: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.name == name)
    }

    fn require(&self, name: &str) -> Result<&Entry> {
        self.entry(name).ok_or_else(|| OutputError::MissingColumn {
            column: name.to_string(),
            available: self.column_names().join(", "),
        })
    }

    /// Add a whole column. The first column sets the row count; later ones must match it.
    pub fn add_column(&mut self, name: &str, data: impl Into<Column>) -> Result<()> {
        self.add_column_full(name, data.into(), None)
    }

    /// Add a nullable column: `valid[i] == false` marks entry `i` as null (for an F64
    /// column the entry is set to NaN).
    pub fn add_nullable_column(
        &mut self,
        name: &str,
        data: impl Into<Column>,
        valid: Vec<bool>,
    ) -> Result<()> {
        self.add_column_full(name, data.into(), Some(valid))
    }

    /// Insert a whole column at position `index` (0: first), e.g. a key column.
    pub fn insert_column(
        &mut self,
        index: usize,
        name: &str,
        data: impl Into<Column>,
    ) -> Result<()> {
        self.add_column(name, data)?;
        let e = self.entries.pop().expect("just added");
        self.entries.insert(index.min(self.entries.len()), e);
        Ok(())
    }

    /// Builder form of [`Table::add_column`].
    pub fn with_column(mut self, name: &str, data: impl Into<Column>) -> Result<Self> {
        self.add_column(name, data)?;
        Ok(self)
    }

    fn add_column_full(
        &mut self,
        name: &str,
        mut data: Column,
        valid: Option<Vec<bool>>,
    ) -> Result<()> {
        if self.has_column(name) {
            return Err(OutputError::column(name, "duplicate column name"));
        }
        if !self.entries.is_empty() && data.len() != self.rows {
            return Err(OutputError::column(
                name,
                format!("has {} rows, the table has {}", data.len(), self.rows),
            ));
        }
        if let Some(mask) = &valid
            && mask.len() != data.len()
        {
            return Err(OutputError::column(
                name,
                format!(
                    "validity mask has {} entries for {} rows",
                    mask.len(),
                    data.len()
                ),
            ));
        }
        let valid = match (&mut data, valid) {
            (Column::F64(v), Some(mask)) => {
                v.iter_mut()
                    .zip(&mask)
                    .filter(|(_, ok)| !**ok)
                    .for_each(|(x, _)| *x = f64::NAN);
                None
            }
            (_, Some(mask)) if mask.iter().all(|&ok| ok) => None,
            (_, mask) => mask,
        };
        if self.entries.is_empty() {
            self.rows = data.len();
        }
        self.entries.push(Entry {
            name: name.to_string(),
            data,
            valid,
        });
        Ok(())
    }

    /// Append one row. Columns absent from the row get a missing entry; names new to the
    /// table become new columns, missing for the earlier rows.
    pub fn push_row(&mut self, row: &Row) -> Result<()> {
        // Check types first so that a failed push leaves the table unchanged.
        for (name, value) in &row.entries {
            if let (Some(e), Some(ty)) = (self.entry(name), value.column_type())
                && !compatible(e.data.column_type(), ty)
                && !e.all_missing()
            {
                return Err(OutputError::column(
                    name,
                    format!(
                        "cannot put a {ty} value into a {} column",
                        e.data.column_type()
                    ),
                ));
            }
        }
        let rows = self.rows;
        for (name, _) in &row.entries {
            if self.entry(name).is_none() {
                let mut e = Entry::new(name, ColumnType::F64);
                e.push_missing(rows);
                self.entries.push(e);
            }
        }
        for e in &mut self.entries {
            match row.get(&e.name) {
                Some(value) => e.push_value(value)?,
                None => e.push_missing(1),
            }
        }
        self.rows += 1;
        Ok(())
    }

    /// Build a table from rows: the union of their columns in first-seen order, missing
    /// entries NaN (F64) or null (other types). A column whose values are all null is F64.
    pub fn from_rows(rows: &[Row]) -> Result<Table> {
        let mut table = Table::new();
        for row in rows {
            table.push_row(row)?;
        }
        Ok(table)
    }

    /// The column `name`, if present.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.entry(name).map(|e| &e.data)
    }

    /// Remove and return a column.
    pub fn remove_column(&mut self, name: &str) -> Option<Column> {
        let i = self.entries.iter().position(|e| e.name == name)?;
        Some(self.entries.remove(i).data)
    }

    fn wrong_type(&self, name: &str, want: ColumnType) -> OutputError {
        let found = self.entry(name).map(|e| e.data.column_type());
        OutputError::column(
            name,
            format!(
                "is {}, not {want}",
                found.map_or("absent".into(), |t| t.to_string())
            ),
        )
    }

    pub fn get_f64(&self, name: &str) -> Result<&[f64]> {
        match &self.require(name)?.data {
            Column::F64(v) => Ok(v),
            _ => Err(self.wrong_type(name, ColumnType::F64)),
        }
    }

    pub fn get_i64(&self, name: &str) -> Result<&[i64]> {
        match &self.require(name)?.data {
            Column::I64(v) => Ok(v),
            _ => Err(self.wrong_type(name, ColumnType::I64)),
        }
    }

    pub fn get_str(&self, name: &str) -> Result<&[String]> {
        match &self.require(name)?.data {
            Column::Str(v) => Ok(v),
            _ => Err(self.wrong_type(name, ColumnType::Str)),
        }
    }

    pub fn get_bool(&self, name: &str) -> Result<&[bool]> {
        match &self.require(name)?.data {
            Column::Bool(v) => Ok(v),
            _ => Err(self.wrong_type(name, ColumnType::Bool)),
        }
    }

    /// Column `name` as f64 values, converting I64 (null → NaN) and Bool (0/1, null →
    /// NaN); for plotting and fitting.
    pub fn to_f64_vec(&self, name: &str) -> Result<Vec<f64>> {
        let e = self.require(name)?;
        let nan_if_null = |i: usize, x: f64| if e.is_null(i) { f64::NAN } else { x };
        match &e.data {
            Column::F64(v) => Ok(v.clone()),
            Column::I64(v) => Ok(v
                .iter()
                .enumerate()
                .map(|(i, &x)| nan_if_null(i, x as f64))
                .collect()),
            Column::Bool(v) => Ok(v
                .iter()
                .enumerate()
                .map(|(i, &x)| nan_if_null(i, f64::from(u8::from(x))))
                .collect()),
            Column::Str(_) => Err(self.wrong_type(name, ColumnType::F64)),
        }
    }

    /// Whether entry `row` of column `name` is missing (NaN for F64, null otherwise).
    pub fn is_null(&self, name: &str, row: usize) -> Result<bool> {
        let e = self.require(name)?;
        if row >= self.rows {
            return Err(OutputError::column(
                name,
                format!("row {row} out of {}", self.rows),
            ));
        }
        Ok(e.is_null(row))
    }

    /// Validity mask of column `name` (`true` = present).
    pub fn validity(&self, name: &str) -> Result<Vec<bool>> {
        let e = self.require(name)?;
        Ok((0..self.rows).map(|i| !e.is_null(i)).collect())
    }

    /// Entry `row` of column `name` as a [`Value`] (`Null` when missing; F64 NaN stays
    /// `F64(NaN)`).
    pub fn value(&self, name: &str, row: usize) -> Result<Value> {
        if self.is_null(name, row)? && !matches!(self.column(name), Some(Column::F64(_))) {
            return Ok(Value::Null);
        }
        Ok(match &self.require(name)?.data {
            Column::F64(v) => Value::F64(v[row]),
            Column::I64(v) => Value::I64(v[row]),
            Column::Str(v) => Value::Str(v[row].clone()),
            Column::Bool(v) => Value::Bool(v[row]),
        })
    }

    /// Row `i` as a [`Row`].
    pub fn row(&self, i: usize) -> Result<Row> {
        let mut row = Row::new();
        for e in &self.entries {
            row.entries.push((e.name.clone(), self.value(&e.name, i)?));
        }
        Ok(row)
    }
}

/// Whether values of type `b` may go into a column of type `a` (numeric types mix as F64).
fn compatible(a: ColumnType, b: ColumnType) -> bool {
    let numeric = |t| matches!(t, ColumnType::F64 | ColumnType::I64);
    a == b || (numeric(a) && numeric(b))
}

#[cfg(test)]
mod tests;
