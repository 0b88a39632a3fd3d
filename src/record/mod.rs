//! The recorder: turns [`Frame`]s into Rerun data, buffering them into columns and sending each
//! block with `send_columns` (one `log` call per scalar costs ~3 µs; columns cost ~0.1 µs).

mod airframe;
mod blueprint;
mod columns;
mod extras;
pub mod layout;
mod levels;
mod live;
mod notices;
mod plots;
mod style;
mod tracking;
pub mod viewport;

pub use blueprint::{send_layout, stream_builder};
pub use live::{LIVE_BATCHER, LiveFeed, LiveReport, Thinned};

use std::collections::VecDeque;

use rerun::{RecordingStream, TextLog};

use crate::channel::Channel;
use crate::constraint::Bounds;
use crate::scenario::{HorizontalDisplay, RecordSettings, Scenario};
use crate::sim::{Frame, Release};
use columns::{PoseColumn, ScalarColumn, TrailColumn, nanos};
use extras::Extras;
use levels::LevelCommands;
use notices::Notices;
use plots::ChannelPlots;
use tracking::Tracking;

/// The timeline every stream is logged on, in seconds of simulated time.
pub const TIMELINE: &str = "sim_time";

/// Rows buffered per series before a block is sent.
pub const DEFAULT_FLUSH_ROWS: usize = 2000;

/// Rate at which each vehicle's trail is updated, Hz.
const TRAIL_RATE: f64 = 10.0;

type RecordResult<T> = Result<T, rerun::RecordingStreamError>;

/// The 3D state of one controller.
struct Body {
    name: String,
    body: PoseColumn,
    reference: PoseColumn,
    /// Its last positions, and the line through them over time.
    trail: VecDeque<[f32; 3]>,
    trail_column: TrailColumn,
    was_clamped: bool,
    /// Whether its safety filter was infeasible at the last frame (events mark the onsets).
    was_infeasible: bool,
    was_saturated: [bool; 4],
}

/// How densely a recording samples the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Density {
    /// A file or pipe: the scenario's `[record] scalar_rate` and `pose_rate` (default every step).
    Complete,
    /// A live viewer: the scenario's display rates, `live_scalar_rate` and `live_pose_rate`.
    Live,
}

/// How often each stream is logged, in steps.
struct Cadence {
    scalar_every: u64,
    pose_every: u64,
    trail_every: u64,
    trail_len: usize,
}

/// Writes frames to a [`RecordingStream`].
pub struct Recorder {
    rec: RecordingStream,
    bodies: Vec<Body>,
    /// Every channel's plots.
    plots: ChannelPlots,
    rotors: ScalarColumn,
    horizontal: ScalarColumn,
    /// Lateness and period error of the releases, µs (real-time runs only): per scalar sample,
    /// the worst since the last one, so that a late step shows at any rate.
    pacing: ScalarColumn,
    pacing_peak: Option<[f64; 2]>,
    pacing_styled: bool,
    /// Missed deadlines and frames not sent, gathered for the events log.
    notices: Notices,
    /// Numbers logged so far (scalars, pose components, trail coordinates).
    values_logged: u64,
    /// Streams of the options the scenario turns on.
    extras: Extras,
    /// The rates or angles commanded by controllers above the wrench.
    levels: LevelCommands,
    /// Position against the trajectory, under `[position]`.
    tracking: Option<Tracking>,
    /// Scratch row, reused.
    row: Vec<f64>,
    cadence: Cadence,
    /// Whether to log the rotors' saturation (with `[motors]`; without, clamping is logged).
    motors: bool,
    /// Half the length and width of the 3D constraint planes, m, if the altitude bounds move
    /// (the planes are then logged over time).
    moving_planes: Option<[f32; 2]>,
    horizontal_display: HorizontalDisplay,
    flush_rows: usize,
    buffered_rows: usize,
}

