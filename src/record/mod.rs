//! The recorder: turns [`Frame`]s into Rerun data, buffering them into columns and sending each
//! block with `send_columns` (one `log` call per scalar costs ~3 µs; columns cost ~0.1 µs).

mod airframe;
mod blueprint;
pub mod layout;

pub use blueprint::blueprint;

use std::collections::VecDeque;

use nalgebra::UnitQuaternion;
use rerun::{
    Color, LineStrips3D, Quaternion, RecordingStream, Scalars, SeriesLines, TextLog, TimeColumn, Transform3D,
    ViewCoordinates,
};

use crate::channel::Channel;
use crate::model;
use crate::scenario::{HorizontalDisplay, Scenario};
use crate::sim::{Frame, Release};
use layout::Quantity;

/// The timeline every stream is logged on, in seconds of simulated time.
pub const TIMELINE: &str = "sim_time";

/// Rows buffered per series before a block is sent.
pub const DEFAULT_FLUSH_ROWS: usize = 2000;

/// Rate at which each vehicle's trail is updated, Hz.
const TRAIL_RATE: f64 = 10.0;

type RecordResult<T> = Result<T, rerun::RecordingStreamError>;

fn nanos(time: f64) -> i64 {
    (time * 1e9).round() as i64
}

/// One entity's scalar columns: `width` values per row.
struct ScalarColumn {
    entity: String,
    width: usize,
    times: Vec<i64>,
    values: Vec<f64>,
}

impl ScalarColumn {
    fn new(entity: String, width: usize) -> Self {
        Self {
            entity,
            width,
            times: Vec::new(),
            values: Vec::new(),
        }
    }

    fn push(&mut self, time: i64, values: &[f64]) {
        debug_assert_eq!(values.len(), self.width);
        self.times.push(time);
        self.values.extend_from_slice(values);
    }

    fn send(&mut self, rec: &RecordingStream) -> RecordResult<()> {
        if self.times.is_empty() {
            return Ok(());
        }
        let rows = self.times.len();
        let times = TimeColumn::new_duration_nanos(TIMELINE, self.times.drain(..));
        let scalars = Scalars::new(self.values.drain(..)).columns(std::iter::repeat_n(self.width, rows))?;
        rec.send_columns(self.entity.as_str(), [times], scalars)
    }
}

/// One entity's pose columns.
struct PoseColumn {
    entity: String,
    times: Vec<i64>,
    translations: Vec<[f32; 3]>,
    rotations: Vec<Quaternion>,
}

impl PoseColumn {
    fn new(entity: String) -> Self {
        Self {
            entity,
            times: Vec::new(),
            translations: Vec::new(),
            rotations: Vec::new(),
        }
    }

    fn push(&mut self, time: i64, position: [f64; 3], attitude: [f64; 3]) {
        let q = UnitQuaternion::from_euler_angles(attitude[0], attitude[1], attitude[2]);
        self.times.push(time);
        self.translations.push(position.map(|v| v as f32));
        self.rotations
            .push(Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]));
    }

    fn send(&mut self, rec: &RecordingStream) -> RecordResult<()> {
        if self.times.is_empty() {
            return Ok(());
        }
        let times = TimeColumn::new_duration_nanos(TIMELINE, self.times.drain(..));
        let columns = Transform3D::update_fields()
            .with_many_translation(self.translations.drain(..))
            .with_many_quaternion(self.rotations.drain(..))
            .columns_of_unit_batches()?;
        rec.send_columns(self.entity.as_str(), [times], columns)
    }
}

/// The 3D state of one controller.
struct Vehicle3d {
    name: String,
    color: Color,
    body: PoseColumn,
    reference: PoseColumn,
    trail: VecDeque<[f32; 3]>,
    was_clamped: bool,
}

/// Writes frames to a [`RecordingStream`].
pub struct Recorder {
    rec: RecordingStream,
    vehicles: Vec<Vehicle3d>,
    /// Per channel, per [`Quantity`]: one entity whose rows hold every series of that plot.
    plots: [[ScalarColumn; 5]; 4],
    rotors: ScalarColumn,
    horizontal: ScalarColumn,
    /// Lateness and period error of each release, µs (real-time runs only).
    pacing: ScalarColumn,
    pacing_styled: bool,
    /// Deadline misses not yet reported in the events log, and when the last report was.
    unreported_misses: u64,
    last_miss_report: f64,
    /// Numbers logged so far (scalars, pose components, trail coordinates).
    values_logged: u64,
    /// Scratch row, reused.
    row: Vec<f64>,
    barriers: [f64; 4],
    constraints: [f64; 4],
    scalar_every: u64,
    pose_every: u64,
    trail_every: u64,
    trail_len: usize,
    horizontal_display: HorizontalDisplay,
    flush_rows: usize,
    buffered_rows: usize,
}

