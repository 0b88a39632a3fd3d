//! The quadrotor: vehicle parameters, the 12-state plant of eq. 12 (docs/model.md) with each channel's
//! f and g, and the rotor mixer of eqs. 7–10.
//!
//! Conventions: z points DOWN (NED), angles in rad, positions in m. The input is U1 (total
//! thrust, N) and U2, U3, U4 (roll, pitch and yaw torques, N·m).

mod attitude;
pub mod lanes;
mod mixer;
mod preset;
mod state;

pub use attitude::Attitude;
pub use mixer::{RotorSpeeds, lane_inputs_from_rotor_speeds, lane_residual, lane_rotor_speeds_squared};
pub use preset::Preset;
pub(crate) use state::input_index;
pub use state::{Inputs, State};

use crate::channel::{Channel, PerChannel};

/// Physical parameters of the vehicle. Defaults: the OS4 quadrotor of Bouabdallah & Siegwart
/// (ICRA 2005), the paper's reference \[35\], as fixed by docs/model.md; a scenario's `[vehicle]`
/// gives them over a [`Preset`] (the OS4 without one).
#[derive(Debug, Clone, Copy, PartialEq)]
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

    /// Every parameter as (name in a scenario's `[vehicle]` table, value, unit).
    pub fn parameters(&self) -> [(&'static str, f64, &'static str); 9] {
        [
            ("mass", self.mass, "kg"),
            ("gravity", self.gravity, "m/s²"),
            ("arm_length", self.arm_length, "m"),
            ("ix", self.ix, "kg·m²"),
            ("iy", self.iy, "kg·m²"),
            ("iz", self.iz, "kg·m²"),
            ("rotor_inertia", self.rotor_inertia, "kg·m²"),
            ("thrust_coefficient", self.thrust_coefficient, "N·s²"),
            ("drag_coefficient", self.drag_coefficient, "N·m·s²"),
        ]
    }

    /// Where this model differs from `plant`, e.g. "mass 0.65 kg (plant 0.8 kg)".
    pub fn differences(&self, plant: &Vehicle) -> Vec<String> {
        self.parameters()
            .into_iter()
            .zip(plant.parameters())
            .filter(|((_, mine, _), (_, theirs, _))| mine != theirs)
            .map(|((name, mine, unit), (_, theirs, _))| format!("{name} {mine} {unit} (plant {theirs} {unit})"))
            .collect()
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
}

/// The lumped coefficients of eq. 12, derived once from a [`Vehicle`]: one vehicle's (`f64`), or
/// W vehicles' in SIMD lanes ([`crate::lanes::Lanes`], see [`lanes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients<V = f64> {
    pub a1: V,
    pub a2: V,
    pub a3: V,
    pub a4: V,
    pub a5: V,
    pub b1: V,
    pub b2: V,
    pub b3: V,
    /// m, kg.
    pub mass: V,
    /// g, m/s².
    pub gravity: V,
}

/// One vehicle's plant: the one-lane case of [`lanes`], so that its numbers are a lane's.
impl Coefficients {
    /// f(ξ) of docs/model.md's table: the channel's input-free acceleration. `omega_r` is Ωr, rad/s.
    pub fn drift(&self, channel: Channel, x: &State, omega_r: f64) -> f64 {
        self.lane_drift(channel, angular_rates(x), omega_r)
    }

    /// g(ξ) of docs/model.md's table: how the channel's input enters its acceleration.
    pub fn input_gain(&self, channel: Channel, attitude: &Attitude) -> f64 {
        self.lane_input_gain(channel, attitude)
    }

    /// ẋ of eq. 12 with the corrections of docs/model.md: each controlled channel is ξ̈ = f + g u + δ
    /// (the same f and g the controllers use), x and y follow the thrust direction (NED).
    /// `omega_r` is Ωr (rad/s), `disturbance` is δ per channel.
    pub fn derivative(&self, x: &State, u: &Inputs, omega_r: f64, disturbance: &PerChannel<f64>) -> State {
        self.derivative_with(x, &Attitude::of(x), u, omega_r, disturbance)
    }

    /// [`Self::derivative`] with the attitude's trigonometry already computed for `x`.
    pub fn derivative_with(
        &self,
        x: &State,
        attitude: &Attitude,
        u: &Inputs,
        omega_r: f64,
        disturbance: &PerChannel<f64>,
    ) -> State {
        State::from_array(self.lane_derivative(&x.to_array(), attitude, &u.as_array(), omega_r, disturbance))
    }
}

/// (φ̇, θ̇, ψ̇) of `x`, rad/s.
fn angular_rates(x: &State) -> [f64; 3] {
    [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|c| x.rate(c))
}
