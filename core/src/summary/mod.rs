//! The summary of a run: a [`SummaryBuilder`] fed every frame by whoever drives the simulation,
//! in O(1) memory per controller and channel, that finishes into a [`Summary`].

mod figures;
mod filter;
mod position;
mod sample;
mod table;
mod tally;

pub use figures::{ChannelFigures, StateSample};
pub use filter::FilterSummary;
pub use position::PositionSummary;
pub use tally::{Moment, Tally};

use serde::Serialize;

use crate::channel::PerChannel;
use crate::control::{Controller, FilterTotals, Surface};
use crate::scenario::{PositionBox, Scenario};
use crate::sim::{Fault, Frame};
use position::PositionAccumulator;
use sample::Sample;

/// One channel of one controller, over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelSummary {
    pub channel: &'static str,
    pub unit: &'static str,
    /// max |y| over the run, channel units.
    pub max_abs_output: f64,
    /// h_c of a constraint |y| ≤ h_c, channel units; none for bounds y_lo(t) ≤ y ≤ y_hi(t).
    pub constraint: Option<f64>,
    /// y stayed within its bounds (|y| ≤ h_c, or y_lo(t) ≤ y ≤ y_hi(t)) throughout.
    pub constraint_held: bool,
    /// Time spent outside the bounds, s.
    pub time_outside_constraint: f64,
    /// The least distance from y to its nearer bound over the run, channel units: negative where
    /// y left them.
    pub margin: f64,
    /// max |η1| of the true state, channel units.
    pub max_abs_error: f64,
    /// A fixed barrier h_b, channel units; none for a corridor barrier k_a(t), k_b(t).
    pub barrier: Option<f64>,
    /// First time σ reached or crossed 0, s; none if it never did, or if the controller has no
    /// sliding surface.
    pub reaching_time: Option<f64>,
    /// The controller's own bound on the reaching time (eq. 30 / eq. 46 for the paper's laws), s;
    /// none if it declares none.
    pub reaching_bound: Option<f64>,
    /// Time after which |η1| stayed within the settling band, s; none if it ended outside.
    pub settling_time: Option<f64>,
    /// Settling band on |η1|, channel units.
    pub settling_band: f64,
    /// √(mean η1²), channel units.
    pub rms_error: f64,
    /// Total variation of the channel's input per second of run, input units per s.
    pub chattering: f64,
    /// The same over the steady-state window (from `steady_from`), input units per s:
    /// chattering once the transient is over.
    pub steady_chattering: f64,
}

/// One controller, over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSummary {
    pub name: String,
    /// The controller's law, in its own short name: `smc`, `smc-blf`, `pid`.
    pub law: String,
    pub channels: PerChannel<ChannelSummary>,
    /// Steps in which at least one rotor had to be clamped at Ω = 0.
    pub clamped_steps: u64,
    /// Simulated time this controller ran to, s.
    pub end_time: f64,
    /// Why the controller stopped early, if it did.
    pub fault: Option<FaultRecord>,
    /// Time each rotor's command spent outside the rotors' limits, s (only with `[motors]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor_saturation: Option<[f64; 4]>,
    /// Where the controller's model of the vehicle differs from the plant (only if it does).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub model_mismatch: Vec<String>,
    /// What its safety filter did (only if it has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety_filter: Option<FilterSummary>,
    /// How it flew the trajectory (only under `[position]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<PositionSummary>,
}

/// When and why a controller stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRecord {
    /// s.
    pub time: f64,
    pub cause: String,
    /// The controller's figures cover t = 0 to this time, s: `time`, as the state at which the
    /// fault was detected counts like any other sample, unless it is not finite (then the step
    /// before). The figures of the input (chattering, clamped, saturated) stop at the step
    /// before the fault, the last one that computed an input.
    pub figures_to: f64,
}

/// The whole run, finished: what the table and `--summary FILE.json` show.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    /// Simulated time covered, s.
    pub simulated_time: f64,
    /// Whether the run was stopped (signal) before its end.
    pub interrupted: bool,
    pub controllers: Vec<ControllerSummary>,
    /// Start of the steady-state window, s.
    pub steady_from: f64,
}