impl Recorder {
    /// Log the static parts (axes, airframes, styling) and get ready for frames.
    pub fn new(rec: RecordingStream, scenario: &Scenario, flush_rows: usize) -> RecordResult<Self> {
        rec.log_static(layout::WORLD, &ViewCoordinates::FRD())?;
        let arm = scenario.vehicle.arm_length as f32;
        let count = scenario.controllers.len();
        let spacing = scenario.record.spacing;
        let colors: Vec<Color> = scenario
            .controllers
            .iter()
            .map(|c| Color::from_rgb(c.color[0], c.color[1], c.color[2]))
            .collect();
        let names: Vec<&str> = scenario.controllers.iter().map(|c| c.name.as_str()).collect();
        let mut vehicles = Vec::with_capacity(count);
        for (i, spec) in scenario.controllers.iter().enumerate() {
            let lane = layout::lane(&spec.name);
            let offset = (i as f64 - (count as f64 - 1.0) / 2.0) * spacing;
            rec.log_static(lane.as_str(), &Transform3D::from_translation([0.0, offset as f32, 0.0]))?;
            rec.log_static(
                format!("{lane}/body/airframe"),
                &LineStrips3D::new(airframe::strips(arm))
                    .with_colors([colors[i]])
                    .with_radii([0.006]),
            )?;
            rec.log_static(
                format!("{lane}/reference/airframe"),
                &LineStrips3D::new(airframe::strips(arm))
                    .with_colors([Color::from_unmultiplied_rgba(160, 160, 160, 140)])
                    .with_radii([0.003]),
            )?;
            vehicles.push(Vehicle3d {
                name: spec.name.clone(),
                color: colors[i],
                body: PoseColumn::new(format!("{lane}/body")),
                reference: PoseColumn::new(format!("{lane}/reference")),
                trail: VecDeque::new(),
                was_clamped: false,
            });
        }

        let (black, grey, red) = (
            Color::from_rgb(20, 20, 20),
            Color::from_rgb(120, 120, 120),
            Color::from_rgb(200, 30, 30),
        );
        let plots = Channel::ALL.map(|channel| {
            Quantity::ALL.map(|quantity| {
                let width = match quantity {
                    Quantity::Output => 5 + count,
                    Quantity::Disturbance => 1,
                    _ => count,
                };
                ScalarColumn::new(layout::plot(channel, quantity), width)
            })
        });
        for channel in Channel::ALL {
            for quantity in Quantity::ALL {
                let style = match quantity {
                    Quantity::Output => SeriesLines::new()
                        .with_colors([black, grey, grey, red, red].into_iter().chain(colors.iter().copied()))
                        .with_names(
                            ["y_d", "y_d + h_b", "y_d − h_b", "+h_c", "−h_c"]
                                .into_iter()
                                .chain(names.iter().copied()),
                        )
                        .with_widths(
                            [1.0, 1.0, 1.0, 2.0, 2.0]
                                .into_iter()
                                .chain(std::iter::repeat_n(1.5, count)),
                        ),
                    Quantity::Disturbance => SeriesLines::new()
                        .with_colors([grey])
                        .with_names(["δ"])
                        .with_widths([1.0]),
                    _ => SeriesLines::new()
                        .with_colors(colors.iter().copied())
                        .with_names(names.iter().copied())
                        .with_widths([1.5]),
                };
                rec.log_static(layout::plot(channel, quantity), &style)?;
            }
        }
        let shade = |c: Color, k: f32| {
            let [r, g, b, _] = c.to_array();
            Color::from_rgb((r as f32 * k) as u8, (g as f32 * k) as u8, (b as f32 * k) as u8)
        };
        rec.log_static(
            layout::ROTORS,
            &SeriesLines::new()
                .with_colors(colors.iter().flat_map(|&c| [1.0, 0.8, 0.6, 0.4].map(|k| shade(c, k))))
                .with_names(names.iter().flat_map(|n| (1..=4).map(move |k| format!("{n} Ω{k}"))))
                .with_widths([1.0]),
        )?;
        rec.log_static(
            layout::HORIZONTAL,
            &SeriesLines::new()
                .with_colors(colors.iter().flat_map(|&c| [c, shade(c, 0.6)]))
                .with_names(names.iter().flat_map(|n| [format!("{n} x"), format!("{n} y")]))
                .with_widths([1.0]),
        )?;
        log_constraint_planes(&rec, scenario)?;
        let dt = scenario.dt;
        let trail_every = crate::scenario::RecordSettings::every(Some(TRAIL_RATE), dt);
        Ok(Self {
            rec,
            vehicles,
            plots,
            rotors: ScalarColumn::new(layout::ROTORS.to_owned(), 4 * count),
            horizontal: ScalarColumn::new(layout::HORIZONTAL.to_owned(), 2 * count),
            pacing: ScalarColumn::new(layout::PACING.to_owned(), 2),
            pacing_styled: false,
            unreported_misses: 0,
            last_miss_report: f64::NEG_INFINITY,
            values_logged: 0,
            row: Vec::with_capacity(5 + 4 * count),
            barriers: scenario.channels.map(|c| c.barrier),
            constraints: scenario.channels.map(|c| c.constraint),
            scalar_every: crate::scenario::RecordSettings::every(scenario.record.scalar_rate, dt),
            pose_every: crate::scenario::RecordSettings::every(scenario.record.pose_rate, dt),
            trail_every,
            trail_len: ((scenario.record.trail / (trail_every as f64 * dt)).round() as usize).max(2),
            horizontal_display: scenario.record.horizontal,
            flush_rows,
            buffered_rows: 0,
        })
    }

