//! Disturbances δ(t) per channel: a sum of a constant, a sinusoid, a gust and seeded noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::channel::Channel;

/// The disturbance on one channel, in the channel's acceleration units (rad/s² or m/s²):
/// δ(t) = constant + amplitude · sin(omega t + phase) + gust(t) + noise_k, every part optional.
/// In a scenario: `disturbance = { amplitude = 1.0, omega = 1.0 }`; omitted, it is zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Disturbance {
    /// Constant part. Default 0.
    pub constant: f64,
    /// Amplitude of the sinusoid. Default 0.
    pub amplitude: f64,
    /// Angular frequency of the sinusoid, rad/s. Default 0.
    pub omega: f64,
    /// Phase of the sinusoid, rad. Default 0.
    pub phase: f64,
    /// Half-width of uniform noise: each step draws a value in [−noise, noise] from the scenario's
    /// seed and holds it over the step. Default 0.
    pub noise: f64,
    /// A rectangular gust, if any. Default none.
    pub gust: Option<Gust>,
}

/// A constant push of `magnitude` from `start` for `duration` (s).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gust {
    /// s. Required.
    pub start: f64,
    /// s, > 0. Required.
    pub duration: f64,
    /// Channel acceleration units. Required.
    pub magnitude: f64,
}

impl Disturbance {
    /// The deterministic part of δ at time `t` (s): everything but the noise.
    pub fn deterministic(&self, t: f64) -> f64 {
        let sine = if self.amplitude == 0.0 {
            0.0
        } else {
            self.amplitude * (self.omega * t + self.phase).sin()
        };
        let gust = match self.gust {
            Some(g) if t >= g.start && t < g.start + g.duration => g.magnitude,
            _ => 0.0,
        };
        self.constant + sine + gust
    }

    /// sup |δ(t)| over all t: what Assumption 1's L_δ must cover for the guarantees to hold.
    pub fn bound(&self) -> f64 {
        self.constant.abs() + self.amplitude.abs() + self.noise.abs() + self.gust.map_or(0.0, |g| g.magnitude.abs())
    }
}

/// δ for all four channels: the deterministic parts are evaluated at the RK4 stage times, the
/// noise is drawn once per step and held. Every controller in a run sees the same values.
#[derive(Debug, Clone)]
pub struct DisturbanceSource {
    channels: [Disturbance; 4],
    generators: [ChaCha8Rng; 4],
    held_noise: [f64; 4],
    /// The deterministic parts at the current time: the next step's start, already evaluated.
    deterministic: [f64; 4],
}

impl DisturbanceSource {
    /// Start at t = 0. `seed` makes the noise reproducible; each channel draws from its own stream.
    pub fn new(channels: [Disturbance; 4], seed: u64) -> Self {
        let generators = Channel::ALL.map(|channel| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(channel as u64);
            rng
        });
        let deterministic = channels.map(|c| c.deterministic(0.0));
        let mut source = Self {
            channels,
            generators,
            held_noise: [0.0; 4],
            deterministic,
        };
        source.draw_noise();
        source
    }

    /// δ per channel now.
    pub fn now(&self) -> [f64; 4] {
        std::array::from_fn(|k| self.deterministic[k] + self.held_noise[k])
    }

    /// δ at the three distinct RK4 stage times of the step from `t` (the current time) over `dt`,
    /// evaluated once and shared by every controller's plant. Then moves to `t + dt` and draws
    /// the noise held over the next step.
    pub fn step(&mut self, t: f64, dt: f64) -> StepDisturbance {
        // The stage times exactly as `integrate::rk4_step` forms them.
        let mid = t + 0.5 * dt;
        let end = t + dt;
        let held = |values: [f64; 4]| std::array::from_fn(|k| values[k] + self.held_noise[k]);
        let mid_values = self.channels.map(|c| c.deterministic(mid));
        let end_values = self.channels.map(|c| c.deterministic(end));
        let step = StepDisturbance {
            start: t,
            mid,
            values: [held(self.deterministic), held(mid_values), held(end_values)],
        };
        self.deterministic = end_values;
        self.draw_noise();
        step
    }

    fn draw_noise(&mut self) {
        for k in 0..4 {
            let half_width = self.channels[k].noise;
            self.held_noise[k] = if half_width > 0.0 {
                half_width * self.generators[k].random_range(-1.0..=1.0)
            } else {
                0.0
            };
        }
    }
}

/// δ at the stage times of one RK4 step (see [`DisturbanceSource::step`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepDisturbance {
    start: f64,
    mid: f64,
    values: [[f64; 4]; 3],
}

impl StepDisturbance {
    /// δ at stage time `time`: the step's start, middle or end.
    pub fn at(&self, time: f64) -> &[f64; 4] {
        if time == self.start {
            &self.values[0]
        } else if time == self.mid {
            &self.values[1]
        } else {
            &self.values[2]
        }
    }
}
