//! Disturbances δ(t) per channel: a sum of a constant, a sinusoid, a gust and seeded noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::channel::{Channel, PerChannel};
use crate::integrate::StagePoint;
use crate::lanes::{Real, sin1};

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
        let sine = self.argument(t).map_or(0.0, sin1);
        self.parts().lane_compose(t, sine)
    }

    /// ω t + φ: the argument of the sinusoid at `t`, rad; none without a sinusoid (amplitude 0).
    pub fn argument(&self, t: f64) -> Option<f64> {
        (self.amplitude != 0.0).then(|| self.parts().lane_argument(t))
    }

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

/// δ for all four channels: the deterministic parts are evaluated at the RK4 stage points, the
/// noise is drawn once per step and held. Every controller in a run sees the same values.
#[derive(Debug, Clone)]
pub struct DisturbanceSource {
    channels: PerChannel<Disturbance>,
    generators: PerChannel<ChaCha8Rng>,
    held_noise: PerChannel<f64>,
    /// The deterministic parts at the current time: the next step's start, already evaluated.
    deterministic: PerChannel<f64>,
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
        let deterministic = channels.map(|c| c.deterministic(0.0));
        let mut source = Self {
            channels,
            generators,
            held_noise: PerChannel::default(),
            deterministic,
        };
        source.draw_noise();
        source
    }

    /// δ per channel now.
    pub fn now(&self) -> PerChannel<f64> {
        PerChannel::from_fn(|c| self.deterministic[c] + self.held_noise[c])
    }

    /// δ at the three stage points of the RK4 step from `t` (the current time) over `dt`,
    /// evaluated once and shared by every controller's plant. Then moves to `t + dt` and draws
    /// the noise held over the next step.
    pub fn step(&mut self, t: f64, dt: f64) -> StepDisturbance {
        let at = |point: StagePoint| PerChannel::from_fn(|c| self.channels[c].deterministic(point.time(t, dt)));
        let (middle, end) = (at(StagePoint::Middle), at(StagePoint::End));
        let noise = self.take_noise();
        let held = |values: PerChannel<f64>| PerChannel::from_fn(|c| values[c] + noise[c]);
        let step = StepDisturbance {
            start: held(self.deterministic),
            middle: held(middle),
            end: held(end),
        };
        self.deterministic = end;
        step
    }

    /// The noise held over the current step, per channel.
    pub fn held_noise(&self) -> PerChannel<f64> {
        self.held_noise
    }

    /// Each channel's disturbance.
    pub fn channels(&self) -> &PerChannel<Disturbance> {
        &self.channels
    }

    /// The noise held over the current step, per channel; then the next step's is drawn (as
    /// [`Self::step`] does; runs in lanes compose the rest over the lanes).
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

/// δ at the stage points of one RK4 step (see [`DisturbanceSource::step`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepDisturbance {
    start: PerChannel<f64>,
    middle: PerChannel<f64>,
    end: PerChannel<f64>,
}

impl StepDisturbance {
    /// δ per channel at a stage point of the step.
    pub fn at(&self, point: StagePoint) -> &PerChannel<f64> {
        match point {
            StagePoint::Start => &self.start,
            StagePoint::Middle => &self.middle,
            StagePoint::End => &self.end,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine() -> Disturbance {
        Disturbance {
            amplitude: 1.0,
            omega: 3.0,
            phase: 0.2,
            ..Default::default()
        }
    }

    #[test]
    fn each_stage_point_sees_the_signal_at_its_own_time() {
        let mut source = DisturbanceSource::new(PerChannel::from_fn(|_| sine()), 7);
        let (t, dt) = (0.0, 0.1);
        let step = source.step(t, dt);
        for (point, time) in [
            (StagePoint::Start, 0.0),
            (StagePoint::Middle, 0.05),
            (StagePoint::End, 0.1),
        ] {
            for (_, value) in step.at(point).iter() {
                assert_eq!(*value, sine().deterministic(time), "{point:?}");
            }
        }
        // The next step starts where this one ended.
        let next = source.step(t + dt, dt);
        assert_eq!(next.at(StagePoint::Start), step.at(StagePoint::End));
        assert_eq!(source.now(), *next.at(StagePoint::End));
    }

    #[test]
    fn noise_is_held_over_a_step_and_drawn_anew_for_the_next() {
        let noisy = Disturbance {
            noise: 0.5,
            ..Default::default()
        };
        let mut source = DisturbanceSource::new(PerChannel::from_fn(|_| noisy), 3);
        let first = source.step(0.0, 1e-3);
        for point in [StagePoint::Middle, StagePoint::End] {
            assert_eq!(first.at(point), first.at(StagePoint::Start), "held over the step");
        }
        let second = source.step(1e-3, 1e-3);
        assert_ne!(second.at(StagePoint::Start), first.at(StagePoint::Start), "a new draw");
        let roll = first.at(StagePoint::Start)[Channel::Roll];
        assert!(roll.abs() <= 0.5 && roll != 0.0);
        // Each channel draws from its own stream.
        let start = first.at(StagePoint::Start);
        assert_ne!(start[Channel::Roll], start[Channel::Pitch]);
    }

    #[test]
    fn the_same_seed_gives_the_same_noise() {
        let noisy = PerChannel::from_fn(|_| Disturbance {
            noise: 1.0,
            ..Default::default()
        });
        let draws = |seed| {
            let mut source = DisturbanceSource::new(noisy, seed);
            (0..100)
                .map(|k| source.step(k as f64, 1.0).at(StagePoint::Start)[Channel::Yaw])
                .collect::<Vec<_>>()
        };
        assert_eq!(draws(11), draws(11));
        assert_ne!(draws(11), draws(12));
    }
}