    /// Buffer a block of frames, sending columns whenever enough rows have gathered.
    pub fn record(&mut self, frames: &[Frame]) -> RecordResult<()> {
        for frame in frames {
            self.record_frame(frame)?;
            if self.buffered_rows >= self.flush_rows {
                self.send()?;
            }
        }
        Ok(())
    }

    /// Send whatever is buffered.
    pub fn send(&mut self) -> RecordResult<()> {
        let columns = self
            .plots
            .iter_mut()
            .flatten()
            .chain([&mut self.rotors, &mut self.horizontal, &mut self.pacing]);
        for column in columns {
            self.values_logged += column.values.len() as u64;
            column.send(&self.rec)?;
        }
        for v in &mut self.vehicles {
            self.values_logged += 7 * (v.body.times.len() + v.reference.times.len()) as u64;
            v.body.send(&self.rec)?;
            v.reference.send(&self.rec)?;
        }
        self.buffered_rows = 0;
        Ok(())
    }

    /// Whether the sink still takes data: a failed file write (disk full) shows here. A sink
    /// that is merely slow is not an error.
    pub fn check_sink(&self) -> Result<(), rerun::sink::SinkFlushError> {
        match self.rec.flush_with_timeout(std::time::Duration::from_secs(10)) {
            Err(rerun::sink::SinkFlushError::Timeout) => Ok(()),
            result => result,
        }
    }

    /// Send the rest, and hand back the stream (dropping it writes the file's footer) with the
    /// count of numbers logged.
    pub fn finish(mut self) -> RecordResult<(RecordingStream, u64)> {
        self.send()?;
        Ok((self.rec, self.values_logged))
    }

    /// Log a free-form event on the events log at simulated time `time`, s.
    fn event(&self, time: f64, level: &str, text: &str) -> RecordResult<()> {
        self.rec.set_duration_secs(TIMELINE, time);
        self.rec.log(layout::EVENTS, &TextLog::new(text).with_level(level))
    }

    /// Styling of the pacing plot, logged with the first real-time release (fast runs have none).
    fn style_pacing(&mut self) -> RecordResult<()> {
        self.pacing_styled = true;
        self.rec.log_static(
            layout::PACING,
            &SeriesLines::new()
                .with_colors([Color::from_rgb(200, 150, 30), Color::from_rgb(120, 120, 120)])
                .with_names(["lateness (µs)", "period error (µs)"])
                .with_widths([1.0]),
        )
    }

