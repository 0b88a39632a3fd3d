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
        let gust = match self.gust {
            Some(g) if t >= g.start && t < g.start + g.duration => g.magnitude,
            _ => 0.0,
        };
        self.constant + self.amplitude * (self.omega * t + self.phase).sin() + gust
    }

    /// sup |δ(t)| over all t: what Assumption 1's L_δ must cover for the guarantees to hold.
    pub fn bound(&self) -> f64 {
        self.constant.abs() + self.amplitude.abs() + self.noise.abs() + self.gust.map_or(0.0, |g| g.magnitude.abs())
    }
}

/// δ for all four channels: the deterministic parts are evaluated at any time (RK4 stages), the
/// noise is drawn once per step and held. Every controller in a run sees the same values.
#[derive(Debug, Clone)]
pub struct DisturbanceSource {
    channels: [Disturbance; 4],
    generators: [ChaCha8Rng; 4],
    held_noise: [f64; 4],
}

impl DisturbanceSource {
    /// `seed` makes the noise reproducible; each channel draws from its own stream.
    pub fn new(channels: [Disturbance; 4], seed: u64) -> Self {
        let generators = Channel::ALL.map(|channel| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(channel as u64);
            rng
        });
        let mut source = Self {
            channels,
            generators,
            held_noise: [0.0; 4],
        };
        source.draw_noise();
        source
    }

    /// Draw the noise held over the next step.
    pub fn draw_noise(&mut self) {
        for k in 0..4 {
            let half_width = self.channels[k].noise;
            self.held_noise[k] = if half_width > 0.0 {
                half_width * self.generators[k].random_range(-1.0..=1.0)
            } else {
                0.0
            };
        }
    }

    /// δ per channel at time `t` (s) within the current step.
    pub fn at(&self, t: f64) -> [f64; 4] {
        std::array::from_fn(|k| self.channels[k].deterministic(t) + self.held_noise[k])
    }
}
