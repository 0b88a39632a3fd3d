//! Disturbances δ(t) per channel: a sum of a constant, a sinusoid, a gust and seeded noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::channel::{Channel, PerChannel};
use crate::lanes::Real;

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
    /// Its deterministic parts as numbers ([`DisturbanceParts`]).
    pub fn parts(&self) -> DisturbanceParts {
        let (gust_start, gust_end, gust_magnitude) = self.gust.map_or((f64::INFINITY, f64::INFINITY, 0.0), |g| {
            (g.start, g.start + g.duration, g.magnitude)
        });
        DisturbanceParts {
            constant: self.constant,
            amplitude: self.amplitude,
            omega: self.omega,
            phase: self.phase,
            gust_start,
            gust_end,
            gust_magnitude,
        }
    }

    /// sup |δ(t)| over all t: what Assumption 1's L_δ must cover for the guarantees to hold.
    pub fn bound(&self) -> f64 {
        self.constant.abs() + self.amplitude.abs() + self.noise.abs() + self.gust.map_or(0.0, |g| g.magnitude.abs())
    }

    /// A bound on |δ̇|: |amplitude · omega|, or infinite when δ jumps (noise, a gust).
    pub fn rate_bound(&self) -> f64 {
        if self.noise != 0.0 || self.gust.is_some_and(|g| g.magnitude != 0.0) {
            f64::INFINITY
        } else {
            (self.amplitude * self.omega).abs()
        }
    }
}

/// A disturbance's deterministic parts as numbers: one run's (`V = f64`) or, over lanes, W runs'
/// ([`crate::lanes::Lanes`]). The gust is its window [start, end) (s) and magnitude; without one, an
/// empty window at +∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceParts<V = f64> {
    pub constant: V,
    pub amplitude: V,
    /// rad/s.
    pub omega: V,
    /// rad.
    pub phase: V,
    pub gust_start: V,
    pub gust_end: V,
    pub gust_magnitude: V,
}

impl<V: Real> DisturbanceParts<V> {
    /// ω t + φ (rad) in each lane.
    #[inline(always)]
    pub fn lane_argument(&self, t: V) -> V {
        self.omega * t + self.phase
    }

    /// constant + amplitude · `sine` (none where the amplitude is 0) + the gust at `t`, in each
    /// lane.
    #[inline(always)]
    pub fn lane_compose(&self, t: V, sine: V) -> V {
        let zero = t.splat(0.0);
        let wave = V::select(self.amplitude.equals(zero), zero, self.amplitude * sine);
        let gusting = !t.less_than(self.gust_start) & t.less_than(self.gust_end);
        let gust = V::select(gusting, self.gust_magnitude, zero);
        self.constant + wave + gust
    }
}

crate::lanewise!(DisturbanceParts {
    constant,
    amplitude,
    omega,
    phase,
    gust_start,
    gust_end,
    gust_magnitude
});

/// δ's noise for all four channels, drawn once per step and held over it, from each channel's own
/// stream; the deterministic parts are the stepper's, in lanes (`sim/step/disturbances.rs`).
/// Every controller in a run sees the same values.
#[derive(Debug, Clone)]
pub struct DisturbanceSource {
    channels: PerChannel<Disturbance>,
    generators: PerChannel<ChaCha8Rng>,
    held_noise: PerChannel<f64>,
}

impl DisturbanceSource {
    /// Start at t = 0. `seed` makes the noise reproducible; each channel draws from its own stream.
    pub fn new(channels: PerChannel<Disturbance>, seed: u64) -> Self {
        let mut stream = 0;
        let generators = PerChannel::from_fn(|_| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(stream);
            stream += 1;
            rng
        });
        let mut source = Self {
            channels,
            generators,
            held_noise: PerChannel::default(),
        };
        source.draw_noise();
        source
    }

    /// The noise held over the current step, per channel.
    pub fn held_noise(&self) -> PerChannel<f64> {
        self.held_noise
    }

    /// Each channel's disturbance.
    pub fn channels(&self) -> &PerChannel<Disturbance> {
        &self.channels
    }

    /// The noise held over the current step, per channel; then the next step's is drawn.
    pub fn take_noise(&mut self) -> PerChannel<f64> {
        let held = self.held_noise;
        self.draw_noise();
        held
    }

    fn draw_noise(&mut self) {
        for channel in Channel::ALL {
            let half_width = self.channels[channel].noise;
            self.held_noise[channel] = if half_width > 0.0 {
                half_width * self.generators[channel].random_range(-1.0..=1.0)
            } else {
                0.0
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_drawn_anew_for_each_step_from_each_channels_stream() {
        let noisy = Disturbance {
            noise: 0.5,
            ..Default::default()
        };
        let mut source = DisturbanceSource::new(PerChannel::from_fn(|_| noisy), 3);
        let first = source.take_noise();
        let second = source.take_noise();
        assert_ne!(second, first, "a new draw");
        let roll = first[Channel::Roll];
        assert!(roll.abs() <= 0.5 && roll != 0.0);
        // Each channel draws from its own stream.
        assert_ne!(first[Channel::Roll], first[Channel::Pitch]);
    }

    #[test]
    fn the_same_seed_gives_the_same_noise() {
        let noisy = PerChannel::from_fn(|_| Disturbance {
            noise: 1.0,
            ..Default::default()
        });
        let draws = |seed| {
            let mut source = DisturbanceSource::new(noisy, seed);
            (0..100).map(|_| source.take_noise()[Channel::Yaw]).collect::<Vec<_>>()
        };
        assert_eq!(draws(11), draws(11));
        assert_ne!(draws(11), draws(12));
    }
}