/// A summary being accumulated, frame by frame.
pub struct SummaryBuilder {
    /// The figures that are final as they are observed (maxima, times); the rest is derived
    /// from the accumulators by [`Self::finish`].
    summary: Summary,
    /// Each controller's tally and its channels' running figures (or, for runs in lanes, what
    /// they kept: [`Self::keep`]).
    tallies: Vec<Tally<f64>>,
    figures: Vec<PerChannel<ChannelFigures<f64>>>,
    /// The settling bands on |η1| per channel, channel units.
    bands: PerChannel<f64>,
    positions: Vec<PositionAccumulator>,
    /// The box `[position]` reports against.
    position_box: Option<PositionBox>,
    /// Each controller's safety filter's running totals, as its last frame gave them (summarised
    /// once, at the end).
    filters: Vec<Option<FilterTotals>>,
    /// Each controller's declarations.
    controllers: Vec<Declared>,
    dt: f64,
}

/// What a controller declares of itself that the summary's figures need, read once.
struct Declared {
    /// For its reaching bound, asked at its first sample.
    controller: Box<dyn Controller>,
    /// Its surface per channel, for σ of the true state and the reaching time (its slope is
    /// taken at each sample: smc-blf-rate's moves with the barrier).
    surface: Option<PerChannel<Surface>>,
}

impl SummaryBuilder {
    pub fn new(scenario: &Scenario) -> Self {
        let bands = PerChannel::from_fn(|c| scenario.metrics.settling_band * scenario.channels[c].narrowest_barrier);
        let declared: Vec<Box<dyn Controller>> = scenario.controllers.iter().map(|c| c.design.build()).collect();
        let controllers = scenario
            .controllers
            .iter()
            .zip(&declared)
            .map(|(spec, controller)| ControllerSummary {
                name: spec.name.clone(),
                law: controller.law().to_owned(),
                channels: PerChannel::from_fn(|channel| {
                    let c = &scenario.channels[channel];
                    ChannelSummary {
                        channel: channel.name(),
                        unit: channel.unit(),
                        max_abs_output: 0.0,
                        constraint: c.constraint.symmetric_bound(),
                        constraint_held: true,
                        time_outside_constraint: 0.0,
                        margin: f64::INFINITY,
                        max_abs_error: 0.0,
                        barrier: c.constraint.fixed_barrier(),
                        reaching_time: None,
                        reaching_bound: None,
                        settling_time: None,
                        settling_band: bands[channel],
                        rms_error: 0.0,
                        chattering: 0.0,
                        steady_chattering: 0.0,
                    }
                }),
                clamped_steps: 0,
                end_time: 0.0,
                fault: None,
                rotor_saturation: spec.has_motors(&scenario.motors).then_some([0.0; 4]),
                model_mismatch: spec.model.differences(&scenario.vehicle),
                safety_filter: None,
                position: scenario
                    .position
                    .as_ref()
                    .map(|p| PositionSummary::new(p.bounds.is_some())),
            })
            .collect();
        Self {
            summary: Summary {
                scenario: scenario.name.clone(),
                simulated_time: 0.0,
                interrupted: false,
                controllers,
                steady_from: scenario.metrics.steady_from.unwrap_or(scenario.duration / 2.0),
            },
            tallies: vec![Tally::new(0.0); scenario.controllers.len()],
            bands,
            figures: vec![PerChannel::from_fn(|_| ChannelFigures::new(0.0)); scenario.controllers.len()],
            positions: vec![PositionAccumulator::default(); scenario.controllers.len()],
            position_box: scenario.position.as_ref().and_then(|p| p.bounds),
            filters: vec![None; scenario.controllers.len()],
            controllers: declared
                .into_iter()
                .map(|controller| Declared {
                    surface: controller.sliding_surface(),
                    controller,
                })
                .collect(),
            dt: scenario.dt,
        }
    }

    /// Take one frame into account.
    pub fn observe(&mut self, frame: &Frame) {
        self.summary.simulated_time = frame.time;
        for i in 0..frame.controllers.len() {
            self.observe_controller(frame, i);
        }
    }

    /// Take controller `i`'s vehicle in `frame` into account.
    pub fn observe_controller(&mut self, frame: &Frame, i: usize) {
        let (t, dt) = (frame.time, self.dt);
        let steady_from = self.summary.steady_from;
        let vehicle = &frame.controllers[i];
        let fault = frame.faults.iter().find(|(j, _)| *j == i).map(|(_, fault)| fault);
        let counted = frame.shows_state(i);
        if let Some(fault) = fault {
            let figures_to = if counted { t } else { self.tallies[i].end_time };
            self.record_fault(i, t, fault, figures_to);
        }
        if counted && self.tallies[i].samples == 0.0 {
            self.first_sample(i, frame);
        }
        let moment = Moment {
            time: t,
            counted,
            flown: vehicle.active,
            stopped: fault.is_some(),
            clamped: vehicle.clamped > 0,
            saturated: vehicle.saturated,
        };
        self.tallies[i].observe(&moment, dt);
        if let Some(filtering) = vehicle.filter.as_ref().filter(|_| vehicle.active) {
            self.filters[i] = Some(filtering.totals);
        }
        if counted {
            let sample = Sample {
                index: i,
                frame,
                declared: &self.controllers[i],
            };
            sample.observe(&mut self.figures[i], &self.bands, dt);
            let summary = &mut self.summary.controllers[i];
            self.positions[i].observe(summary, frame, i, self.position_box.as_ref(), dt);
        }
        if vehicle.active {
            for (channel, figures) in self.figures[i].iter_mut() {
                let input = vehicle.command.channel(channel);
                figures.observe_input(true, input, t, steady_from);
            }
        }
    }