    fn record_frame(&mut self, frame: &Frame) -> RecordResult<()> {
        let time = nanos(frame.time);
        for (i, fault) in &frame.faults {
            let text = format!("{} stopped: {fault}", self.vehicles[*i].name);
            self.event(frame.time, "ERROR", &text)?;
        }
        if let Some(release) = frame.release {
            self.record_release(frame.time, time, release)?;
        }
        if frame.step.is_multiple_of(self.scalar_every) {
            self.buffered_rows += 1;
            self.record_scalars(frame, time);
        }
        let pose_due = frame.step.is_multiple_of(self.pose_every);
        let trail_due = frame.step.is_multiple_of(self.trail_every);
        let mut events = Vec::new();
        for (v, vehicle) in self.vehicles.iter_mut().zip(&frame.vehicles) {
            if !vehicle.active {
                continue;
            }
            let x = &vehicle.state;
            let (px, py) = match self.horizontal_display {
                HorizontalDisplay::Pinned => (0.0, 0.0),
                HorizontalDisplay::Free => (x[model::X], x[model::Y]),
            };
            let position = [px, py, x[6]];
            if pose_due {
                let r = &frame.references;
                v.body.push(time, position, [x[0], x[2], x[4]]);
                v.reference
                    .push(time, [px, py, r[3].value], [r[0].value, r[1].value, r[2].value]);
            }
            if trail_due {
                v.trail.push_back(position.map(|p| p as f32));
                if v.trail.len() > self.trail_len {
                    v.trail.pop_front();
                }
                self.values_logged += 3 * v.trail.len() as u64;
                self.rec.set_duration_secs(TIMELINE, frame.time);
                self.rec.log(
                    format!("{}/trail", layout::lane(&v.name)),
                    &LineStrips3D::new([v.trail.iter().copied()])
                        .with_colors([v.color])
                        .with_radii([0.004]),
                )?;
            }
            let clamped = vehicle.clamped > 0;
            if clamped && !v.was_clamped {
                events.push(format!(
                    "{}: {} rotor(s) clamped at Ω = 0 (input beyond what the rotors can give)",
                    v.name, vehicle.clamped
                ));
            }
            v.was_clamped = clamped;
        }
        for text in events {
            self.event(frame.time, "WARN", &text)?;
        }
        Ok(())
    }

    /// One row of every plot. A controller that has stopped logs NaN, which the viewer leaves out.
    fn record_scalars(&mut self, frame: &Frame, time: i64) {
        let row = &mut self.row;
        let per_vehicle = |row: &mut Vec<f64>, value: &dyn Fn(&crate::sim::VehicleFrame) -> f64| {
            row.extend(
                frame
                    .vehicles
                    .iter()
                    .map(|v| if v.active { value(v) } else { f64::NAN }),
            );
        };
        for channel in Channel::ALL {
            let k = channel as usize;
            let [output, sigma, lyapunov, input, disturbance] = &mut self.plots[k];
            let y_d = frame.references[k].value;
            let (h_b, h_c) = (self.barriers[k], self.constraints[k]);
            row.clear();
            row.extend([y_d, y_d + h_b, y_d - h_b, h_c, -h_c]);
            per_vehicle(row, &|v| channel.output(&v.state).0);
            output.push(time, row);
            row.clear();
            per_vehicle(row, &|v| v.command.channels[k].errors.sigma);
            sigma.push(time, row);
            row.clear();
            per_vehicle(row, &|v| v.command.channels[k].lyapunov);
            lyapunov.push(time, row);
            row.clear();
            per_vehicle(row, &|v| v.command.channels[k].input);
            input.push(time, row);
            disturbance.push(time, &[frame.disturbance[k]]);
        }
        row.clear();
        for v in &frame.vehicles {
            row.extend(v.rotor_speeds.map(|w| if v.active { w } else { f64::NAN }));
        }
        self.rotors.push(time, row);
        row.clear();
        for v in &frame.vehicles {
            row.extend([model::X, model::Y].map(|i| if v.active { v.state[i] } else { f64::NAN }));
        }
        self.horizontal.push(time, row);
    }

    fn record_release(&mut self, sim_time: f64, time: i64, release: Release) -> RecordResult<()> {
        if !self.pacing_styled {
            self.style_pacing()?;
        }
        self.pacing
            .push(time, &[release.lateness * 1e6, release.period_error * 1e6]);
        self.unreported_misses += u64::from(release.missed);
        if self.unreported_misses > 0 && sim_time - self.last_miss_report >= 1.0 {
            let text = format!(
                "{} real-time deadline(s) missed (the last {:.0} µs late): the run fell behind the wall clock",
                self.unreported_misses,
                release.lateness * 1e6
            );
            self.event(sim_time, "WARN", &text)?;
            (self.unreported_misses, self.last_miss_report) = (0, sim_time);
        }
        Ok(())
    }
}
/// The altitude constraint z ≤ h_c as a rectangle under the lanes (z points down, so this is the
/// floor the vehicles must stay above).
fn log_constraint_planes(rec: &RecordingStream, scenario: &Scenario) -> RecordResult<()> {
    let h_c = scenario.channels[Channel::Altitude as usize].constraint as f32;
    let half_width = (scenario.controllers.len().saturating_sub(1) as f32 * scenario.record.spacing as f32) / 2.0 + 0.5;
    let (x, y) = (0.6, half_width);
    rec.log_static(
        format!("{}/constraint", layout::WORLD),
        &LineStrips3D::new([[[x, -y, h_c], [x, y, h_c], [-x, y, h_c], [-x, -y, h_c], [x, -y, h_c]]])
            .with_colors([Color::from_rgb(200, 30, 30)])
            .with_radii([0.005])
            .with_labels(["altitude constraint z = h_c"]),
    )
}
