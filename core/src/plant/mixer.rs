//! The rotor mixer, eqs. 7–10: inputs U1..U4 from rotor speeds, and its inverse.

use super::{Inputs, Vehicle};
use crate::lanes::Real;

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
        lane_residual(self.speeds)
    }
}

impl Vehicle {
    /// Rotor speeds Ω1..Ω4 (rad/s) that realise `u`, inverting eqs. 7–10. A rotor whose Ω² would
    /// be negative is clamped to zero; the result says how many were.
    pub fn rotor_speeds(&self, u: &Inputs) -> RotorSpeeds {
        let mut clamped = 0;
        let speeds = self.rotor_speeds_squared(u).map(|s| {
            if s < 0.0 {
                clamped += 1;
                0.0
            } else {
                s.sqrt()
            }
        });
        RotorSpeeds { speeds, clamped }
    }

    /// Ω1²..Ω4² (rad²/s²) that realise `u`, eqs. 7–10 inverted: linear in `u`, and negative
    /// where no rotor speed can realise it.
    pub fn rotor_speeds_squared(&self, u: &Inputs) -> [f64; 4] {
        let coefficients = [self.thrust_coefficient, self.drag_coefficient];
        lane_rotor_speeds_squared(coefficients, u.as_array())
    }

    /// The inputs U1..U4 that rotor speeds Ω1..Ω4 (rad/s) produce, eqs. 7–10.
    pub fn inputs_from_rotor_speeds(&self, speeds: &[f64; 4]) -> Inputs {
        let coefficients = [self.thrust_coefficient, self.drag_coefficient];
        let [u1, u2, u3, u4] = lane_inputs_from_rotor_speeds(coefficients, *speeds);
        Inputs::new(u1, u2, u3, u4)
    }
}

/// Ωr = −Ω1 + Ω2 − Ω3 + Ω4 (rad/s) in each lane.
#[inline(always)]
pub fn lane_residual<V: Real>([w1, w2, w3, w4]: [V; 4]) -> V {
    -w1 + w2 - w3 + w4
}

/// Ω1²..Ω4² that realise U1..U4 (eqs. 7–10 inverted) in each lane, for thrust and drag
/// coefficients `[b, d]`.
#[inline(always)]
pub fn lane_rotor_speeds_squared<V: Real>([b, d]: [V; 2], [u1, u2, u3, u4]: [V; 4]) -> [V; 4] {
    let thrust = u1 / (b * 4.0);
    let roll = u2 / (b * 2.0);
    let pitch = u3 / (b * 2.0);
    let yaw = u4 / (d * 4.0);
    [
        thrust + pitch - yaw,
        thrust - roll + yaw,
        thrust - pitch - yaw,
        thrust + roll + yaw,
    ]
}

/// U1..U4 from rotor speeds Ω1..Ω4 (eqs. 7–10) in each lane, for coefficients `[b, d]`.
#[inline(always)]
pub fn lane_inputs_from_rotor_speeds<V: Real>([b, d]: [V; 2], speeds: [V; 4]) -> [V; 4] {
    let [w1, w2, w3, w4] = speeds;
    let [w1, w2, w3, w4] = [w1 * w1, w2 * w2, w3 * w3, w4 * w4];
    let sum = w1 + w2 + w3 + w4;
    let yaw = -w1 + w2 - w3 + w4;
    [b * sum, b * (w4 - w2), b * (w1 - w3), d * yaw]
}