    /// Controller `i` stopped on `fault` at `time` (s), its figures covering the run to
    /// `figures_to` (s).
    pub fn record_fault(&mut self, i: usize, time: f64, fault: &Fault, figures_to: f64) {
        self.summary.controllers[i].fault = Some(FaultRecord {
            time,
            cause: fault.to_string(),
            figures_to,
        });
    }

    /// Controller `i`'s first sample of its state, in `frame`: it declares its reaching bounds.
    pub fn first_sample(&mut self, i: usize, frame: &Frame) {
        let sample = Sample {
            index: i,
            frame,
            declared: &self.controllers[i],
        };
        sample.reaching_bounds(&mut self.summary.controllers[i]);
    }

    /// The settling bands on |η1| per channel, channel units, and the start of the steady-state
    /// window, s: what [`ChannelFigures`] kept elsewhere are observed with.
    pub fn windows(&self) -> (PerChannel<f64>, f64) {
        (self.bands, self.summary.steady_from)
    }

    /// The time the run reached, s (what [`Self::observe`] takes of a frame's time, for runs
    /// whose figures are kept in lanes).
    pub fn reach(&mut self, simulated_time: f64) {
        self.summary.simulated_time = simulated_time;
    }

    /// Controller `i`'s tally and channels' figures as runs in lanes kept them of every frame,
    /// in place of [`Self::observe_controller`] but for faults ([`Self::record_fault`]) and the
    /// first sample ([`Self::first_sample`]).
    pub fn keep(&mut self, i: usize, tally: Tally<f64>, figures: PerChannel<ChannelFigures<f64>>) {
        self.tallies[i] = tally;
        self.figures[i] = figures;
    }

    /// Controller `i`'s safety filter's counts over the run (kept with its figures in lanes).
    pub fn keep_filter(&mut self, i: usize, totals: Option<FilterTotals>) {
        self.filters[i] = totals;
    }

    /// The summary of every frame observed; `interrupted` says the run was stopped before its
    /// end.
    pub fn finish(self, interrupted: bool) -> Summary {
        let mut summary = self.summary;
        summary.interrupted = interrupted;
        let steady_from = summary.steady_from;
        for (controller, filter) in summary.controllers.iter_mut().zip(&self.filters) {
            controller.safety_filter = filter.map(FilterSummary::from);
        }
        for (controller, acc) in summary.controllers.iter_mut().zip(&self.positions) {
            if let Some(position) = &mut controller.position {
                acc.finish(position);
            }
        }
        for ((controller, span), figures) in summary.controllers.iter_mut().zip(&self.tallies).zip(&self.figures) {
            controller.end_time = span.end_time;
            controller.clamped_steps = span.clamped_steps as u64;
            if let Some(saturation) = &mut controller.rotor_saturation {
                *saturation = span.saturation;
            }
            if span.samples == 0.0 {
                continue;
            }
            let input_span = span.last_input_time - span.first_time;
            let steady_span = span.last_input_time - steady_from;
            for (m, f) in controller.channels.values_mut().zip(figures.values()) {
                m.max_abs_output = f.max_abs_output;
                m.margin = f.margin;
                m.time_outside_constraint = f.time_outside;
                m.constraint_held = f.time_outside == 0.0;
                m.max_abs_error = f.max_abs_error;
                m.reaching_time = Some(f.reaching_time).filter(|t| !t.is_nan());
                m.rms_error = (f.sum_sq_error / span.samples).sqrt();
                m.chattering = if input_span > 0.0 {
                    f.total_variation / input_span
                } else {
                    0.0
                };
                m.steady_chattering = if steady_span > 0.0 {
                    f.steady_variation / steady_span
                } else {
                    0.0
                };
                m.settling_time = match f.last_outside_band {
                    last if last.is_nan() => Some(span.first_time),
                    last if last < span.last_time => Some(last + self.dt),
                    _ => None,
                };
            }
        }
        summary
    }
}
