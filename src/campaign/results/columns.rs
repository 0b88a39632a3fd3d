//! The results file's columns, defined once in [`COLUMNS`]: how each holds its values in Arrow,
//! and reaches them in a [`Row`].

use std::sync::Arc;

use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};

use super::{Metrics, Row};
use crate::channel::Channel;
use crate::control::Law;

/// A law by the name the file holds (the scenario file's own name for it).
fn law_named(name: &str) -> Result<Law, String> {
    use serde::de::value::{Error, StrDeserializer};
    serde::Deserialize::deserialize(StrDeserializer::<Error>::new(name)).map_err(|e| format!("its law {name:?}: {e}"))
}

/// A channel by its name.
fn channel_named(name: &str) -> Result<Channel, String> {
    let names = Channel::ALL.map(Channel::name).join(", ");
    Channel::ALL
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| format!("its channel {name:?} is none of {names}"))
}

/// How a results column holds its values and reaches them in a [`Row`]: how to get a row's value
/// (none: a null), and how to set one back into a row (a null leaves the row as [`blank`] has it).
#[derive(Clone, Copy)]
enum Access {
    U64(fn(&Row) -> u64, fn(&mut Row, u64)),
    /// Varied column k: `values[k]`.
    Varied(usize),
    F64(fn(&Row) -> Option<f64>, fn(&mut Row, f64)),
    Bool(fn(&Row) -> Option<bool>, fn(&mut Row, bool)),
    /// Text; setting it fails for a text the row cannot hold.
    Str(fn(&Row) -> Option<&str>, fn(&mut Row, &str) -> Result<(), String>),
}

/// One column of the results file.
#[derive(Clone, Copy)]
pub(in crate::campaign) struct Column<'a> {
    pub name: &'a str,
    nullable: bool,
    access: Access,
}

const fn column(name: &'static str, nullable: bool, access: Access) -> Column<'static> {
    Column { name, nullable, access }
}

/// The row's metrics, to set one of them (a row with a metric has them all).
fn metrics(row: &mut Row) -> &mut Metrics {
    row.metrics.get_or_insert_with(Metrics::unread)
}

/// A metric column, named as its [`Metrics`] field: a number, an optional number (`option`), a
/// flag or a text; null for a rejected run.
macro_rules! metric {
    (f64 $field:ident) => {
        column(
            stringify!($field),
            true,
            Access::F64(|r| Some(r.metrics.as_ref()?.$field), |r, v| metrics(r).$field = v),
        )
    };
    (option $field:ident) => {
        column(
            stringify!($field),
            true,
            Access::F64(|r| r.metrics.as_ref()?.$field, |r, v| metrics(r).$field = Some(v)),
        )
    };
    (bool $field:ident) => {
        column(
            stringify!($field),
            true,
            Access::Bool(|r| Some(r.metrics.as_ref()?.$field), |r, v| metrics(r).$field = v),
        )
    };
    (text $field:ident) => {
        column(
            stringify!($field),
            true,
            Access::Str(
                |r| r.metrics.as_ref()?.$field.as_deref(),
                |r, v| {
                    metrics(r).$field = Some(v.to_owned());
                    Ok(())
                },
            ),
        )
    };
}

/// Where the varied columns go in [`COLUMNS`]: after run and seed.
pub(in crate::campaign) const VARIED_AT: usize = 2;

/// Every column of the results file but the varied ones, which go at [`VARIED_AT`], named by
/// their field (`Campaign::columns`), one f64 each.
pub(in crate::campaign) static COLUMNS: [Column; 25] = [
    column("run", false, Access::U64(|r| r.run, |r, v| r.run = v)),
    column("seed", false, Access::U64(|r| r.seed, |r, v| r.seed = v)),
    column(
        "controller",
        false,
        Access::Str(
            |r| Some(&r.controller),
            |r, v| {
                r.controller = v.to_owned();
                Ok(())
            },
        ),
    ),
    column(
        "law",
        false,
        Access::Str(|r| Some(r.law.name()), |r, v| law_named(v).map(|law| r.law = law)),
    ),
    column(
        "channel",
        false,
        Access::Str(
            |r| Some(r.channel.name()),
            |r, v| channel_named(v).map(|channel| r.channel = channel),
        ),
    ),
    column(
        "rejected",
        true,
        Access::Str(
            |r| r.rejected.as_deref(),
            |r, v| {
                r.rejected = Some(v.to_owned());
                Ok(())
            },
        ),
    ),
    metric!(f64 max_abs_output),
    metric!(bool constraint_held),
    metric!(f64 margin),
    metric!(f64 time_outside_constraint),
    metric!(f64 max_abs_error),
    metric!(option reaching_time),
    metric!(option reaching_bound),
    metric!(option settling_time),
    metric!(f64 rms_error),
    metric!(f64 chattering),
    metric!(f64 steady_chattering),
    metric!(text fault),
    metric!(option fault_time),
    metric!(option filter_changed),
    metric!(option filter_infeasible),
    metric!(option filter_mean_change),
    metric!(option position_rms_error),
    metric!(option position_max_error),
    metric!(option box_margin),
];

/// The columns of a file with these varied columns, in order.
pub(in crate::campaign) fn layout(varied: &[String]) -> Vec<Column<'_>> {
    let varied = varied.iter().enumerate().map(|(k, name)| Column {
        name,
        nullable: false,
        access: Access::Varied(k),
    });
    let (before, after) = COLUMNS.split_at(VARIED_AT);
    before
        .iter()
        .copied()
        .chain(varied)
        .chain(after.iter().copied())
        .collect()
}

