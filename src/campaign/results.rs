//! The results file's rows: one per run × controller × channel, as Arrow batches for Parquet
//! (`writer` writes them), and read back, batch by batch, to merge shards.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::provenance::Provenance;
use super::runs::RunResult;
use super::spec::Campaign;
use crate::channel::Channel;

/// One run × controller × channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub run: u64,
    pub seed: u64,
    /// One per varied column, in the campaign's order.
    pub values: Vec<f64>,
    pub controller: String,
    pub law: String,
    pub channel: String,
    /// Why the run's scenario was rejected; then every metric is none.
    pub rejected: Option<String>,
    pub metrics: Option<Metrics>,
}

/// A channel's summary figures in a row (units as in the run summary).
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    pub max_abs_output: f64,
    pub constraint_held: bool,
    pub margin: f64,
    pub time_outside_constraint: f64,
    pub max_abs_error: f64,
    pub reaching_time: Option<f64>,
    pub reaching_bound: Option<f64>,
    pub settling_time: Option<f64>,
    pub rms_error: f64,
    pub chattering: f64,
    pub steady_chattering: f64,
    pub fault: Option<String>,
    pub fault_time: Option<f64>,
}

/// The rows of one run, in controller then channel order.
pub fn rows(campaign: &Campaign, result: &RunResult) -> Vec<Row> {
    let spec = &result.spec;
    let mut rows = Vec::with_capacity(campaign.base.controllers.len() * 4);
    for (i, controller) in campaign.base.controllers.iter().enumerate() {
        for channel in Channel::ALL {
            let metrics = result.outcome.as_ref().ok().map(|summary| {
                let c = &summary.controllers[i];
                let m = &c.channels[channel];
                Metrics {
                    max_abs_output: m.max_abs_output,
                    constraint_held: m.constraint_held,
                    margin: m.margin,
                    time_outside_constraint: m.time_outside_constraint,
                    max_abs_error: m.max_abs_error,
                    reaching_time: m.reaching_time,
                    reaching_bound: m.reaching_bound,
                    settling_time: m.settling_time,
                    rms_error: m.rms_error,
                    chattering: m.chattering,
                    steady_chattering: m.steady_chattering,
                    fault: c.fault.as_ref().map(|f| f.cause.clone()),
                    fault_time: c.fault.as_ref().map(|f| f.time),
                }
            });
            rows.push(Row {
                run: spec.index,
                seed: spec.seed,
                values: spec.values.clone(),
                controller: controller.name.clone(),
                law: controller.design.build().law().to_owned(),
                channel: channel.name().to_owned(),
                rejected: result.outcome.as_ref().err().cloned(),
                metrics,
            });
        }
    }
    rows
}

/// The metric columns after the varied ones: (name, type).
const METRICS: [(&str, DataType); 13] = [
    ("max_abs_output", DataType::Float64),
    ("constraint_held", DataType::Boolean),
    ("margin", DataType::Float64),
    ("time_outside_constraint", DataType::Float64),
    ("max_abs_error", DataType::Float64),
    ("reaching_time", DataType::Float64),
    ("reaching_bound", DataType::Float64),
    ("settling_time", DataType::Float64),
    ("rms_error", DataType::Float64),
    ("chattering", DataType::Float64),
    ("steady_chattering", DataType::Float64),
    ("fault", DataType::Utf8),
    ("fault_time", DataType::Float64),
];

/// The schema: run, seed, the varied columns, controller, law, channel, rejected, the metrics.
pub fn schema(columns: &[String]) -> SchemaRef {
    let mut fields = vec![
        Field::new("run", DataType::UInt64, false),
        Field::new("seed", DataType::UInt64, false),
    ];
    fields.extend(columns.iter().map(|c| Field::new(c, DataType::Float64, false)));
    for name in ["controller", "law", "channel"] {
        fields.push(Field::new(name, DataType::Utf8, false));
    }
    fields.push(Field::new("rejected", DataType::Utf8, true));
    fields.extend(METRICS.iter().map(|(name, ty)| Field::new(*name, ty.clone(), true)));
    Arc::new(Schema::new(fields))
}

