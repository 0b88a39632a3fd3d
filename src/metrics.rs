//! The summary of a run, accumulated online in O(1) memory per controller and channel.

use std::fmt::Write as _;

use serde::Serialize;

use crate::channel::Channel;
use crate::control::SlidingLaw;
use crate::scenario::Scenario;
use crate::sim::Frame;

/// One channel of one controller.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelMetrics {
    pub channel: &'static str,
    pub unit: &'static str,
    /// max |y| over the run, channel units.
    pub max_abs_output: f64,
    /// h_c, channel units.
    pub constraint: f64,
    /// max |y| ≤ h_c.
    pub constraint_held: bool,
    /// Time spent with |y| > h_c, s.
    pub time_outside_constraint: f64,
    /// max |η1|, channel units.
    pub max_abs_error: f64,
    /// h_b, channel units.
    pub barrier: f64,
    /// First time σ reached or crossed 0, s; none if it never did.
    pub reaching_time: Option<f64>,
    /// The law's bound on the reaching time (eq. 30 / eq. 46), s.
    pub reaching_bound: f64,
    /// Time after which |η1| stayed within the settling band, s; none if it ended outside.
    pub settling_time: Option<f64>,
    /// Settling band on |η1|, channel units.
    pub settling_band: f64,
    /// √(mean η1²), channel units.
    pub rms_error: f64,
    /// Total variation of the channel's input per second of run, input units per s.
    pub chattering: f64,
    /// The same over the steady-state window (from `metrics.steady_from`), input units per s:
    /// chattering once the transient is over.
    pub steady_chattering: f64,
    #[serde(skip)]
    state: Accumulator,
}

impl ChannelMetrics {
    /// Take output `y` into max|y| and the constraint; true when it is outside |y| ≤ h_c.
    fn observe_output(&mut self, y: f64) -> bool {
        self.max_abs_output = self.max_abs_output.max(y.abs());
        let outside = y.abs() > self.constraint;
        self.constraint_held &= !outside;
        outside
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Accumulator {
    samples: u64,
    sum_sq_error: f64,
    total_variation: f64,
    steady_variation: f64,
    previous_input: Option<f64>,
    previous_sigma: Option<f64>,
    last_outside_band: Option<f64>,
    first_time: f64,
    last_time: f64,
}

/// One controller's metrics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerMetrics {
    pub name: String,
    pub law: &'static str,
    pub channels: Vec<ChannelMetrics>,
    /// Steps in which at least one rotor had to be clamped at Ω = 0.
    pub clamped_steps: u64,
    /// Simulated time this controller ran to, s.
    pub end_time: f64,
    /// Why the controller stopped early, if it did: (time in s, cause).
    pub fault: Option<Fault>,
    #[serde(skip)]
    laws: [SlidingLaw; 4],
}

/// When and why a controller stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fault {
    pub time: f64,
    pub cause: String,
}

/// The whole run's metrics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    pub scenario: String,
    /// Simulated time covered, s.
    pub simulated_time: f64,
    /// Whether the run was stopped (signal) before its end.
    pub interrupted: bool,
    pub controllers: Vec<ControllerMetrics>,
    /// Start of the steady-state window, s.
    pub steady_from: f64,
    #[serde(skip)]
    dt: f64,
}

impl Metrics {
    pub fn new(scenario: &Scenario) -> Self {
        let controllers = scenario
            .controllers
            .iter()
            .map(|spec| ControllerMetrics {
                name: spec.name.clone(),
                law: spec.controller.laws[0].law.name(),
                channels: Channel::ALL
                    .iter()
                    .map(|&channel| {
                        let c = &scenario.channels[channel as usize];
                        ChannelMetrics {
                            channel: channel.name(),
                            unit: channel.unit(),
                            max_abs_output: 0.0,
                            constraint: c.constraint,
                            constraint_held: true,
                            time_outside_constraint: 0.0,
                            max_abs_error: 0.0,
                            barrier: c.barrier,
                            reaching_time: None,
                            reaching_bound: f64::NAN,
                            settling_time: None,
                            settling_band: scenario.metrics.settling_band * c.barrier,
                            rms_error: 0.0,
                            chattering: 0.0,
                            steady_chattering: 0.0,
                            state: Accumulator::default(),
                        }
                    })
                    .collect(),
                clamped_steps: 0,
                end_time: 0.0,
                fault: None,
                laws: spec.controller.laws,
            })
            .collect();
        Self {
            scenario: scenario.name.clone(),
            simulated_time: 0.0,
            interrupted: false,
            controllers,
            steady_from: scenario.metrics.steady_from.unwrap_or(scenario.duration / 2.0),
            dt: scenario.dt,
        }
    }

