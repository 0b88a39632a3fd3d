//! The plant over lanes: f, g and ẋ of eq. 12 for W vehicles at once, each lane its own
//! vehicle, state, input and disturbance (`V` is `pulp::Simd::f64s`). The plant of one vehicle
//! ([`Coefficients::derivative_with`], [`Coefficients::drift`], [`Coefficients::input_gain`]) is
//! the one-lane case (`pulp::Scalar`), so that a run's state has the same bits at every width.

use pulp::Simd;

use super::state::{HORIZONTAL, input_index, output_index};
use super::{Attitude, Coefficients};
use crate::channel::{Channel, PerChannel};

impl<V: Copy> Coefficients<V> {
    /// f(ξ) of `channel` for angular rates `[φ̇, θ̇, ψ̇]` (rad/s) and Ωr (rad/s).
    #[inline(always)]
    pub fn lane_drift<S: Simd<f64s = V>>(&self, simd: S, channel: Channel, rates: [V; 3], omega_r: V) -> V {
        let [phi_dot, theta_dot, psi_dot] = rates;
        let product = |a: V, b: V, c: V| simd.mul_f64s(simd.mul_f64s(a, b), c);
        match channel {
            Channel::Roll => simd.add_f64s(
                product(self.a1, theta_dot, psi_dot),
                product(self.a2, theta_dot, omega_r),
            ),
            Channel::Pitch => simd.sub_f64s(product(self.a3, phi_dot, psi_dot), product(self.a4, phi_dot, omega_r)),
            Channel::Yaw => product(self.a5, phi_dot, theta_dot),
            Channel::Altitude => self.gravity,
        }
    }

    /// g(ξ) of `channel`: b1, b2, b3, or −cos φ cos θ / m.
    #[inline(always)]
    pub fn lane_input_gain<S: Simd<f64s = V>>(&self, simd: S, channel: Channel, attitude: &Attitude<V>) -> V {
        match channel {
            Channel::Roll => self.b1,
            Channel::Pitch => self.b2,
            Channel::Yaw => self.b3,
            Channel::Altitude => simd.div_f64s(
                simd.mul_f64s(simd.neg_f64s(attitude.cos_phi), attitude.cos_theta),
                self.mass,
            ),
        }
    }

    /// ẋ (x1..x12 in the plant's order) for state `x` with its `attitude`, input `u` (U1..U4),
    /// Ωr and δ per channel: each controlled channel ξ̈ = f + g u + δ, x and y following the
    /// thrust direction (NED).
    #[inline(always)]
    pub fn lane_derivative<S: Simd<f64s = V>>(
        &self,
        simd: S,
        x: &[V; 12],
        attitude: &Attitude<V>,
        u: &[V; 4],
        omega_r: V,
        disturbance: &PerChannel<V>,
    ) -> [V; 12] {
        let rate = |channel: Channel| x[output_index(channel) + 1];
        let rates = [rate(Channel::Roll), rate(Channel::Pitch), rate(Channel::Yaw)];
        let mut dx = *x;
        for channel in Channel::ALL {
            let gain = self.lane_input_gain(simd, channel, attitude);
            let acceleration = simd.add_f64s(
                simd.add_f64s(
                    self.lane_drift(simd, channel, rates, omega_r),
                    simd.mul_f64s(gain, u[input_index(channel)]),
                ),
                disturbance[channel],
            );
            let i = output_index(channel);
            dx[i] = x[i + 1];
            dx[i + 1] = acceleration;
        }
        let Attitude {
            sin_phi,
            cos_phi,
            sin_theta,
            sin_psi,
            cos_psi,
            ..
        } = *attitude;
        let specific_thrust = simd.div_f64s(u[0], self.mass);
        let lean = simd.mul_f64s(cos_phi, sin_theta);
        // ẍ = −(sin φ sin ψ + cos φ sin θ cos ψ) U1/m, ÿ = −(−sin φ cos ψ + cos φ sin θ sin ψ) U1/m.
        let ax = simd.add_f64s(simd.mul_f64s(sin_phi, sin_psi), simd.mul_f64s(lean, cos_psi));
        let ay = simd.add_f64s(
            simd.mul_f64s(simd.neg_f64s(sin_phi), cos_psi),
            simd.mul_f64s(lean, sin_psi),
        );
        let h = HORIZONTAL;
        dx[h] = x[h + 1];
        dx[h + 1] = simd.mul_f64s(simd.neg_f64s(ax), specific_thrust);
        dx[h + 2] = x[h + 3];
        dx[h + 3] = simd.mul_f64s(simd.neg_f64s(ay), specific_thrust);
        dx
    }
}

/// The Euler angles `[φ, θ, ψ]` (rad) of W states.
#[inline(always)]
pub fn angles<V: Copy>(x: &[V; 12]) -> [V; 3] {
    [Channel::Roll, Channel::Pitch, Channel::Yaw].map(|c| x[output_index(c)])
}

/// A channel's output y and its rate ẏ in W states.
#[inline(always)]
pub fn output<V: Copy>(x: &[V; 12], channel: Channel) -> [V; 2] {
    let i = output_index(channel);
    [x[i], x[i + 1]]
}
