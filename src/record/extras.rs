//! Streams a recording has only when the scenario asks for what they show: the rotors as they
//! turn and the input they realise (with `[motors]`), and what the sensors measure (with
//! noisy, biased or delayed sensors), and what safety filters do (with a `safety_filter`).

use rerun::RecordingStream;

use super::RecordResult;
use super::columns::ScalarColumn;
use super::layout;
use crate::channel::PerChannel;
use crate::scenario::Scenario;
use crate::sim::Frame;

pub(super) struct Extras {
    actual_rotors: Option<ScalarColumn>,
    realised: Option<PerChannel<ScalarColumn>>,
    measured: Option<PerChannel<ScalarColumn>>,
    /// The controllers with a safety filter, by index; their nominal commands and h_lo, h_hi.
    filtered: Vec<usize>,
    nominal: Option<PerChannel<ScalarColumn>>,
    safety: Option<PerChannel<ScalarColumn>>,
}

impl Extras {
    pub fn new(scenario: &Scenario) -> Self {
        let count = scenario.controllers.len();
        let motors = !scenario.motors.is_ideal();
        let sensors = scenario.channels.values().any(|c| !c.sensor.is_ideal());
        let filtered = layout::filtered(scenario);
        Self {
            actual_rotors: motors.then(|| ScalarColumn::new(layout::ACTUAL_ROTORS.to_owned(), 4 * count)),
            realised: motors.then(|| PerChannel::from_fn(|c| ScalarColumn::new(layout::realised_input(c), count))),
            measured: sensors.then(|| PerChannel::from_fn(|c| ScalarColumn::new(layout::measured_output(c), count))),
            nominal: (!filtered.is_empty())
                .then(|| PerChannel::from_fn(|c| ScalarColumn::new(layout::nominal_input(c), filtered.len()))),
            safety: (!filtered.is_empty())
                .then(|| PerChannel::from_fn(|c| ScalarColumn::new(layout::safety(c), 2 * filtered.len()))),
            filtered,
        }
    }

    /// One row of each stream, NaN for a controller that has stopped.
    pub fn push(&mut self, frame: &Frame, time: i64, row: &mut Vec<f64>) {
        let active = |v: &crate::sim::VehicleFrame, value: f64| if v.active { value } else { f64::NAN };
        if let Some(column) = &mut self.actual_rotors {
            row.clear();
            for v in &frame.controllers {
                row.extend(v.actual_rotor_speeds.map(|w| active(v, w)));
            }
            column.push(time, row);
        }
        if let Some(columns) = &mut self.realised {
            for (channel, column) in columns.iter_mut() {
                row.clear();
                row.extend(frame.controllers.iter().map(|v| active(v, v.realised.channel(channel))));
                column.push(time, row);
            }
        }
        if let Some(columns) = &mut self.measured {
            for (channel, column) in columns.iter_mut() {
                row.clear();
                row.extend(frame.controllers.iter().map(|v| active(v, v.measured[channel][0])));
                column.push(time, row);
            }
        }
        let filterings = || {
            self.filtered
                .iter()
                .map(|&i| &frame.controllers[i])
                .map(|v| v.filter.filter(|_| v.active))
        };
        if let Some(columns) = &mut self.nominal {
            for (channel, column) in columns.iter_mut() {
                row.clear();
                row.extend(filterings().map(|f| f.map_or(f64::NAN, |f| f.nominal.channel(channel))));
                column.push(time, row);
            }
        }
        if let Some(columns) = &mut self.safety {
            for (channel, column) in columns.iter_mut() {
                row.clear();
                row.extend(filterings().flat_map(|f| f.map_or([f64::NAN; 2], |f| f.barrier_functions[channel])));
                column.push(time, row);
            }
        }
    }

    /// Send what is buffered; returns how many numbers it held.
    pub fn send(&mut self, rec: &RecordingStream) -> RecordResult<u64> {
        let mut sent = 0;
        let columns = self
            .actual_rotors
            .iter_mut()
            .chain(self.realised.iter_mut().flat_map(|c| c.values_mut()))
            .chain(self.measured.iter_mut().flat_map(|c| c.values_mut()))
            .chain(self.nominal.iter_mut().flat_map(|c| c.values_mut()))
            .chain(self.safety.iter_mut().flat_map(|c| c.values_mut()));
        for column in columns {
            sent += column.send(rec)?;
        }
        Ok(sent)
    }
}