    /// Take one frame into account.
    pub fn observe(&mut self, frame: &Frame) {
        let t = frame.time;
        self.simulated_time = t;
        for (i, fault) in &frame.faults {
            let metrics = &mut self.controllers[*i];
            metrics.fault = Some(Fault {
                time: t,
                cause: fault.to_string(),
            });
            metrics.end_time = t;
            // The state that faulted still happened: it counts for the constraint and the error.
            let state = &frame.vehicles[*i].state;
            for channel in Channel::ALL {
                let m = &mut metrics.channels[channel as usize];
                m.observe_output(channel.output(state).0);
            }
            if let crate::sim::Fault::Barrier(b) = fault {
                let m = &mut metrics.channels[b.channel as usize];
                m.max_abs_error = m.max_abs_error.max(b.outside.eta1.abs());
            }
        }
        for (metrics, vehicle) in self.controllers.iter_mut().zip(&frame.vehicles) {
            if !vehicle.active {
                continue;
            }
            metrics.end_time = t;
            metrics.clamped_steps += u64::from(vehicle.clamped > 0);
            for channel in Channel::ALL {
                let m = &mut metrics.channels[channel as usize];
                let signals = &vehicle.command.channels[channel as usize];
                let (y, _) = channel.output(&vehicle.state);
                let e = signals.errors;
                if m.observe_output(y) {
                    m.time_outside_constraint += self.dt;
                }
                let acc = &mut m.state;
                if acc.samples == 0 {
                    acc.first_time = t;
                    m.reaching_bound = metrics.laws[channel as usize].reaching_bound(&e);
                }
                m.max_abs_error = m.max_abs_error.max(e.eta1.abs());
                if m.reaching_time.is_none() {
                    match acc.previous_sigma {
                        _ if e.sigma == 0.0 => m.reaching_time = Some(t),
                        Some(previous) if previous.signum() != e.sigma.signum() => m.reaching_time = Some(t),
                        _ => {}
                    }
                }
                acc.previous_sigma = Some(e.sigma);
                if e.eta1.abs() > m.settling_band {
                    acc.last_outside_band = Some(t);
                }
                acc.samples += 1;
                acc.sum_sq_error += e.eta1 * e.eta1;
                if let Some(previous) = acc.previous_input {
                    let variation = (signals.input - previous).abs();
                    acc.total_variation += variation;
                    if t > self.steady_from {
                        acc.steady_variation += variation;
                    }
                }
                acc.previous_input = Some(signals.input);
                acc.last_time = t;
            }
        }
    }

    /// Derive the per-run figures (RMS, chattering, settling) from what was observed.
    pub fn finish(&mut self) {
        for m in self.controllers.iter_mut().flat_map(|c| c.channels.iter_mut()) {
            let acc = &m.state;
            if acc.samples == 0 {
                continue;
            }
            m.rms_error = (acc.sum_sq_error / acc.samples as f64).sqrt();
            let span = acc.last_time - acc.first_time;
            m.chattering = if span > 0.0 { acc.total_variation / span } else { 0.0 };
            let steady_span = acc.last_time - self.steady_from;
            m.steady_chattering = if steady_span > 0.0 {
                acc.steady_variation / steady_span
            } else {
                0.0
            };
            m.settling_time = match acc.last_outside_band {
                None => Some(acc.first_time),
                Some(last) if last < acc.last_time => Some(last + self.dt),
                Some(_) => None,
            };
        }
    }
}

impl Metrics {
    /// The summary as a fixed-width text table, one row per controller and channel.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let opt = |v: Option<f64>| v.map_or("never".to_owned(), |v| format!("{v:.3}"));
        let _ = writeln!(
            out,
            "{:<16} {:<8} {:>9} {:>7} {:>5} {:>9} {:>7} {:>8} {:>8} {:>8} {:>9} {:>11} {:>11}",
            "controller",
            "channel",
            "max|y|",
            "h_c",
            "held",
            "max|η1|",
            "h_b",
            "reach s",
            "bound s",
            "settle s",
            "RMS η1",
            "TV(u)/s",
            "steady TV/s"
        );
        for c in &self.controllers {
            for m in &c.channels {
                let _ = writeln!(
                    out,
                    "{:<16} {:<8} {:>9.4} {:>7.3} {:>5} {:>9.4} {:>7.3} {:>8} {:>8.3} {:>8} {:>9.5} {:>11.4} {:>11.4}",
                    c.name,
                    m.channel,
                    m.max_abs_output,
                    m.constraint,
                    if m.constraint_held { "yes" } else { "NO" },
                    m.max_abs_error,
                    m.barrier,
                    opt(m.reaching_time),
                    m.reaching_bound,
                    opt(m.settling_time),
                    m.rms_error,
                    m.chattering,
                    m.steady_chattering
                );
            }
            if c.clamped_steps > 0 {
                let _ = writeln!(
                    out,
                    "{:<16} rotors clamped at Ω = 0 in {} steps",
                    c.name, c.clamped_steps
                );
            }
            if let Some(fault) = &c.fault {
                let _ = writeln!(
                    out,
                    "{:<16} STOPPED at t = {:.3} s: {}",
                    c.name, fault.time, fault.cause
                );
            }
        }
        let _ = writeln!(
            out,
            "TV(u)/s: total variation of the channel's input per second (chattering); steady: from t = {} s",
            self.steady_from
        );
        if self.interrupted {
            let _ = writeln!(
                out,
                "interrupted at t = {:.3} s: the figures cover what ran",
                self.simulated_time
            );
        }
        out
    }
}
