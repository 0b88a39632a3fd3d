//! A run's time series, one row per frame, gathered in Rust and handed to pyarrow whole, through
//! Arrow's C data interface (the columns' memory is handed over, not copied).

use std::sync::Arc;

use arrow_array::types::UInt16Type;
use arrow_array::{Array, ArrayRef, DictionaryArray, Float64Array, RecordBatch, StringArray, UInt16Array};
use arrow_schema::{ArrowError, DataType, Field, Schema};
use quadviz_core::channel::Channel;
use quadviz_core::scenario::Scenario;
use quadviz_core::sim::Frame;

/// The columns per controller and channel, after which comes `sigma` where it is declared.
const COLUMNS: [&str; 6] = ["y", "y_d", "eta1", "input", "lower", "upper"];

/// Every column of a run, by key (`t`, `<controller>/<channel>/<column>`).
pub struct Series {
    keys: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// Per controller: the slot of its `sigma` signal, if it declares one.
    sigma: Vec<Option<usize>>,
}

impl Series {
    pub fn new(scenario: &Scenario) -> Self {
        let sigma: Vec<Option<usize>> = scenario
            .controllers
            .iter()
            .map(|spec| spec.design.build().signals().iter().position(|s| s.name == "sigma"))
            .collect();
        let mut keys = vec!["t".to_owned()];
        for (spec, sigma) in scenario.controllers.iter().zip(&sigma) {
            for channel in Channel::ALL {
                let names = COLUMNS.iter().copied().chain(sigma.map(|_| "sigma"));
                keys.extend(names.map(|column| format!("{}/{}/{column}", spec.name, channel.name())));
            }
        }
        let rows = usize::try_from(scenario.steps).map_or(0, |s| s.saturating_add(1));
        let columns = keys.iter().map(|_| Vec::with_capacity(rows)).collect();
        Self { keys, columns, sigma }
    }

    /// Append one frame's row.
    pub fn observe(&mut self, frame: &Frame) {
        let mut columns = self.columns.iter_mut();
        let mut push = |value: f64| {
            if let Some(column) = columns.next() {
                column.push(value);
            }
        };
        push(frame.time);
        for (i, (vehicle, sigma)) in frame.controllers.iter().zip(&self.sigma).enumerate() {
            for channel in Channel::ALL {
                let y = vehicle.state.output(channel);
                let y_d = frame.reference(i, channel).value;
                let corridor = &frame.corridors[channel];
                let keep = |value: f64, shown: bool| if shown { value } else { f64::NAN };
                let state = frame.shows_state(i);
                let row = [
                    keep(y, state),
                    keep(y_d, state),
                    keep(y - y_d, state),
                    keep(vehicle.command.channel(channel), vehicle.active),
                    keep(corridor.lower, state),
                    keep(corridor.upper, state),
                ];
                row.into_iter().for_each(&mut push);
                if let Some(slot) = sigma {
                    let value = vehicle.signals[channel][*slot];
                    push(if vehicle.active { value } else { f64::NAN });
                }
            }
        }
    }

    /// The columns as one batch: `t` (s), then `<controller>/<channel>/<column>` in the channel's
    /// unit (rad, or m for altitude; the input in N or N·m), NaN once a controller has stopped
    /// (its state at the step it stopped is kept, as [`Frame::shows_state`] says).
    pub fn into_batch(self) -> Result<RecordBatch, ArrowError> {
        let fields: Vec<Field> = self
            .keys
            .iter()
            .map(|key| Field::new(key, DataType::Float64, false))
            .collect();
        let columns: Vec<ArrayRef> = self
            .columns
            .into_iter()
            .map(|column| Arc::new(Float64Array::from(column)) as ArrayRef)
            .collect();
        RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)
    }
}

/// `wide`'s columns long: one row per frame and column, with `controller`, `channel` and
/// `signal` (dictionary-encoded, so that polars and pandas read them as categories), `t` (s)
/// and `value` (the column's unit), frame by frame within each column, the columns in `wide`'s
/// order. The form to filter and group by controller, channel or signal.
pub fn long(wide: &RecordBatch) -> Result<RecordBatch, ArrowError> {
    let schema = wide.schema();
    let t = wide
        .column(0)
        .as_any()
        .downcast_ref::<Float64Array>()
        .ok_or_else(|| ArrowError::SchemaError("the series' first column is not t".into()))?;
    let frames = wide.num_rows();
    let mut names: [Vec<String>; 3] = Default::default();
    let mut keys: [Vec<u16>; 3] = Default::default();
    let mut times = Vec::with_capacity(frames * (wide.num_columns() - 1));
    let mut values = Vec::with_capacity(times.capacity());
    for (field, column) in schema.fields().iter().zip(wide.columns()).skip(1) {
        // `<controller>/<channel>/<signal>`: a controller's name may hold '/', the others not.
        let mut parts = field.name().rsplitn(3, '/');
        let (signal, channel, controller) = (parts.next(), parts.next(), parts.next());
        let (Some(signal), Some(channel), Some(controller)) = (signal, channel, controller) else {
            return Err(ArrowError::SchemaError(format!(
                "column {:?} is not controller/channel/signal",
                field.name()
            )));
        };
        for (k, part) in [controller, channel, signal].into_iter().enumerate() {
            let key = match names[k].iter().position(|n| n == part) {
                Some(key) => key,
                None => {
                    names[k].push(part.to_owned());
                    names[k].len() - 1
                }
            };
            let key = u16::try_from(key).map_err(|_| ArrowError::SchemaError("too many names".into()))?;
            keys[k].extend(std::iter::repeat_n(key, frames));
        }
        let column = column
            .as_any()
            .downcast_ref::<Float64Array>()
            .ok_or_else(|| ArrowError::SchemaError(format!("column {:?} is not f64", field.name())))?;
        times.extend_from_slice(t.values());
        values.extend_from_slice(column.values());
    }
    let categories = ["controller", "channel", "signal"];
    let mut fields = Vec::new();
    let mut columns: Vec<ArrayRef> = Vec::new();
    for ((name, keys), values) in categories.into_iter().zip(keys).zip(names) {
        let dictionary = DictionaryArray::<UInt16Type>::try_new(
            UInt16Array::from(keys),
            std::sync::Arc::new(StringArray::from(values)),
        )?;
        fields.push(Field::new(name, dictionary.data_type().clone(), false));
        columns.push(Arc::new(dictionary));
    }
    fields.push(Field::new("t", DataType::Float64, false));
    columns.push(Arc::new(Float64Array::from(times)));
    fields.push(Field::new("value", DataType::Float64, false));
    columns.push(Arc::new(Float64Array::from(values)));
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)
}
