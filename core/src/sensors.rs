//! What the controllers see: each channel's output and rate as a sensor measures them, the true
//! value plus seeded Gaussian noise and a constant bias, optionally delayed by whole control
//! samples. Off by default: the paper's controllers see the true state.

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

use crate::channel::{Channel, PerChannel};
use crate::plant::State;

/// One channel's sensor. In a scenario: `sensor = { noise = 0.002, rate_noise = 0.02 }` in a
/// `[channels.*]` table.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sensor {
    /// Standard deviation of the Gaussian noise on y, channel units (rad or m), ≥ 0. Default 0.
    pub noise: f64,
    /// Standard deviation of the Gaussian noise on ẏ, channel units per s, ≥ 0. Default 0.
    pub rate_noise: f64,
    /// Constant bias on y, channel units. Default 0.
    pub bias: f64,
    /// Constant bias on ẏ, channel units per s. Default 0.
    pub rate_bias: f64,
    /// Delay, s: a whole number of control periods, ≥ 0. Default 0.
    pub delay: f64,
}

impl Sensor {
    pub fn is_ideal(&self) -> bool {
        *self == Sensor::default()
    }
}

/// A measured (y, ẏ).
pub type Reading = [f64; 2];

/// The sensors of every channel: noise drawn once per control sample and shared by every
/// controller's vehicle (so that they are compared under the same noise), and each channel's
/// delay in control samples.
#[derive(Debug, Clone)]
pub struct Sensors {
    sensors: PerChannel<Sensor>,
    delays: PerChannel<usize>,
    generators: PerChannel<ChaCha8Rng>,
    normals: PerChannel<[Option<Normal<f64>>; 2]>,
}

/// The first ChaCha stream of the sensor noise (the disturbance uses 0–3, the motors 32–35).
const STREAM: u64 = 16;

impl Sensors {
    /// `delays` are in control samples; validation made sure each sensor's delay is a whole
    /// number of them.
    pub fn new(sensors: PerChannel<Sensor>, delays: PerChannel<usize>, seed: u64) -> Self {
        let mut stream = STREAM;
        let generators = PerChannel::from_fn(|_| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(stream);
            stream += 1;
            rng
        });
        let normal = |std: f64| (std > 0.0).then(|| Normal::new(0.0, std).ok()).flatten();
        let normals = sensors.map(|s| [normal(s.noise), normal(s.rate_noise)]);
        Self {
            sensors,
            delays,
            generators,
            normals,
        }
    }

    /// Whether every sensor is perfect: the controllers then see the true state.
    pub fn is_ideal(&self) -> bool {
        self.sensors.values().all(Sensor::is_ideal)
    }

    /// The longest delay, in control samples.
    pub fn longest_delay(&self) -> usize {
        self.delays.values().copied().max().unwrap_or(0)
    }

    /// The next control sample's noise and bias per channel, to add to the true (y, ẏ).
    pub fn draw(&mut self) -> PerChannel<Reading> {
        PerChannel::from_fn(|channel| {
            let s = &self.sensors[channel];
            let rng = &mut self.generators[channel];
            let [value, rate] = self.normals[channel].map(|n| n.map_or(0.0, |n| n.sample(rng)));
            [s.bias + value, s.rate_bias + rate]
        })
    }

    /// What a controller sees of `x` this sample: `offsets` (from [`Self::draw`]) added, then
    /// each channel's reading from its delay ago, from `history` (newest last, as
    /// [`DelayLine`] keeps it).
    pub fn measure(&self, x: &State, offsets: &PerChannel<Reading>, history: &mut DelayLine) -> PerChannel<Reading> {
        let now = PerChannel::from_fn(|c| [x.output(c) + offsets[c][0], x.rate(c) + offsets[c][1]]);
        history.push(now);
        PerChannel::from_fn(|c| history.back(c, self.delays[c]))
    }
}

/// One controller's recent readings, for delayed sensors. Before a delay's worth of samples has
/// been read, the oldest one stands in.
#[derive(Debug, Clone)]
pub struct DelayLine {
    readings: VecDeque<PerChannel<Reading>>,
    capacity: usize,
}

impl DelayLine {
    /// Room for readings up to `longest_delay` samples old.
    pub fn new(longest_delay: usize) -> Self {
        Self {
            readings: VecDeque::with_capacity(longest_delay + 1),
            capacity: longest_delay + 1,
        }
    }

    fn push(&mut self, reading: PerChannel<Reading>) {
        if self.readings.len() == self.capacity {
            self.readings.pop_front();
        }
        self.readings.push_back(reading);
    }

    /// `channel`'s reading `age` samples old (the oldest kept, if there are fewer); the last
    /// push guarantees there is one.
    fn back(&self, channel: Channel, age: usize) -> Reading {
        let newest = self.readings.len().saturating_sub(1);
        self.readings
            .get(newest.saturating_sub(age))
            .map_or([f64::NAN; 2], |reading| reading[channel])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(y: f64) -> State {
        let mut x = State::zeros();
        for channel in Channel::ALL {
            x.set_output(channel, y, 10.0 * y);
        }
        x
    }

    #[test]
    fn a_delayed_sensor_reads_the_state_of_that_many_samples_ago() {
        let mut delays = PerChannel::default();
        delays[Channel::Pitch] = 2;
        let model = Sensors::new(PerChannel::default(), delays, 1);
        let mut history = DelayLine::new(model.longest_delay());
        let offsets = PerChannel::default();
        let read: Vec<PerChannel<Reading>> = (0..5)
            .map(|k| model.measure(&state(k as f64), &offsets, &mut history))
            .collect();
        for (k, reading) in read.iter().enumerate() {
            assert_eq!(reading[Channel::Roll], [k as f64, 10.0 * k as f64], "undelayed");
            let seen = k.saturating_sub(2) as f64;
            assert_eq!(
                reading[Channel::Pitch],
                [seen, 10.0 * seen],
                "2 samples late, the first held"
            );
        }
    }

    #[test]
    fn noise_and_bias_are_seeded_and_per_channel() {
        let mut sensors = PerChannel::default();
        sensors[Channel::Yaw] = Sensor {
            noise: 0.01,
            bias: 0.5,
            ..Default::default()
        };
        let draws = |seed| {
            let mut model = Sensors::new(sensors, PerChannel::default(), seed);
            (0..3000).map(|_| model.draw()).collect::<Vec<_>>()
        };
        let a = draws(3);
        assert_eq!(a, draws(3));
        assert_ne!(a, draws(4));
        assert!(
            a.iter()
                .all(|d| d[Channel::Roll] == [0.0, 0.0] && d[Channel::Yaw][1] == 0.0)
        );
        let yaw: Vec<f64> = a.iter().map(|d| d[Channel::Yaw][0] - 0.5).collect();
        let mean = yaw.iter().sum::<f64>() / yaw.len() as f64;
        let std = (yaw.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / yaw.len() as f64).sqrt();
        assert!(mean.abs() < 1e-3 && (std - 0.01).abs() < 1e-3, "mean {mean}, std {std}");
    }
}
