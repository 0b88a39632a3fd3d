//! The plant over lanes: f, g and ẋ of eq. 12 for W vehicles at once, each lane its own
//! vehicle, state, input and disturbance. The plant of one vehicle
//! ([`Coefficients::derivative_with`], [`Coefficients::drift`], [`Coefficients::input_gain`]) is
//! the same code at `V = f64`, so that a run's state has the same bits at every width.

use super::state::{HORIZONTAL, input_index, output_index};
use super::{Attitude, Coefficients};
use crate::channel::{Channel, PerChannel};
use crate::lanes::Real;

impl<V: Real> Coefficients<V> {
    /// f(ξ) of `channel` for angular rates `[φ̇, θ̇, ψ̇]` (rad/s) and Ωr (rad/s).
    #[inline(always)]
    pub fn lane_drift(&self, channel: Channel, rates: [V; 3], omega_r: V) -> V {
        let [phi_dot, theta_dot, psi_dot] = rates;
        match channel {
            Channel::Roll => self.a1 * theta_dot * psi_dot + self.a2 * theta_dot * omega_r,
            Channel::Pitch => self.a3 * phi_dot * psi_dot - self.a4 * phi_dot * omega_r,
            Channel::Yaw => self.a5 * phi_dot * theta_dot,
            Channel::Altitude => self.gravity,
        }
    }

    /// g(ξ) of `channel`: b1, b2, b3, or −cos φ cos θ / m.
    #[inline(always)]
    pub fn lane_input_gain(&self, channel: Channel, attitude: &Attitude<V>) -> V {
        match channel {
            Channel::Roll => self.b1,
            Channel::Pitch => self.b2,
            Channel::Yaw => self.b3,
            Channel::Altitude => -attitude.cos_phi * attitude.cos_theta / self.mass,
        }
    }

    /// ẋ (x1..x12 in the plant's order) for state `x` with its `attitude`, input `u` (U1..U4),
    /// Ωr and δ per channel: each controlled channel ξ̈ = f + g u + δ, x and y following the
    /// thrust direction (NED).
    #[inline(always)]
    pub fn lane_derivative(
        &self,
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
            let gain = self.lane_input_gain(channel, attitude);
            let acceleration =
                self.lane_drift(channel, rates, omega_r) + gain * u[input_index(channel)] + disturbance[channel];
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
        let specific_thrust = u[0] / self.mass;
        let lean = cos_phi * sin_theta;
        // ẍ = −(sin φ sin ψ + cos φ sin θ cos ψ) U1/m, ÿ = −(−sin φ cos ψ + cos φ sin θ sin ψ) U1/m.
        let ax = sin_phi * sin_psi + lean * cos_psi;
        let ay = -sin_phi * cos_psi + lean * sin_psi;
        let h = HORIZONTAL;
        dx[h] = x[h + 1];
        dx[h + 1] = -ax * specific_thrust;
        dx[h + 2] = x[h + 3];
        dx[h + 3] = -ay * specific_thrust;
        dx
    }
}

crate::lanewise!(Coefficients {
    a1,
    a2,
    a3,
    a4,
    a5,
    b1,
    b2,
    b3,
    mass,
    gravity
});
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

/// The horizontal motion `[x, y, ẋ, ẏ]` (m, m/s) of W states, as `State::horizontal` orders it.
#[inline(always)]
pub fn horizontal<V: Copy>(x: &[V; 12]) -> [V; 4] {
    let h = HORIZONTAL;
    [x[h], x[h + 2], x[h + 1], x[h + 3]]
}
