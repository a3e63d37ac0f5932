//! `--filter COLUMN OP VALUE` (export, fit): a tiny parser of one condition, compiled to a
//! polars boolean mask (a Series comparison); the conditions are and-ed and applied with
//! `DataFrame::filter`. polars' lazy expressions would do the same but cost the `lazy`
//! feature's build time (docs/outputs.md).

use polars::prelude::*;

use crate::output::frame::column_names;
use crate::output::{OutputError, Result};

fn column_error(column: &str, e: impl std::fmt::Display) -> OutputError {
    OutputError::Column {
        column: column.to_string(),
        message: e.to_string(),
    }
}

/// Parse each `--filter` argument, naming the one at fault.
pub fn parse_all(filters: &[String]) -> anyhow::Result<Vec<Condition>> {
    filters
        .iter()
        .map(|f| Condition::parse(f).map_err(|e| anyhow::anyhow!("--filter {e}")))
        .collect()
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

impl CompareOp {
    /// The row mask of `column OP value`, for any column type that compares with `value` (the
    /// string and the numeric columns share it; a bool column takes only = and !=).
    fn mask<C, V>(self, column: &C, value: V) -> BooleanChunked
    where
        C: ChunkCompareEq<V, Item = BooleanChunked> + ChunkCompareIneq<V, Item = BooleanChunked>,
    {
        match self {
            CompareOp::Eq => column.equal(value),
            CompareOp::Ne => column.not_equal(value),
            CompareOp::Lt => column.lt(value),
            CompareOp::Le => column.lt_eq(value),
            CompareOp::Gt => column.gt(value),
            CompareOp::Ge => column.gt_eq(value),
        }
    }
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
                self.op.mask(ca, self.value.as_str())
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
                self.op.mask(f.f64().map_err(|e| bad(e.to_string()))?, v)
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

#[cfg(test)]
mod tests;
