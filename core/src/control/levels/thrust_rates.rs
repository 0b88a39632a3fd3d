//! `"thrust_rates"`: U1 and the rates φ̇_d, θ̇_d, ψ̇_d, flown by the rate loop at every
//! simulation step. The states are the Euler angles and their rates (docs/model.md), so these
//! "body rates" are φ̇, θ̇, ψ̇.

use super::{Action, InnerLoop, LevelSpec};
use crate::control::Command;

pub const SPEC: LevelSpec = LevelSpec {
    name: "thrust_rates",
    numbers: "U1 N, then φ̇_d, θ̇_d, ψ̇_d rad/s",
    command: |[thrust, a, b, c]| Command::ThrustRates {
        thrust,
        rates: [a, b, c],
    },
    numbers_of: |command| match command {
        Command::ThrustRates { thrust, rates: [a, b, c] } => Some([*thrust, *a, *b, *c]),
        _ => None,
    },
    action: Action::Attitude([std::f64::consts::TAU; 3]),
    tracked: true,
};

/// The rate loop: a = k_rate (ω_d − ω), so each rate settles as a first-order lag of time
/// constant 1/k_rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLoop {
    /// k_rate, 1/s. Default 50: a 20 ms lag, ten times faster than the paper's outer loops
    /// (their surfaces' slope c1 = 2 1/s and κ ≤ 5 1/s) and still 20 steps of the paper's 1 ms dt.
    pub gain: f64,
}

impl Default for RateLoop {
    fn default() -> Self {
        Self { gain: 50.0 }
    }
}

impl InnerLoop for RateLoop {
    fn acceleration(&self, wanted: f64, _angle: f64, rate: f64) -> f64 {
        self.gain * (wanted - rate)
    }
}