impl Recorder {
    /// Log the static parts (axes, airframes, styling) and get ready for frames.
    pub fn new(rec: RecordingStream, scenario: &Scenario, density: Density, flush_rows: usize) -> RecordResult<Self> {
        let signals = layout::signal_plots(scenario);
        style::log_static(&rec, scenario, &signals)?;
        let count = scenario.controllers.len();
        let bodies = scenario
            .controllers
            .iter()
            .zip(style::colors(scenario))
            .map(|(spec, color)| {
                let lane = layout::lane(&spec.name);
                Body {
                    name: spec.name.clone(),
                    body: PoseColumn::new(format!("{lane}/body")),
                    reference: PoseColumn::new(format!("{lane}/reference")),
                    trail: VecDeque::new(),
                    trail_column: TrailColumn::new(format!("{lane}/trail"), color),
                    was_clamped: false,
                    was_infeasible: false,
                    was_saturated: [false; 4],
                }
            })
            .collect();
        let plots = ChannelPlots::new(scenario, signals);
        let dt = scenario.dt;
        let record = &scenario.record;
        let (scalar_rate, pose_rate) = match density {
            Density::Complete => (record.scalar_rate, record.pose_rate),
            Density::Live => (Some(record.live_scalar_rate), Some(record.live_pose_rate)),
        };
        let trail_every = RecordSettings::every(Some(TRAIL_RATE), dt);
        rec.set_duration_secs(TIMELINE, 0.0);
        for spec in &scenario.controllers {
            let differences = spec.model.differences(&scenario.vehicle);
            if !differences.is_empty() {
                let text = format!(
                    "{}: the controller's model differs from the plant: {}",
                    spec.name,
                    differences.join(", ")
                );
                rec.log(layout::EVENTS, &TextLog::new(text).with_level("INFO"))?;
            }
        }
        let tracking = Tracking::new(&rec, scenario)?;
        // The static parts go out before the first block of columns, which would otherwise pass
        // them in the batcher: a viewer reading the file drew the first plots unstyled and the 3D
        // scene without its airframes. A failing sink shows at the next `check_sink`.
        rec.flush_async().ok();
        Ok(Self {
            rec,
            bodies,
            plots,
            rotors: ScalarColumn::new(layout::ROTORS.to_owned(), 4 * count),
            horizontal: ScalarColumn::new(layout::HORIZONTAL.to_owned(), 2 * count),
            pacing: ScalarColumn::new(layout::PACING.to_owned(), 2),
            pacing_peak: None,
            pacing_styled: false,
            notices: Notices::new(),
            values_logged: 0,
            extras: Extras::new(scenario),
            levels: LevelCommands::new(scenario, style::colors(scenario)),
            tracking,
            row: Vec::with_capacity(5 + 4 * count),
            motors: !scenario.motors.is_ideal(),
            moving_planes: match scenario.channels[Channel::Altitude].constraint.bounds {
                Bounds::Between { lower, upper } if !style::is_constant(&lower) || !style::is_constant(&upper) => {
                    Some(style::plane_half_extents(scenario))
                }
                _ => None,
            },
            cadence: Cadence {
                scalar_every: RecordSettings::every(scalar_rate, dt),
                pose_every: RecordSettings::every(pose_rate, dt),
                trail_every,
                trail_len: ((scenario.record.trail / (trail_every as f64 * dt)).round() as usize).max(2),
            },
            // Under `[position]` x and y are flown: the scene shows them.
            horizontal_display: if scenario.position.is_some() {
                HorizontalDisplay::Free
            } else {
                scenario.record.horizontal
            },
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
            .columns()
            .chain([&mut self.rotors, &mut self.horizontal, &mut self.pacing])
            .chain(self.tracking.iter_mut().flat_map(Tracking::columns));
        for column in columns {
            self.values_logged += column.send(&self.rec)?;
        }
        self.values_logged += self.extras.send(&self.rec)?;
        self.values_logged += self.levels.send(&self.rec)?;
        for v in &mut self.bodies {
            self.values_logged += v.body.send(&self.rec)?;
            self.values_logged += v.reference.send(&self.rec)?;
            self.values_logged += v.trail_column.send(&self.rec)?;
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
        let left = [self.notices.thinned(None), self.notices.release(None)];
        left.into_iter().try_for_each(|notice| self.warn(notice))?;
        self.send()?;
        Ok((self.rec, self.values_logged))
    }

    /// Note frames this recording was not sent (a live viewer fell behind), for the events log.
    pub fn note_thinned(&mut self, thinned: Thinned) -> RecordResult<()> {
        let notice = self.notices.thinned(Some(thinned));
        self.warn(notice)
    }

    /// Log a gathered warning, if one is due, at its simulated time.
    fn warn(&self, notice: Option<(f64, String)>) -> RecordResult<()> {
        notice.map_or(Ok(()), |(time, text)| self.event(time, "WARN", &text))
    }

    /// Log a free-form event on the events log at simulated time `time`, s.
    fn event(&self, time: f64, level: &str, text: &str) -> RecordResult<()> {
        self.rec.set_duration_secs(TIMELINE, time);
        self.rec.log(layout::EVENTS, &TextLog::new(text).with_level(level))
    }

    fn record_frame(&mut self, frame: &Frame) -> RecordResult<()> {
        let time = nanos(frame.time);
        for (i, fault) in &frame.faults {
            let text = format!("{} stopped: {fault}", self.bodies[*i].name);
            self.event(frame.time, "ERROR", &text)?;
        }
        if let Some(release) = frame.release {
            self.record_release(frame.time, release)?;
        }
        if frame.step.is_multiple_of(self.cadence.scalar_every) {
            self.buffered_rows += 1;
            self.record_scalars(frame, time);
            if let Some(peak) = self.pacing_peak.take() {
                self.pacing.push(time, &peak);
            }
        }
        let pose_due = frame.step.is_multiple_of(self.cadence.pose_every);
        let trail_due = frame.step.is_multiple_of(self.cadence.trail_every);
        if let Some(half_extents) = self.moving_planes
            && trail_due
        {
            let c = &frame.corridors[Channel::Altitude];
            self.rec.set_duration_secs(TIMELINE, frame.time);
            style::log_corridor_planes(&self.rec, half_extents, c.lower, c.upper, false)?;
        }
        let mut events = Vec::new();
        for (i, (v, vehicle)) in self.bodies.iter_mut().zip(&frame.controllers).enumerate() {
            if !frame.shows_state(i) {
                continue;
            }
            let x = &vehicle.state;
            let position = match self.horizontal_display {
                HorizontalDisplay::Pinned => [0.0, 0.0, x.output(Channel::Altitude)],
                HorizontalDisplay::Free => x.position(),
            };
            let [px, py, _] = position;
            if pose_due {
                v.body.push(time, position, x.angles());
                // The reference ghost: on the trajectory under `[position]`, else over the vehicle.
                let [gx, gy] = frame.trajectory.map_or([px, py], |p| [p[0].value, p[1].value]);
                v.reference.push(
                    time,
                    [gx, gy, frame.reference(i, Channel::Altitude).value],
                    Channel::ATTITUDE.map(|c| frame.reference(i, c).value),
                );
            }
            if trail_due {
                v.trail.push_back(position.map(|p| p as f32));
                if v.trail.len() > self.cadence.trail_len {
                    v.trail.pop_front();
                }
                v.trail_column.push(time, v.trail.iter().copied());
            }
            let clamped = vehicle.clamped > 0;
            if clamped && !v.was_clamped {
                events.push(format!(
                    "{}: {} rotor(s) clamped at Ω = 0 (input beyond what the rotors can give)",
                    v.name, vehicle.clamped
                ));
            }
            v.was_clamped = clamped;
            let infeasible = vehicle.filter.is_some_and(|f| f.infeasible);
            if let Some(filtering) = vehicle.filter.filter(|_| infeasible && !v.was_infeasible) {
                events.push(format!(
                    "{}: safety filter infeasible: no input meets every barrier condition within the rotors' limits; flying the least violation ({} such sample(s) so far)",
                    v.name, filtering.totals.infeasible
                ));
            }
            v.was_infeasible = infeasible;
            if self.motors {
                let onset: Vec<String> = (0..4)
                    .filter(|&k| vehicle.saturated[k] && !v.was_saturated[k])
                    .map(|k| format!("Ω{}", k + 1))
                    .collect();
                if !onset.is_empty() {
                    events.push(format!(
                        "{}: rotor(s) {} saturated (commanded speed beyond the rotors' limits)",
                        v.name,
                        onset.join(", ")
                    ));
                }
                v.was_saturated = vehicle.saturated;
            }
        }
        for text in events {
            self.event(frame.time, "WARN", &text)?;
        }
        Ok(())
    }

    /// One row of every plot. A controller that has stopped logs NaN, which the viewer leaves out.
    fn record_scalars(&mut self, frame: &Frame, time: i64) {
        let row = &mut self.row;
        self.plots.push(frame, time, row);
        row.clear();
        for v in &frame.controllers {
            row.extend(v.rotor_speeds.map(|w| if v.active { w } else { f64::NAN }));
        }
        self.rotors.push(time, row);
        row.clear();
        for (i, v) in frame.controllers.iter().enumerate() {
            let [x, y, _, _] = v.state.horizontal();
            row.extend([x, y].map(|p| if frame.shows_state(i) { p } else { f64::NAN }));
        }
        self.horizontal.push(time, row);
        self.extras.push(frame, time, row);
        self.levels.push(frame, time, row);
        if let Some(tracking) = &mut self.tracking {
            tracking.push(frame, time, row);
        }
    }

    fn record_release(&mut self, sim_time: f64, release: Release) -> RecordResult<()> {
        if !self.pacing_styled {
            self.pacing_styled = true;
            style::log_pacing_style(&self.rec)?;
        }
        let sample = [release.lateness * 1e6, release.period_error * 1e6];
        self.pacing_peak = Some(match self.pacing_peak {
            Some([lateness, error]) => [lateness.max(sample[0]), error.max(sample[1])],
            None => sample,
        });
        let notice = self.notices.release(Some((sim_time, release)));
        self.warn(notice)
    }
}