pub(super) fn batch(schema: &SchemaRef, columns: usize, rows: &[Row]) -> parquet::errors::Result<RecordBatch> {
    let mut run = UInt64Builder::new();
    let mut seed = UInt64Builder::new();
    let mut values: Vec<Float64Builder> = (0..columns).map(|_| Float64Builder::new()).collect();
    let [mut controller, mut law, mut channel, mut rejected, mut fault] = std::array::from_fn(|_| StringBuilder::new());
    let mut held = BooleanBuilder::new();
    let mut floats: Vec<Float64Builder> = (0..10).map(|_| Float64Builder::new()).collect();
    let mut fault_time = Float64Builder::new();
    for row in rows {
        run.append_value(row.run);
        seed.append_value(row.seed);
        for (builder, value) in values.iter_mut().zip(&row.values) {
            builder.append_value(*value);
        }
        controller.append_value(&row.controller);
        law.append_value(&row.law);
        channel.append_value(&row.channel);
        rejected.append_option(row.rejected.as_deref());
        let m = row.metrics.as_ref();
        held.append_option(m.map(|m| m.constraint_held));
        let numbers = m.map(|m| {
            [
                Some(m.max_abs_output),
                Some(m.margin),
                Some(m.time_outside_constraint),
                Some(m.max_abs_error),
                m.reaching_time,
                m.reaching_bound,
                m.settling_time,
                Some(m.rms_error),
                Some(m.chattering),
                Some(m.steady_chattering),
            ]
        });
        for (k, builder) in floats.iter_mut().enumerate() {
            builder.append_option(numbers.and_then(|n| n[k]));
        }
        fault.append_option(m.and_then(|m| m.fault.as_deref()));
        fault_time.append_option(m.and_then(|m| m.fault_time));
    }
    let mut arrays: Vec<ArrayRef> = vec![Arc::new(run.finish()), Arc::new(seed.finish())];
    arrays.extend(values.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
    for b in [&mut controller, &mut law, &mut channel, &mut rejected] {
        arrays.push(Arc::new(b.finish()));
    }
    let mut floats = floats.into_iter().map(|mut b| Arc::new(b.finish()) as ArrayRef);
    let mut next = || floats.next().expect("ten float columns, in METRICS order");
    arrays.push(next()); // max_abs_output
    arrays.push(Arc::new(held.finish()));
    arrays.extend((0..9).map(|_| next()));
    arrays.push(Arc::new(fault.finish()));
    arrays.push(Arc::new(fault_time.finish()));
    Ok(RecordBatch::try_new(schema.clone(), arrays)?)
}

/// A results file opened for reading: what it holds, and its rows batch by batch.
pub struct ResultsReader {
    pub provenance: Option<Provenance>,
    /// The names of the varied columns.
    pub columns: Vec<String>,
    batches: parquet::arrow::arrow_reader::ParquetRecordBatchReader,
    path: PathBuf,
}

impl ResultsReader {
    pub fn open(path: &Path) -> parquet::errors::Result<Self> {
        let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path)?)?;
        let not_ours =
            || parquet::errors::ParquetError::General(format!("{}: not a quadviz results file", path.display()));
        let names: Vec<String> = builder.schema().fields().iter().map(|f| f.name().clone()).collect();
        let varied = names.len().checked_sub(2 + 4 + METRICS.len()).ok_or_else(not_ours)?;
        if names[..2] != ["run", "seed"] || names[2 + varied] != "controller" {
            return Err(not_ours());
        }
        let provenance = Provenance::of(builder.metadata().file_metadata(), path)?;
        Ok(Self {
            provenance,
            columns: names[2..2 + varied].to_vec(),
            batches: builder.build()?,
            path: path.to_owned(),
        })
    }

    /// The next batch of rows; none at the end.
    pub fn next_rows(&mut self) -> parquet::errors::Result<Option<Vec<Row>>> {
        match self.batches.next() {
            Some(batch) => rows_of(&batch?, self.columns.len(), &self.path).map(Some),
            None => Ok(None),
        }
    }
}

