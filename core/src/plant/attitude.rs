//! The trigonometry of an attitude, computed once per evaluation.

use pulp::Simd;

use super::State;
use crate::lanes::sin_cos;

/// Sines and cosines of φ, θ, ψ: computed once per evaluation of the plant or a controller, as
/// the trigonometry dominates the cost of a step. `V` is one vehicle's `f64`, or W vehicles' in
/// SIMD lanes (`pulp::Simd::f64s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude<V = f64> {
    pub sin_phi: V,
    pub cos_phi: V,
    pub sin_theta: V,
    pub cos_theta: V,
    pub sin_psi: V,
    pub cos_psi: V,
}

impl Attitude {
    pub fn of(x: &State) -> Self {
        Self::from_angles(pulp::Scalar::new(), x.angles())
    }

    /// cos φ cos θ: how much of the thrust acts along the vertical.
    pub fn tilt_cos(&self) -> f64 {
        self.cos_phi * self.cos_theta
    }
}

impl<V: Copy> Attitude<V> {
    /// The attitude of the Euler angles `[φ, θ, ψ]` (rad) in each lane, with the lanes' sin and
    /// cos (one argument reduction for both): a vehicle's has the same bits alone as beside others.
    #[inline(always)]
    pub fn from_angles<S: Simd<f64s = V>>(simd: S, [phi, theta, psi]: [V; 3]) -> Self {
        let (sin_phi, cos_phi) = sin_cos(simd, phi);
        let (sin_theta, cos_theta) = sin_cos(simd, theta);
        let (sin_psi, cos_psi) = sin_cos(simd, psi);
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
