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
    pub fn input_gain(self, c: &Coefficients, attitude: &Attitude) -> f64 {
        match self {
            Channel::Roll => c.b1,
            Channel::Pitch => c.b2,
            Channel::Yaw => c.b3,
            Channel::Altitude => -attitude.cos_phi * attitude.cos_theta / c.mass,
        }
    }
}

/// Sines and cosines of φ, θ, ψ: computed once per evaluation of the plant or a controller, as
/// the trigonometry dominates the cost of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    pub sin_phi: f64,
    pub cos_phi: f64,
    pub sin_theta: f64,
    pub cos_theta: f64,
    pub sin_psi: f64,
    pub cos_psi: f64,
}

impl Attitude {
    pub fn of(x: &State) -> Self {
        // libm's sincos shares one argument reduction; `f64::sin_cos` makes two libm calls.
        let (sin_phi, cos_phi) = libm::sincos(x[0]);
        let (sin_theta, cos_theta) = libm::sincos(x[2]);
        let (sin_psi, cos_psi) = libm::sincos(x[4]);
        Self {
            sin_phi,
            cos_phi,
            sin_theta,
            cos_theta,
            sin_psi,
            cos_psi,
        }
    }
}
