//! What a controller flying above the wrench commanded, at its own level: the rates or angles
//! its inner loop tracks, per attitude channel (`plots/{channel}/command`). The level is the
//! controller's choice at each sample, so the entity appears at the first frame that has one: a
//! recording of wrench-level controllers only (the paper's) has none.

use rerun::{Color, RecordingStream, SeriesLines};

use super::RecordResult;
use super::columns::ScalarColumn;
use super::layout;
use crate::channel::Channel;
use crate::control::{Command, Level};
use crate::scenario::Scenario;
use crate::sim::{Frame, VehicleFrame};

pub(super) struct LevelCommands {
    names: Vec<String>,
    colors: Vec<Color>,
    /// Per attitude channel, once a controller has commanded rates or angles.
    columns: Option<[ScalarColumn; 3]>,
    styled: bool,
}

impl LevelCommands {
    pub fn new(scenario: &Scenario, colors: Vec<Color>) -> Self {
        Self {
            names: scenario.controllers.iter().map(|c| c.name.clone()).collect(),
            colors,
            columns: None,
            styled: false,
        }
    }

    /// One row per attitude channel: each controller's commanded rate (rad/s) or angle (rad),
    /// NaN for one that commands neither or has stopped.
    pub fn push(&mut self, frame: &Frame, time: i64, row: &mut Vec<f64>) {
        let wanted = |v: &VehicleFrame| wanted(&v.level_command).filter(|_| v.active);
        if self.columns.is_none() {
            if !frame.controllers.iter().any(|v| wanted(v).is_some()) {
                return;
            }
            let count = frame.controllers.len();
            self.columns = Some(Channel::ATTITUDE.map(|c| ScalarColumn::new(layout::level_command(c), count)));
        }
        for (k, column) in self.columns.iter_mut().flatten().enumerate() {
            row.clear();
            row.extend(frame.controllers.iter().map(|v| wanted(v).map_or(f64::NAN, |w| w[k])));
            column.push(time, row);
        }
    }

    /// Send what is buffered (styling the series the first time); returns how many numbers it held.
    pub fn send(&mut self, rec: &RecordingStream) -> RecordResult<u64> {
        let Some(columns) = &mut self.columns else {
            return Ok(0);
        };
        if !self.styled {
            self.styled = true;
            for channel in Channel::ATTITUDE {
                rec.log_static(
                    layout::level_command(channel),
                    &SeriesLines::new()
                        .with_colors(self.colors.iter().copied())
                        .with_names(self.names.iter().map(|n| format!("{n} commanded")))
                        .with_widths([1.5]),
                )?;
            }
        }
        let mut sent = 0;
        for column in columns {
            sent += column.send(rec)?;
        }
        Ok(sent)
    }
}

/// The rates or angles a command asks of roll, pitch and yaw, if it is at one of those levels.
fn wanted(command: &Command) -> Option<[f64; 3]> {
    let spec = Level::of(command).spec();
    let [_, a, b, c] = (spec.numbers_of)(command)?;
    spec.tracked.then_some([a, b, c])
}
