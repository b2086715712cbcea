//! The results as typed columns: each cell of the CSV text read once, as its column's
//! [`Kind`] says, for the Parquet file and for the report.

use crate::table::{float, Column, Kind, Layout};
use crate::SweepError;
use arrow_array::builder::{BooleanBuilder, Float64Builder, Int64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use std::sync::Arc;

/// One column of the results; an empty cell (a missing value: a metric that is not finite,
/// a joint a smaller robot does not have, a key a part does not sweep) is `None`.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    Int(Vec<Option<i64>>),
    Float(Vec<Option<f64>>),
    Bool(Vec<Option<bool>>),
    Text(Vec<Option<String>>),
}

impl Values {
    /// Field `j` of each row, read as `column`'s kind; a cell that is not of it is an
    /// error naming the column.
    fn read(column: &Column, j: usize, rows: &[csv::StringRecord]) -> Result<Self, String> {
        fn cells<T: std::str::FromStr>(
            c: &Column,
            j: usize,
            rows: &[csv::StringRecord],
        ) -> Result<Vec<Option<T>>, String> {
            rows.iter()
                .map(|r| match &r[j] {
                    "" => Ok(None),
                    cell => cell
                        .parse()
                        .map(Some)
                        .map_err(|_| format!("column {}: `{cell}` is not {:?}", c.name, c.kind)),
                })
                .collect()
        }
        Ok(match column.kind {
            Kind::Int => Self::Int(cells(column, j, rows)?),
            Kind::Float => Self::Float(cells(column, j, rows)?),
            Kind::Bool => Self::Bool(cells(column, j, rows)?),
            Kind::Text => Self::Text(
                rows.iter()
                    .map(|r| Some(r[j].to_string()).filter(|s| !s.is_empty()))
                    .collect(),
            ),
        })
    }

    /// Every column of `rows`, in the layout's order.
    pub(crate) fn read_all(
        layout: &Layout,
        rows: &[csv::StringRecord],
    ) -> Result<Vec<Self>, String> {
        (layout.columns.iter().enumerate())
            .map(|(j, c)| Self::read(c, j, rows))
            .collect()
    }

    /// Row `r` as a number; none if it is missing or the column does not hold numbers.
    pub fn number(&self, r: usize) -> Option<f64> {
        match self {
            Self::Int(v) => v[r].map(|i| i as f64),
            Self::Float(v) => v[r],
            Self::Bool(_) | Self::Text(_) => None,
        }
    }

    /// Row `r` as `results.csv` writes it; none if it is missing.
    pub fn text(&self, r: usize) -> Option<String> {
        match self {
            Self::Int(v) => v[r].map(|i| i.to_string()),
            // Finite numbers are written shortest-round-trip, so this is their text.
            Self::Float(v) => v[r].map(|x| match x.is_finite() {
                true => float(x),
                false => x.to_string(),
            }),
            Self::Bool(v) => v[r].map(|b| b.to_string()),
            Self::Text(v) => v[r].clone(),
        }
    }

    /// The column as an Arrow array of its kind; a missing value is null.
    fn array(&self) -> ArrayRef {
        match self {
            Self::Int(v) => {
                let mut b = Int64Builder::with_capacity(v.len());
                v.iter().for_each(|&x| b.append_option(x));
                Arc::new(b.finish())
            }
            Self::Float(v) => {
                let mut b = Float64Builder::with_capacity(v.len());
                v.iter().for_each(|&x| b.append_option(x));
                Arc::new(b.finish())
            }
            Self::Bool(v) => {
                let mut b = BooleanBuilder::with_capacity(v.len());
                v.iter().for_each(|&x| b.append_option(x));
                Arc::new(b.finish())
            }
            Self::Text(v) => {
                let mut b = StringBuilder::new();
                v.iter().for_each(|x| b.append_option(x.as_deref()));
                Arc::new(b.finish())
            }
        }
    }
}

/// Rows in a batch of the Parquet file.
const BATCH: usize = 1 << 16;

/// The Parquet file of these rows: one nullable column per layout column, Snappy pages.
/// It is a function of the CSV text and the column types alone. The rows are read into
/// columns a batch at a time, so that memory does not grow with them.
pub fn parquet(layout: &Layout, rows: &[csv::StringRecord]) -> Result<Vec<u8>, SweepError> {
    let kind_type = |k: Kind| match k {
        Kind::Int => DataType::Int64,
        Kind::Float => DataType::Float64,
        Kind::Bool => DataType::Boolean,
        Kind::Text => DataType::Utf8,
    };
    let schema = Arc::new(Schema::new(
        layout
            .columns
            .iter()
            .map(|c| Field::new(&c.name, kind_type(c.kind), true))
            .collect::<Vec<_>>(),
    ));
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .build();
    let fail = |e: &dyn std::fmt::Display| SweepError::Parquet(e.to_string());
    let mut out = Vec::new();
    let mut writer =
        ArrowWriter::try_new(&mut out, schema.clone(), Some(props)).map_err(|e| fail(&e))?;
    for batch in rows.chunks(BATCH) {
        let arrays = Values::read_all(layout, batch)
            .map_err(|e| fail(&e))?
            .iter()
            .map(Values::array)
            .collect();
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| fail(&e))?;
        writer.write(&batch).map_err(|e| fail(&e))?;
    }
    writer.close().map_err(|e| fail(&e))?;
    Ok(out)
}
