//! The four controlled channels. Each is the second-order system of eq. 13,
//! ξ̈ = f(ξ) + g(ξ) u + δ, and differs from the others only in its f, g and input.

use crate::model::{Coefficients, State};

/// A controlled output: roll φ, pitch θ, yaw ψ (rad) or altitude z (m, down).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    Roll = 0,
    Pitch = 1,
    Yaw = 2,
    Altitude = 3,
}

impl Channel {
    /// Every channel, in the order used by every per-channel array in quadviz.
    pub const ALL: [Channel; 4] = [Channel::Roll, Channel::Pitch, Channel::Yaw, Channel::Altitude];

    /// Lower-case name, as used in scenario files and entity paths.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Roll => "roll",
            Channel::Pitch => "pitch",
            Channel::Yaw => "yaw",
            Channel::Altitude => "altitude",
        }
    }

    /// Unit of the output y.
    pub fn unit(self) -> &'static str {
        match self {
            Channel::Altitude => "m",
            _ => "rad",
        }
    }

    /// Index of y in the plant state; ẏ follows it.
    pub fn state_index(self) -> usize {
        2 * self as usize
    }

    /// Index of the channel's input in `[U1, U2, U3, U4]`.
    pub fn input_index(self) -> usize {
        match self {
            Channel::Roll => 1,
            Channel::Pitch => 2,
            Channel::Yaw => 3,
            Channel::Altitude => 0,
        }
    }

    /// Name of the channel's input.
    pub fn input_name(self) -> &'static str {
        ["U2", "U3", "U4", "U1"][self as usize]
    }

    /// Unit of the channel's input.
    pub fn input_unit(self) -> &'static str {
        match self {
            Channel::Altitude => "N",
            _ => "N·m",
        }
    }

    /// (y, ẏ) from the plant state.
    pub fn output(self, x: &State) -> (f64, f64) {
        let i = self.state_index();
        (x[i], x[i + 1])
    }

    /// f(ξ) of MODEL.md's table: the input-free acceleration. `omega_r` is Ωr, rad/s.
    pub fn drift(self, c: &Coefficients, x: &State, omega_r: f64) -> f64 {
        let (phi_dot, theta_dot, psi_dot) = (x[1], x[3], x[5]);
        match self {
            Channel::Roll => c.a1 * theta_dot * psi_dot + c.a2 * theta_dot * omega_r,
            Channel::Pitch => c.a3 * phi_dot * psi_dot - c.a4 * phi_dot * omega_r,
            Channel::Yaw => c.a5 * phi_dot * theta_dot,
            Channel::Altitude => c.gravity,
        }
    }

    /// g(ξ) of MODEL.md's table: how the input enters the acceleration.
    pub fn input_gain(self, c: &Coefficients, x: &State) -> f64 {
        match self {
            Channel::Roll => c.b1,
            Channel::Pitch => c.b2,
            Channel::Yaw => c.b3,
            Channel::Altitude => -x[0].cos() * x[2].cos() / c.mass,
        }
    }
}
