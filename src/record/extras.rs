//! Streams a recording has only when the scenario asks for what they show: the rotors as they
//! turn and the input they realise (with `[motors]`), and what the sensors measure (with
//! noisy, biased or delayed sensors).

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
}

impl Extras {
    pub fn new(scenario: &Scenario) -> Self {
        let count = scenario.controllers.len();
        let motors = !scenario.motors.is_ideal();
        let sensors = scenario.channels.values().any(|c| !c.sensor.is_ideal());
        Self {
            actual_rotors: motors.then(|| ScalarColumn::new(layout::ACTUAL_ROTORS.to_owned(), 4 * count)),
            realised: motors.then(|| PerChannel::from_fn(|c| ScalarColumn::new(layout::realised_input(c), count))),
            measured: sensors.then(|| PerChannel::from_fn(|c| ScalarColumn::new(layout::measured_output(c), count))),
        }
    }

    /// One row of each stream, NaN for a controller that has stopped.
    pub fn push(&mut self, frame: &Frame, time: i64, row: &mut Vec<f64>) {
        let active = |v: &crate::sim::ControllerFrame, value: f64| if v.active { value } else { f64::NAN };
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
    }

    /// Send what is buffered; returns how many numbers it held.
    pub fn send(&mut self, rec: &RecordingStream) -> RecordResult<u64> {
        let mut sent = 0;
        let columns = self
            .actual_rotors
            .iter_mut()
            .chain(self.realised.iter_mut().flat_map(|c| c.values_mut()))
            .chain(self.measured.iter_mut().flat_map(|c| c.values_mut()));
        for column in columns {
            sent += column.send(rec)?;
        }
        Ok(sent)
    }
}
