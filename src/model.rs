//! The quadrotor: vehicle parameters, the 12-state plant of eq. 12 (MODEL.md) and the rotor mixer
//! of eqs. 7–10.
//!
//! Conventions: the state is `[φ, φ̇, θ, θ̇, ψ, ψ̇, z, ż, x, ẋ, y, ẏ]` with z pointing DOWN (NED),
//! angles in rad, positions in m. The input is `[U1, U2, U3, U4]`: total thrust (N) and the roll,
//! pitch and yaw torques (N·m).

use nalgebra::{SVector, Vector4};
use serde::Deserialize;

use crate::channel::{Attitude, Channel};

/// The 12-state plant state `[φ, φ̇, θ, θ̇, ψ, ψ̇, z, ż, x, ẋ, y, ẏ]`.
pub type State = SVector<f64, 12>;

/// The plant input `[U1, U2, U3, U4]` (N, N·m, N·m, N·m).
pub type Inputs = Vector4<f64>;

/// Indices of the uncontrolled horizontal states.
pub const X: usize = 8;
pub const X_DOT: usize = 9;
pub const Y: usize = 10;
pub const Y_DOT: usize = 11;

/// Physical parameters of the vehicle. Defaults: the OS4 quadrotor of Bouabdallah & Siegwart
/// (ICRA 2005), the paper's reference [35], as fixed by MODEL.md.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Vehicle {
    /// Mass m, kg. Default 0.65.
    pub mass: f64,
    /// Gravitational acceleration g, m/s². Default 9.81.
    pub gravity: f64,
    /// Arm length l (centre to rotor), m. Default 0.23.
    pub arm_length: f64,
    /// Roll moment of inertia Ix, kg·m². Default 7.5e-3.
    pub ix: f64,
    /// Pitch moment of inertia Iy, kg·m². Default 7.5e-3.
    pub iy: f64,
    /// Yaw moment of inertia Iz, kg·m². Default 1.3e-2.
    pub iz: f64,
    /// Rotor inertia Jr, kg·m². Default 6e-5.
    pub rotor_inertia: f64,
    /// Thrust coefficient b, N·s². Default 3.13e-5.
    pub thrust_coefficient: f64,
    /// Drag (yaw torque) coefficient d, N·m·s². Default 7.5e-7.
    pub drag_coefficient: f64,
}

impl Default for Vehicle {
    fn default() -> Self {
        Self {
            mass: 0.65,
            gravity: 9.81,
            arm_length: 0.23,
            ix: 7.5e-3,
            iy: 7.5e-3,
            iz: 1.3e-2,
            rotor_inertia: 6e-5,
            thrust_coefficient: 3.13e-5,
            drag_coefficient: 7.5e-7,
        }
    }
}

impl Vehicle {
    /// Thrust that holds the vehicle level and still: U1 = m g, N.
    pub fn hover_thrust(&self) -> f64 {
        self.mass * self.gravity
    }

    /// The lumped coefficients a1..a5, b1..b3 of eq. 12.
    pub fn coefficients(&self) -> Coefficients {
        Coefficients {
            a1: (self.iy - self.iz) / self.ix,
            a2: self.rotor_inertia / self.ix,
            a3: (self.iz - self.ix) / self.iy,
            a4: self.rotor_inertia / self.iy,
            a5: (self.ix - self.iy) / self.iz,
            b1: self.arm_length / self.ix,
            b2: self.arm_length / self.iy,
            b3: 1.0 / self.iz,
            mass: self.mass,
            gravity: self.gravity,
        }
    }

