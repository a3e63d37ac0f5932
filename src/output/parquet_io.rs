//! Parquet writing (arrow `RecordBatch` + `ArrowWriter`, SNAPPY, atomic replace) and
//! reading (parquet's arrow reader) of a [`Table`].

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use ::parquet::arrow::ArrowWriter;
use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use ::parquet::basic::Compression;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use arrow_array::cast::AsArray;
use arrow_array::types::{
    Float32Type, Float64Type, Int8Type, Int16Type, Int32Type, Int64Type, UInt8Type, UInt16Type,
    UInt32Type,
};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray,
};
use arrow_schema::{DataType, Field, Schema};

use super::atomic::{atomic_write, temp_path};
use super::{COLUMNS_META_KEY, Column, ColumnMeta, Entry, OutputError, Result, Table};

/// Key-value metadata written by the arrow writer itself; not copied into `Table::metadata`.
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// Write `table` to `path` as Parquet (SNAPPY), atomically. Column units/descriptions go
/// into the key-value metadata as JSON under [`COLUMNS_META_KEY`] (and into the arrow
/// field metadata); `table.metadata` entries are written as key-value pairs.
pub fn write_parquet(table: &Table, path: &Path) -> Result<()> {
    let tmp = temp_path(path);
    let batch = to_record_batch(table).map_err(|e| with_path(e, path))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(key_values(table).map_err(|e| with_path(e, path))?))
        .build();
    atomic_write(path, |out| {
        let pq = |e: ::parquet::errors::ParquetError| OutputError::Parquet {
            path: tmp.clone(),
            message: e.to_string(),
        };
        let mut writer = ArrowWriter::try_new(out, batch.schema(), Some(props)).map_err(pq)?;
        writer.write(&batch).map_err(pq)?;
        writer.close().map_err(pq)?;
        Ok(())
    })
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

fn key_values(table: &Table) -> Result<Vec<KeyValue>> {
    let mut kv: Vec<KeyValue> = Vec::new();
    for (k, v) in &table.metadata {
        if k == COLUMNS_META_KEY || k == ARROW_SCHEMA_KEY {
            return Err(OutputError::Column {
                column: k.clone(),
                message: "table metadata key is reserved".into(),
            });
        }
        kv.push(KeyValue::new(k.clone(), v.clone()));
    }
    let metas: BTreeMap<&str, &ColumnMeta> = table
        .entries
        .iter()
        .filter(|e| !e.meta.is_empty())
        .map(|e| (e.name.as_str(), &e.meta))
        .collect();
    if !metas.is_empty() {
        let json = serde_json::to_string(&metas).expect("column metadata serialises");
        kv.push(KeyValue::new(COLUMNS_META_KEY.to_string(), json));
    }
    Ok(kv)
}

fn to_record_batch(table: &Table) -> Result<RecordBatch> {
    let mut fields = Vec::with_capacity(table.entries.len());
    let mut arrays: Vec<ArrayRef> = Vec::with_capacity(table.entries.len());
    for e in &table.entries {
        let valid = |i: usize| e.valid.as_ref().is_none_or(|m| m[i]);
        let (ty, array): (DataType, ArrayRef) = match &e.data {
            // NaN is how a Table marks a missing F64; the file gets a real null
            Column::F64(v) => (
                DataType::Float64,
                Arc::new(Float64Array::from_iter(
                    v.iter().map(|&x| (!x.is_nan()).then_some(x)),
                )),
            ),
            Column::I64(v) => (
                DataType::Int64,
                Arc::new(Int64Array::from_iter(
                    v.iter().enumerate().map(|(i, &x)| valid(i).then_some(x)),
                )),
            ),
            Column::Str(v) => (
                DataType::Utf8,
                Arc::new(StringArray::from_iter(
                    v.iter()
                        .enumerate()
                        .map(|(i, x)| valid(i).then_some(x.as_str())),
                )),
            ),
            Column::Bool(v) => (
                DataType::Boolean,
                Arc::new(BooleanArray::from_iter(
                    v.iter().enumerate().map(|(i, &x)| valid(i).then_some(x)),
                )),
            ),
        };
        // every column nullable, whatever this table holds, so that tables of the same
        // columns have one schema (pyarrow compares nullability when concatenating)
        let mut field = Field::new(&e.name, ty, true);
        let mut fmeta = HashMap::new();
        if let Some(u) = &e.meta.unit {
            fmeta.insert("unit".to_string(), u.clone());
        }
        if let Some(d) = &e.meta.description {
            fmeta.insert("description".to_string(), d.clone());
        }
        if !fmeta.is_empty() {
            field = field.with_metadata(fmeta);
        }
        fields.push(field);
        arrays.push(array);
    }
    let schema = Arc::new(Schema::new(fields));
    let options = arrow_array::RecordBatchOptions::new().with_row_count(Some(table.num_rows()));
    RecordBatch::try_new_with_options(schema, arrays, &options).map_err(|e| OutputError::Column {
        column: "*".into(),
        message: format!("building the arrow record batch: {e}"),
    })
}