/// A row with `varied` values and nothing set: what the reader sets a file's values into.
pub(in crate::campaign) fn blank(varied: usize) -> Row {
    Row {
        run: 0,
        seed: 0,
        values: vec![0.0; varied],
        controller: String::new(),
        // Both set from every row of a file (they may not be null).
        law: Law::Smc,
        channel: Channel::Roll,
        rejected: None,
        metrics: None,
    }
}

impl Column<'_> {
    pub(in crate::campaign) fn data_type(&self) -> DataType {
        match self.access {
            Access::U64(..) => DataType::UInt64,
            Access::Varied(_) | Access::F64(..) => DataType::Float64,
            Access::Bool(..) => DataType::Boolean,
            Access::Str(..) => DataType::Utf8,
        }
    }

    /// This column of `rows`.
    fn array(&self, rows: &[Row]) -> ArrayRef {
        match self.access {
            Access::U64(get, _) => Arc::new(UInt64Array::from_iter_values(rows.iter().map(get))),
            Access::Varied(k) => Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.values[k]))),
            Access::F64(get, _) => Arc::new(
                rows.iter()
                    .map(|r| get(r).filter(|v| v.is_finite()))
                    .collect::<Float64Array>(),
            ),
            Access::Bool(get, _) => Arc::new(rows.iter().map(get).collect::<BooleanArray>()),
            Access::Str(get, _) => Arc::new(rows.iter().map(get).collect::<StringArray>()),
        }
    }

    /// Set this column's values, from `array`, into `rows`; or say why it is not this column.
    pub(in crate::campaign) fn read(&self, array: &dyn Array, rows: &mut [Row]) -> Result<(), String> {
        if !self.nullable && array.null_count() > 0 {
            return Err(format!("its column {} has nulls", self.name));
        }
        let name = self.name;
        match self.access {
            Access::U64(_, set) => values::<UInt64Array, _>(array, rows, name)?.for_each(|(r, v)| set(r, v)),
            Access::Varied(k) => values::<Float64Array, _>(array, rows, name)?.for_each(|(r, v)| r.values[k] = v),
            Access::F64(_, set) => values::<Float64Array, _>(array, rows, name)?.for_each(|(r, v)| set(r, v)),
            Access::Bool(_, set) => values::<BooleanArray, _>(array, rows, name)?.for_each(|(r, v)| set(r, v)),
            Access::Str(_, set) => values::<StringArray, _>(array, rows, name)?.try_for_each(|(r, v)| set(r, v))?,
        }
        Ok(())
    }
}

/// The values of `array`, a column `name` of type `A`, each with its row; the nulls left out.
fn values<'a, 'r, A, V>(
    array: &'a dyn Array,
    rows: &'r mut [Row],
    name: &str,
) -> Result<impl Iterator<Item = (&'r mut Row, V)>, String>
where
    A: Array + 'static,
    &'a A: IntoIterator<Item = Option<V>>,
{
    let typed = array
        .as_any()
        .downcast_ref::<A>()
        .ok_or_else(|| format!("its column {name} is of type {}", array.data_type()))?;
    Ok(rows
        .iter_mut()
        .zip(typed)
        .filter_map(|(row, value)| Some((row, value?))))
}

/// The schema: run, seed, the varied columns, controller, law, channel, rejected, the metrics.
pub fn schema(varied: &[String]) -> SchemaRef {
    let fields: Vec<Field> = layout(varied)
        .iter()
        .map(|c| Field::new(c.name, c.data_type(), c.nullable))
        .collect();
    Arc::new(Schema::new(fields))
}

pub(in crate::campaign) fn batch(
    schema: &SchemaRef,
    varied: &[String],
    rows: &[Row],
) -> parquet::errors::Result<RecordBatch> {
    let arrays = layout(varied).iter().map(|c| c.array(rows)).collect();
    Ok(RecordBatch::try_new(schema.clone(), arrays)?)
}