/// Every row of a results file, and the names of its varied columns.
pub fn read(path: &Path) -> parquet::errors::Result<(Vec<String>, Vec<Row>)> {
    let mut reader = ResultsReader::open(path)?;
    let mut rows = Vec::new();
    while let Some(batch) = reader.next_rows()? {
        rows.extend(batch);
    }
    Ok((reader.columns, rows))
}

/// The rows of one record batch with `varied` varied columns.
fn rows_of(batch: &RecordBatch, varied: usize, path: &Path) -> parquet::errors::Result<Vec<Row>> {
    let mut rows = Vec::with_capacity(batch.num_rows());
    let column = |i: usize| batch.column(i).clone();
    let u64s = |i| column(i).as_any().downcast_ref::<UInt64Array>().cloned();
    let f64s = |i| column(i).as_any().downcast_ref::<Float64Array>().cloned();
    let strs = |i| column(i).as_any().downcast_ref::<StringArray>().cloned();
    let bad = || parquet::errors::ParquetError::General(format!("{}: not a quadviz results file", path.display()));
    let (run, seed) = (u64s(0).ok_or_else(bad)?, u64s(1).ok_or_else(bad)?);
    let values: Vec<Float64Array> = (2..2 + varied).map(f64s).collect::<Option<_>>().ok_or_else(bad)?;
    let base = 2 + varied;
    let [controller, law, channel, rejected] = [0, 1, 2, 3].map(|k| strs(base + k));
    let (controller, law, channel, rejected) = (
        controller.ok_or_else(bad)?,
        law.ok_or_else(bad)?,
        channel.ok_or_else(bad)?,
        rejected.ok_or_else(bad)?,
    );
    let m = base + 4;
    let f = |k: usize| f64s(m + k).ok_or_else(bad);
    let (max_abs_output, margin, outside, max_abs_error) = (f(0)?, f(2)?, f(3)?, f(4)?);
    let (reaching_time, reaching_bound, settling_time, rms) = (f(5)?, f(6)?, f(7)?, f(8)?);
    let (chattering, steady, fault_time) = (f(9)?, f(10)?, f(12)?);
    let held = column(m + 1)
        .as_any()
        .downcast_ref::<BooleanArray>()
        .cloned()
        .ok_or_else(bad)?;
    let fault = strs(m + 11).ok_or_else(bad)?;
    let opt = |a: &Float64Array, i: usize| (!a.is_null(i)).then(|| a.value(i));
    let text = |a: &StringArray, i: usize| (!a.is_null(i)).then(|| a.value(i).to_owned());
    for i in 0..batch.num_rows() {
        rows.push(Row {
            run: run.value(i),
            seed: seed.value(i),
            values: values.iter().map(|a| a.value(i)).collect(),
            controller: controller.value(i).to_owned(),
            law: law.value(i).to_owned(),
            channel: channel.value(i).to_owned(),
            rejected: text(&rejected, i),
            metrics: (!held.is_null(i)).then(|| Metrics {
                max_abs_output: max_abs_output.value(i),
                constraint_held: held.value(i),
                margin: margin.value(i),
                time_outside_constraint: outside.value(i),
                max_abs_error: max_abs_error.value(i),
                reaching_time: opt(&reaching_time, i),
                reaching_bound: opt(&reaching_bound, i),
                settling_time: opt(&settling_time, i),
                rms_error: rms.value(i),
                chattering: chattering.value(i),
                steady_chattering: steady.value(i),
                fault: text(&fault, i),
                fault_time: opt(&fault_time, i),
            }),
        });
    }
    Ok(rows)
}