/// Read a Parquet file into a [`Table`]. Float columns (f64, f32) read as F64 with nulls as
/// NaN; integer columns as I64; Utf8/LargeUtf8/Utf8View as Str; Boolean as Bool; other
/// types are refused with the column named.
pub fn read_parquet(path: &Path) -> Result<Table> {
    let pq = |e: ::parquet::errors::ParquetError| OutputError::Parquet {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let file = File::open(path).map_err(|e| OutputError::io(path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
    let schema = builder.schema().clone();
    let mut metadata = BTreeMap::new();
    let mut metas: BTreeMap<String, ColumnMeta> = BTreeMap::new();
    if let Some(kvs) = builder.metadata().file_metadata().key_value_metadata() {
        for kv in kvs {
            let value = kv.value.clone().unwrap_or_default();
            if kv.key == COLUMNS_META_KEY {
                metas = serde_json::from_str(&value).map_err(|e| OutputError::Parquet {
                    path: path.to_path_buf(),
                    message: format!("bad `{COLUMNS_META_KEY}` metadata: {e}"),
                })?;
            } else if kv.key != ARROW_SCHEMA_KEY {
                metadata.insert(kv.key.clone(), value);
            }
        }
    }
    let reader = builder.build().map_err(pq)?;

    let mut entries: Vec<Entry> = Vec::with_capacity(schema.fields().len());
    for field in schema.fields() {
        let ty = match field.data_type() {
            DataType::Float64 | DataType::Float32 | DataType::Float16 => super::ColumnType::F64,
            DataType::Int8
            | DataType::Int16
            | DataType::Int32
            | DataType::Int64
            | DataType::UInt8
            | DataType::UInt16
            | DataType::UInt32 => super::ColumnType::I64,
            DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View => super::ColumnType::Str,
            DataType::Boolean => super::ColumnType::Bool,
            other => {
                return Err(OutputError::FileColumn {
                    path: path.to_path_buf(),
                    column: field.name().clone(),
                    message: format!("unsupported type {other}"),
                });
            }
        };
        let meta = metas.get(field.name()).cloned().unwrap_or_default();
        entries.push(Entry::new(field.name(), ty, meta));
    }
    let mut rows = 0;
    for batch in reader {
        let batch = batch.map_err(|e| OutputError::Parquet {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        for (e, array) in entries.iter_mut().zip(batch.columns()) {
            append_array(e, array.as_ref()).map_err(|message| OutputError::FileColumn {
                path: path.to_path_buf(),
                column: e.name.clone(),
                message,
            })?;
        }
        rows += batch.num_rows();
    }
    for e in &mut entries {
        if e.valid.as_ref().is_some_and(|m| m.iter().all(|&ok| ok)) {
            e.valid = None;
        }
    }
    Ok(Table {
        entries,
        rows,
        metadata,
    })
}

/// Append the values of `array` to `e`, nulls becoming NaN (F64) or mask entries.
fn append_array(e: &mut Entry, array: &dyn Array) -> std::result::Result<(), String> {
    let n = array.len();
    let before = e.data.len();
    macro_rules! ints {
        ($v:expr, $t:ty) => {{
            let a = array.as_primitive::<$t>();
            $v.extend((0..n).map(|i| {
                if a.is_null(i) {
                    0
                } else {
                    i64::from(a.value(i))
                }
            }));
        }};
    }
    match (&mut e.data, array.data_type()) {
        (Column::F64(v), DataType::Float64) => {
            let a = array.as_primitive::<Float64Type>();
            v.extend((0..n).map(|i| if a.is_null(i) { f64::NAN } else { a.value(i) }));
        }
        (Column::F64(v), DataType::Float32) => {
            let a = array.as_primitive::<Float32Type>();
            v.extend((0..n).map(|i| {
                if a.is_null(i) {
                    f64::NAN
                } else {
                    f64::from(a.value(i))
                }
            }));
        }
        (Column::F64(v), DataType::Float16) => {
            let a = array.as_primitive::<arrow_array::types::Float16Type>();
            v.extend((0..n).map(|i| {
                if a.is_null(i) {
                    f64::NAN
                } else {
                    a.value(i).to_f64()
                }
            }));
        }
        (Column::I64(v), DataType::Int64) => ints!(v, Int64Type),
        (Column::I64(v), DataType::Int32) => ints!(v, Int32Type),
        (Column::I64(v), DataType::Int16) => ints!(v, Int16Type),
        (Column::I64(v), DataType::Int8) => ints!(v, Int8Type),
        (Column::I64(v), DataType::UInt32) => ints!(v, UInt32Type),
        (Column::I64(v), DataType::UInt16) => ints!(v, UInt16Type),
        (Column::I64(v), DataType::UInt8) => ints!(v, UInt8Type),
        (Column::Str(v), DataType::Utf8) => {
            let a = array.as_string::<i32>();
            v.extend((0..n).map(|i| {
                if a.is_null(i) {
                    String::new()
                } else {
                    a.value(i).to_string()
                }
            }));
        }
        (Column::Str(v), DataType::LargeUtf8) => {
            let a = array.as_string::<i64>();
            v.extend((0..n).map(|i| {
                if a.is_null(i) {
                    String::new()
                } else {
                    a.value(i).to_string()
                }
            }));
        }
        (Column::Str(v), DataType::Utf8View) => {
            let a = array.as_string_view();
            v.extend((0..n).map(|i| {
                if a.is_null(i) {
                    String::new()
                } else {
                    a.value(i).to_string()
                }
            }));
        }
        (Column::Bool(v), DataType::Boolean) => {
            let a = array.as_boolean();
            v.extend((0..n).map(|i| !a.is_null(i) && a.value(i)));
        }
        (data, dt) => {
            return Err(format!(
                "batch type {dt} does not match column type {}",
                data.column_type()
            ));
        }
    }
    if !matches!(e.data, Column::F64(_)) && (array.null_count() > 0 || e.valid.is_some()) {
        let mask = e.valid.get_or_insert_with(|| vec![true; before]);
        mask.extend((0..n).map(|i| array.is_valid(i)));
    }
    Ok(())
}
