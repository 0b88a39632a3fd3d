//! What a recording has under `[position]`: the trajectory drawn once in the 3D scene (and its
//! waypoints), x, y and z of every vehicle against the trajectory's, and each vehicle's own roll
//! and pitch references, which its position loop sets.

use rerun::{Color, LineStrips3D, Points3D, Radius, RecordingStream, SeriesLines};

use super::RecordResult;
use super::columns::ScalarColumn;
use super::layout;
use super::style::colors;
use crate::channel::Channel;
use crate::scenario::Scenario;
use crate::sim::Frame;
use crate::trajectory::Trajectory;

/// Points drawn per second of the trajectory, and at most.
const DRAWN_PER_SECOND: f64 = 100.0;
const MOST_DRAWN: usize = 20_000;

/// The roll and pitch channels, whose references are each vehicle's under `[position]`.
const TILT: [Channel; 2] = [Channel::Roll, Channel::Pitch];

pub(super) struct Tracking {
    /// x, y, z: the trajectory's, then each vehicle's.
    axes: [ScalarColumn; 3],
    /// Roll's and pitch's references, one per vehicle.
    tilt: [ScalarColumn; 2],
}

impl Tracking {
    /// None without `[position]`; logs the static parts.
    pub fn new(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<Option<Self>> {
        let Some(position) = &scenario.position else {
            return Ok(None);
        };
        log_trajectory(rec, &position.trajectory, scenario.duration)?;
        let count = scenario.controllers.len();
        let (colors, names) = (colors(scenario), scenario.controllers.iter().map(|c| c.name.as_str()));
        let names: Vec<&str> = names.collect();
        for (k, axis) in layout::AXES.into_iter().enumerate() {
            rec.log_static(
                layout::position(k),
                &SeriesLines::new()
                    .with_colors(std::iter::once(super::style::REFERENCE).chain(colors.iter().copied()))
                    .with_names(std::iter::once(format!("{axis}_d")).chain(names.iter().map(|n| format!("{n} {axis}"))))
                    .with_widths(std::iter::once(1.0).chain(std::iter::repeat_n(1.5, count))),
            )?;
        }
        for channel in TILT {
            rec.log_static(
                layout::tilt_reference(channel),
                &SeriesLines::new()
                    .with_colors(colors.iter().map(|&c| super::style::shade(c, 0.5)))
                    .with_names(names.iter().map(|n| format!("{n} y_d")))
                    .with_widths([1.0]),
            )?;
        }
        Ok(Some(Self {
            axes: std::array::from_fn(|k| ScalarColumn::new(layout::position(k), 1 + count)),
            tilt: TILT.map(|c| ScalarColumn::new(layout::tilt_reference(c), count)),
        }))
    }

    /// One row of each plot, NaN for a vehicle that has stopped.
    pub fn push(&mut self, frame: &Frame, time: i64, row: &mut Vec<f64>) {
        let Some(trajectory) = &frame.trajectory else {
            return;
        };
        for (k, column) in self.axes.iter_mut().enumerate() {
            row.clear();
            row.push(trajectory[k].value);
            row.extend((0..frame.controllers.len()).map(|i| {
                if frame.shows_state(i) {
                    frame.controllers[i].state.position()[k]
                } else {
                    f64::NAN
                }
            }));
            column.push(time, row);
        }
        for (column, channel) in self.tilt.iter_mut().zip(TILT) {
            row.clear();
            row.extend((0..frame.controllers.len()).map(|i| {
                if frame.shows_state(i) {
                    frame.reference(i, channel).value
                } else {
                    f64::NAN
                }
            }));
            column.push(time, row);
        }
    }

    pub fn columns(&mut self) -> impl Iterator<Item = &mut ScalarColumn> {
        self.axes.iter_mut().chain(self.tilt.iter_mut())
    }
}

/// The trajectory over the run as a line, and its waypoints as points.
fn log_trajectory(rec: &RecordingStream, trajectory: &Trajectory, duration: f64) -> RecordResult<()> {
    let count = ((duration * DRAWN_PER_SECOND) as usize).clamp(2, MOST_DRAWN);
    let line = trajectory
        .polyline(duration, count)
        .into_iter()
        .map(|p| p.map(|v| v as f32));
    let grey = Color::from_unmultiplied_rgba(90, 90, 90, 200);
    rec.log_static(
        layout::TRAJECTORY,
        &LineStrips3D::new([line.collect::<Vec<_>>()])
            .with_colors([grey])
            .with_radii([Radius::new_ui_points(1.0)])
            .with_labels(["p_d(t)"]),
    )?;
    if let Trajectory::Waypoints(spline) = trajectory {
        let points = spline.points().iter().map(|p| p.map(|v| v as f32));
        rec.log_static(
            layout::WAYPOINTS,
            &Points3D::new(points)
                .with_colors([grey])
                .with_radii([Radius::new_ui_points(3.0)]),
        )?;
    }
    Ok(())
}