    /// Rotor speeds Ω1..Ω4 (rad/s) that realise `u`, inverting eqs. 7–10. A rotor whose Ω² would
    /// be negative is clamped to zero; the result says how many were.
    pub fn rotor_speeds(&self, u: &Inputs) -> RotorSpeeds {
        let (b, d) = (self.thrust_coefficient, self.drag_coefficient);
        let thrust = u[0] / (4.0 * b);
        let (roll, pitch, yaw) = (u[1] / (2.0 * b), u[2] / (2.0 * b), u[3] / (4.0 * d));
        let squared = [
            thrust + pitch - yaw,
            thrust - roll + yaw,
            thrust - pitch - yaw,
            thrust + roll + yaw,
        ];
        let mut clamped = 0;
        let speeds = squared.map(|s| {
            if s < 0.0 {
                clamped += 1;
                0.0
            } else {
                s.sqrt()
            }
        });
        RotorSpeeds { speeds, clamped }
    }

    /// The inputs U1..U4 that rotor speeds Ω1..Ω4 (rad/s) produce, eqs. 7–10.
    pub fn inputs_from_rotor_speeds(&self, speeds: &[f64; 4]) -> Inputs {
        let [w1, w2, w3, w4] = speeds.map(|w| w * w);
        let (b, d) = (self.thrust_coefficient, self.drag_coefficient);
        Inputs::new(
            b * (w1 + w2 + w3 + w4),
            b * (w4 - w2),
            b * (w1 - w3),
            d * (-w1 + w2 - w3 + w4),
        )
    }
}

/// Rotor speeds from the mixer, with how many rotors had to be clamped at Ω = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorSpeeds {
    /// Ω1..Ω4, rad/s.
    pub speeds: [f64; 4],
    /// Rotors whose Ω² would have been negative.
    pub clamped: u32,
}

impl RotorSpeeds {
    /// The gyroscopic rotor speed Ωr = −Ω1 + Ω2 − Ω3 + Ω4, rad/s.
    pub fn residual(&self) -> f64 {
        let [w1, w2, w3, w4] = self.speeds;
        -w1 + w2 - w3 + w4
    }
}

/// The lumped coefficients of eq. 12, derived once from a [`Vehicle`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    pub a4: f64,
    pub a5: f64,
    pub b1: f64,
    pub b2: f64,
    pub b3: f64,
    /// m, kg.
    pub mass: f64,
    /// g, m/s².
    pub gravity: f64,
}

impl Coefficients {
    /// ẋ of eq. 12 with the corrections of MODEL.md: each controlled channel is ξ̈ = f + g u + δ
    /// (the same f and g the controllers use), x and y follow the thrust direction (NED).
    /// `omega_r` is Ωr (rad/s), `disturbance` is δ per channel in [`Channel::ALL`] order.
    pub fn derivative(&self, x: &State, u: &Inputs, omega_r: f64, disturbance: &[f64; 4]) -> State {
        self.derivative_with(x, &Attitude::of(x), u, omega_r, disturbance)
    }

    /// [`Self::derivative`] with the attitude's trigonometry already computed for `x`.
    pub fn derivative_with(
        &self,
        x: &State,
        attitude: &Attitude,
        u: &Inputs,
        omega_r: f64,
        disturbance: &[f64; 4],
    ) -> State {
        let mut dx = State::zeros();
        for channel in Channel::ALL {
            let i = channel.state_index();
            let k = channel as usize;
            dx[i] = x[i + 1];
            dx[i + 1] = channel.drift(self, x, omega_r)
                + channel.input_gain(self, attitude) * u[channel.input_index()]
                + disturbance[k];
        }
        let Attitude {
            sin_phi,
            cos_phi,
            sin_theta,
            sin_psi,
            cos_psi,
            ..
        } = *attitude;
        let specific_thrust = u[0] / self.mass;
        dx[X] = x[X_DOT];
        dx[X_DOT] = -(sin_phi * sin_psi + cos_phi * sin_theta * cos_psi) * specific_thrust;
        dx[Y] = x[Y_DOT];
        dx[Y_DOT] = -(-sin_phi * cos_psi + cos_phi * sin_theta * sin_psi) * specific_thrust;
        dx
    }
}
