//! The trigonometry of an attitude, computed once per evaluation.

use super::State;
use crate::channel::Channel;
use crate::lanes::sin_cos1;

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
        // The lanes' sin and cos (one argument reduction for both): the same bits as a run
        // stepped in SIMD lanes beside others.
        let (sin_phi, cos_phi) = sin_cos1(x.output(Channel::Roll));
        let (sin_theta, cos_theta) = sin_cos1(x.output(Channel::Pitch));
        let (sin_psi, cos_psi) = sin_cos1(x.output(Channel::Yaw));
        Self {
            sin_phi,
            cos_phi,
            sin_theta,
            cos_theta,
            sin_psi,
            cos_psi,
        }
    }

    /// cos φ cos θ: how much of the thrust acts along the vertical.
    pub fn tilt_cos(&self) -> f64 {
        self.cos_phi * self.cos_theta
    }
}
