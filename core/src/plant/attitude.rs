//! The trigonometry of an attitude, computed once per evaluation.

use super::State;
use crate::lanes::{Real, sin_cos};

/// Sines and cosines of φ, θ, ψ: computed once per evaluation of the plant or a controller, as
/// the trigonometry dominates the cost of a step. `V` is one vehicle's `f64`, or W vehicles' in
/// SIMD lanes ([`crate::lanes::Lanes`]).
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
        Self::from_angles(x.angles())
    }
}

impl<V: Real> Attitude<V> {
    /// The attitude of the Euler angles `[φ, θ, ψ]` (rad) in each lane, with the lanes' sin and
    /// cos (one argument reduction for both): a vehicle's has the same bits alone as beside others.
    #[inline(always)]
    pub fn from_angles([phi, theta, psi]: [V; 3]) -> Self {
        let (sin_phi, cos_phi) = sin_cos(phi);
        let (sin_theta, cos_theta) = sin_cos(theta);
        let (sin_psi, cos_psi) = sin_cos(psi);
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

crate::lanewise!(Attitude {
    sin_phi,
    cos_phi,
    sin_theta,
    cos_theta,
    sin_psi,
    cos_psi
});
