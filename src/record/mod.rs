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
use crate::sim::Frame;

/// The timeline every stream is logged on, in seconds of simulated time.
pub const TIMELINE: &str = "sim_time";

/// Rows buffered per series before a block is sent.
pub const DEFAULT_FLUSH_ROWS: usize = 2000;

/// Rate at which each vehicle's trail is updated, Hz.
const TRAIL_RATE: f64 = 25.0;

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

/// Everything recorded about one controller.
struct VehicleColumns {
    name: String,
    color: Color,
    /// Per channel: output, σ, V, input.
    channels: [[ScalarColumn; 4]; 4],
    rotors: ScalarColumn,
    /// x, y (uncontrolled).
    horizontal: ScalarColumn,
    body: PoseColumn,
    reference: PoseColumn,
    trail: VecDeque<[f32; 3]>,
    was_clamped: bool,
    stopped: bool,
}

/// Writes frames to a [`RecordingStream`].
pub struct Recorder {
    rec: RecordingStream,
    vehicles: Vec<VehicleColumns>,
    /// Per channel: y_d, y_d ± h_b, ±h_c, δ.
    shared: [[ScalarColumn; 4]; 4],
    /// Lateness and period error of each release, µs (real-time runs only).
    pacing: ScalarColumn,
    /// Deadline misses not yet reported in the events log, and when the last report was.
    unreported_misses: u64,
    last_miss_report: f64,
    pacing_styled: bool,
    /// Numbers logged so far (scalars, pose components, trail coordinates).
    values_logged: u64,
    barriers: [f64; 4],
    constraints: [f64; 4],
    scalar_every: u64,
    pose_every: u64,
    trail_every: u64,
    trail_len: usize,
    horizontal: HorizontalDisplay,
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
        let mut vehicles = Vec::with_capacity(count);
        for (i, spec) in scenario.controllers.iter().enumerate() {
            let [r, g, b] = spec.color;
            let color = Color::from_rgb(r, g, b);
            let lane = layout::lane(&spec.name);
            let offset = (i as f64 - (count as f64 - 1.0) / 2.0) * spacing;
            rec.log_static(lane.as_str(), &Transform3D::from_translation([0.0, offset as f32, 0.0]))?;
            rec.log_static(
                format!("{lane}/body/airframe"),
                &LineStrips3D::new(airframe::strips(arm))
                    .with_colors([color])
                    .with_radii([0.006]),
            )?;
            rec.log_static(
                format!("{lane}/reference/airframe"),
                &LineStrips3D::new(airframe::strips(arm))
                    .with_colors([Color::from_unmultiplied_rgba(160, 160, 160, 140)])
                    .with_radii([0.003]),
            )?;
            let channels = Channel::ALL.map(|channel| {
                [layout::OUTPUT, layout::SIGMA, layout::LYAPUNOV, layout::INPUT]
                    .map(|quantity| ScalarColumn::new(layout::series(channel, quantity, &spec.name), 1))
            });
            for channel in Channel::ALL {
                for quantity in [layout::OUTPUT, layout::SIGMA, layout::LYAPUNOV, layout::INPUT] {
                    rec.log_static(
                        layout::series(channel, quantity, &spec.name),
                        &SeriesLines::new()
                            .with_colors([color])
                            .with_names([spec.name.as_str()])
                            .with_widths([1.5]),
                    )?;
                }
            }
            let rotors = ScalarColumn::new(format!("{}/{}", layout::ROTORS, spec.name), 4);
            let shades = [1.0, 0.8, 0.6, 0.4]
                .map(|k: f32| Color::from_rgb((r as f32 * k) as u8, (g as f32 * k) as u8, (b as f32 * k) as u8));
            rec.log_static(
                rotors.entity.as_str(),
                &SeriesLines::new()
                    .with_colors(shades)
                    .with_names((1..=4).map(|k| format!("{} Ω{k}", spec.name)))
                    .with_widths([1.0]),
            )?;
            let horizontal = ScalarColumn::new(format!("{}/{}", layout::HORIZONTAL, spec.name), 2);
            rec.log_static(
                horizontal.entity.as_str(),
                &SeriesLines::new()
                    .with_colors([color, shades[2]])
                    .with_names([format!("{} x", spec.name), format!("{} y", spec.name)])
                    .with_widths([1.0]),
            )?;
            vehicles.push(VehicleColumns {
                name: spec.name.clone(),
                color,
                channels,
                rotors,
                horizontal,
                body: PoseColumn::new(format!("{lane}/body")),
                reference: PoseColumn::new(format!("{lane}/reference")),
                trail: VecDeque::new(),
                was_clamped: false,
                stopped: false,
            });
        }
        let grey = Color::from_rgb(120, 120, 120);
        let shared = Channel::ALL.map(|channel| {
            [
                ScalarColumn::new(layout::series(channel, layout::OUTPUT, layout::REFERENCE), 1),
                ScalarColumn::new(layout::series(channel, layout::OUTPUT, layout::BARRIER_BAND), 2),
                ScalarColumn::new(layout::series(channel, layout::OUTPUT, layout::CONSTRAINT_BAND), 2),
                ScalarColumn::new(layout::disturbance(channel), 1),
            ]
        });
        for channel in Channel::ALL {
            let [reference, barrier, constraint, disturbance] = &shared[channel as usize];
            rec.log_static(
                reference.entity.as_str(),
                &SeriesLines::new()
                    .with_colors([Color::from_rgb(20, 20, 20)])
                    .with_names(["y_d"])
                    .with_widths([1.0]),
            )?;
            rec.log_static(
                barrier.entity.as_str(),
                &SeriesLines::new()
                    .with_colors([grey, grey])
                    .with_names(["y_d + h_b", "y_d − h_b"])
                    .with_widths([1.0]),
            )?;
            let red = Color::from_rgb(200, 30, 30);
            rec.log_static(
                constraint.entity.as_str(),
                &SeriesLines::new()
                    .with_colors([red, red])
                    .with_names(["+h_c", "−h_c"])
                    .with_widths([2.0]),
            )?;
            rec.log_static(
                disturbance.entity.as_str(),
                &SeriesLines::new()
                    .with_colors([grey])
                    .with_names(["δ"])
                    .with_widths([1.0]),
            )?;
        }
        log_constraint_planes(&rec, scenario)?;
        let pacing = ScalarColumn::new(layout::PACING.to_owned(), 2);
        let dt = scenario.dt;
        let trail_every = (1.0 / (TRAIL_RATE * dt)).round().max(1.0) as u64;
        Ok(Self {
            rec,
            vehicles,
            shared,
            pacing,
            unreported_misses: 0,
            last_miss_report: f64::NEG_INFINITY,
            pacing_styled: false,
            values_logged: 0,
            barriers: scenario.channels.map(|c| c.barrier),
            constraints: scenario.channels.map(|c| c.constraint),
            scalar_every: crate::scenario::RecordSettings::every(scenario.record.scalar_rate, dt),
            pose_every: crate::scenario::RecordSettings::every(scenario.record.pose_rate, dt),
            trail_every,
            trail_len: ((scenario.record.trail / (trail_every as f64 * dt)).round() as usize).max(2),
            horizontal: scenario.record.horizontal,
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
        for column in self.shared.iter_mut().flatten() {
            self.values_logged += column.values.len() as u64;
            column.send(&self.rec)?;
        }
        self.values_logged += self.pacing.values.len() as u64;
        self.pacing.send(&self.rec)?;
        for v in &mut self.vehicles {
            for column in v
                .channels
                .iter_mut()
                .flatten()
                .chain([&mut v.rotors, &mut v.horizontal])
            {
                self.values_logged += column.values.len() as u64;
                column.send(&self.rec)?;
            }
            self.values_logged += 7 * (v.body.times.len() + v.reference.times.len()) as u64;
            v.body.send(&self.rec)?;
            v.reference.send(&self.rec)?;
        }
        self.buffered_rows = 0;
        Ok(())
    }

    /// Send the rest, and hand back the stream (dropping it writes the file's footer) with the
    /// count of numbers logged.
    pub fn finish(mut self) -> RecordResult<(RecordingStream, u64)> {
        self.send()?;
        Ok((self.rec, self.values_logged))
    }

    /// Log a free-form event on the events log at simulated time `time`, s.
    pub fn event(&self, time: f64, level: &str, text: &str) -> RecordResult<()> {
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
            let v = &mut self.vehicles[*i];
            v.stopped = true;
            let text = format!("{} stopped: {fault}", v.name);
            self.event(frame.time, "ERROR", &text)?;
        }
        if let Some(release) = frame.release {
            self.pacing
                .push(time, &[release.lateness * 1e6, release.period_error * 1e6]);
            self.unreported_misses += u64::from(release.missed);
            if self.unreported_misses > 0 && frame.time - self.last_miss_report >= 1.0 {
                let text = format!(
                    "{} real-time deadline(s) missed (the last {:.0} µs late): the run fell behind the wall clock",
                    self.unreported_misses,
                    release.lateness * 1e6
                );
                self.event(frame.time, "WARN", &text)?;
                (self.unreported_misses, self.last_miss_report) = (0, frame.time);
            }
        }
        if frame.step.is_multiple_of(self.scalar_every) {
            self.buffered_rows += 1;
            for channel in Channel::ALL {
                let k = channel as usize;
                let reference = frame.references[k].value;
                let (h_b, h_c) = (self.barriers[k], self.constraints[k]);
                let [ref_col, barrier, constraint, disturbance] = &mut self.shared[k];
                ref_col.push(time, &[reference]);
                barrier.push(time, &[reference + h_b, reference - h_b]);
                constraint.push(time, &[h_c, -h_c]);
                disturbance.push(time, &[frame.disturbance[k]]);
            }
            for (v, vehicle) in self.vehicles.iter_mut().zip(&frame.vehicles) {
                if !vehicle.active {
                    continue;
                }
                for channel in Channel::ALL {
                    let k = channel as usize;
                    let signals = &vehicle.command.channels[k];
                    let (y, _) = channel.output(&vehicle.state);
                    let [output, sigma, lyapunov, input] = &mut v.channels[k];
                    output.push(time, &[y]);
                    sigma.push(time, &[signals.errors.sigma]);
                    lyapunov.push(time, &[signals.lyapunov]);
                    input.push(time, &[signals.input]);
                }
                v.rotors.push(time, &vehicle.rotor_speeds);
                v.horizontal
                    .push(time, &[vehicle.state[model::X], vehicle.state[model::Y]]);
            }
        }
        let pose_due = frame.step.is_multiple_of(self.pose_every);
        let trail_due = frame.step.is_multiple_of(self.trail_every);
        let mut events = Vec::new();
        for (v, vehicle) in self.vehicles.iter_mut().zip(&frame.vehicles) {
            if !vehicle.active {
                continue;
            }
            let x = &vehicle.state;
            let (px, py) = match self.horizontal {
                HorizontalDisplay::Pinned => (0.0, 0.0),
                HorizontalDisplay::Free => (x[model::X], x[model::Y]),
            };
            let position = [px, py, x[6]];
            if pose_due {
                v.body.push(time, position, [x[0], x[2], x[4]]);
                let r = &frame.references;
                v.reference.push(
                    time,
                    [x[model::X], x[model::Y], r[3].value],
                    [r[0].value, r[1].value, r[2].value],
                );
            }
            if trail_due {
                v.trail.push_back(position.map(|p| p as f32));
                self.values_logged += 3 * v.trail.len() as u64;
                if v.trail.len() > self.trail_len {
                    v.trail.pop_front();
                }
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
