//! `"thrust_attitude"`: U1 and the angles φ_d, θ_d, ψ_d, flown by the attitude loop at every
//! simulation step.

use super::{Action, InnerLoop, LevelSpec};
use crate::control::Command;

/// π/3, rad: the tilt an agent may ask for.
const TILT: f64 = std::f64::consts::FRAC_PI_3;

pub const SPEC: LevelSpec = LevelSpec {
    name: "thrust_attitude",
    numbers: "U1 N, then φ_d, θ_d, ψ_d rad",
    command: |[thrust, a, b, c]| Command::ThrustAttitude {
        thrust,
        attitude: [a, b, c],
    },
    numbers_of: |command| match command {
        Command::ThrustAttitude {
            thrust,
            attitude: [a, b, c],
        } => Some([*thrust, *a, *b, *c]),
        _ => None,
    },
    action: Action::Attitude([TILT, TILT, std::f64::consts::PI]),
    tracked: true,
};

/// The attitude loop: a PD, a = kp (θ_d − θ) − kd θ̇, so each angle obeys
/// θ̈ + kd θ̇ + kp θ = kp θ_d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeLoop {
    /// kp, 1/s². Default 400 = ω², with ω = 20 rad/s (ten times the paper's c1 = 2 1/s).
    pub kp: f64,
    /// kd, 1/s. Default 40 = 2ω: critically damped, no overshoot towards a held angle.
    pub kd: f64,
}

impl Default for AttitudeLoop {
    fn default() -> Self {
        Self { kp: 400.0, kd: 40.0 }
    }
}

/// The yaw error is not wrapped, like the outer laws' errors.
impl InnerLoop for AttitudeLoop {
    fn acceleration(&self, wanted: f64, angle: f64, rate: f64) -> f64 {
        self.kp * (wanted - angle) - self.kd * rate
    }
}
