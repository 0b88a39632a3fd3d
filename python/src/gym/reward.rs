//! The reward of a step, a weighted sum of terms (docs/python.md#reward), and the constraint
//! values it and `info["constraint_values"]` read.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadviz_core::channel::Channel;
use quadviz_core::sim::Frame;

use super::spaces::CONSTRAINTS;

/// The weights of the reward's terms (docs/python.md#reward).
#[derive(Clone, Copy)]
pub struct Reward {
    /// −Σ (e / half-width)² over the channels.
    tracking: f64,
    /// −Σ max(0, g) / half-width over the constraint values.
    violation: f64,
    /// −Σ ((a − mid) / half-range)² over the action.
    effort: f64,
    /// + per step survived.
    alive: f64,
    /// − once, when the agent's vehicle stops on a fault (flipped, diverged).
    crash: f64,
}

impl Reward {
    pub fn from_dict(weights: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut reward = Reward {
            tracking: 1.0,
            violation: 10.0,
            effort: 0.0,
            alive: 0.0,
            crash: 100.0,
        };
        for (key, value) in weights.into_iter().flat_map(|d| d.iter()) {
            let name: String = key.extract()?;
            let weight: f64 = value.extract()?;
            let slot = match name.as_str() {
                "tracking" => &mut reward.tracking,
                "violation" => &mut reward.violation,
                "effort" => &mut reward.effort,
                "alive" => &mut reward.alive,
                "crash" => &mut reward.crash,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "reward term {name:?} is not one of \"tracking\", \"violation\", \"effort\", \"alive\", \"crash\""
                    )));
                }
            };
            if !weight.is_finite() {
                return Err(PyValueError::new_err(format!("reward weight {name:?} must be finite")));
            }
            *slot = weight;
        }
        Ok(reward)
    }
}

/// A step's reward, and what ends an episode.
pub struct Scored {
    pub reward: f64,
    /// The agent's vehicle stopped on a fault.
    pub crashed: bool,
    /// A constraint value is positive.
    pub violated: bool,
}

impl Reward {
    /// The reward of the step that led to `frame`, having flown `action` within the box
    /// (`low`, `high`); fills `values` with the constraint values.
    pub fn score(
        &self,
        frame: &Frame,
        agent: usize,
        action: &[f64; 4],
        (low, high): (&[f64; 4], &[f64; 4]),
        values: &mut [f64],
    ) -> Scored {
        let effort: f64 = (0..4)
            .map(|k| {
                let half = 0.5 * (high[k] - low[k]);
                let mid = 0.5 * (high[k] + low[k]);
                if half > 0.0 {
                    ((action[k] - mid) / half).powi(2)
                } else {
                    0.0
                }
            })
            .sum();
        let crashed = !frame.controllers[agent].active;
        let halves = constraints(frame, agent, values);
        let tracking: f64 = Channel::ALL
            .into_iter()
            .zip(halves)
            .map(|(c, half)| {
                let error = frame.controllers[agent].state.output(c) - frame.reference(agent, c).value;
                (error / half).powi(2)
            })
            .sum();
        let violation: f64 = (0..CONSTRAINTS).map(|j| values[j].max(0.0) / halves[j % 4]).sum();
        let mut reward = -self.tracking * tracking - self.violation * violation - self.effort * effort + self.alive;
        if crashed {
            reward -= self.crash;
        }
        Scored {
            // A vehicle gone to NaN scores as a crash.
            reward: if reward.is_finite() { reward } else { -self.crash },
            crashed,
            violated: values.iter().any(|g| *g > 0.0),
        }
    }
}

/// The constraint values of the agent's true outputs in `frame`, and the half-widths that scale
/// each channel's terms (1 in the channel's unit where a bound is infinite).
pub fn constraints(frame: &Frame, agent: usize, values: &mut [f64]) -> [f64; 4] {
    let state = &frame.controllers[agent].state;
    let mut k = 0;
    Channel::ALL.map(|channel| {
        let corridor = &frame.corridors[channel];
        let y = state.output(channel);
        values[k] = y - corridor.upper;
        values[4 + k] = corridor.lower - y;
        k += 1;
        let half = 0.5 * (corridor.upper - corridor.lower);
        if half.is_finite() && half > 0.0 { half } else { 1.0 }
    })
}
