//! The outer position loop: it turns a vehicle's error from a position reference p_d(t) into the
//! roll and pitch references of its inner laws (any of the laws), and gives them the ẏ_d and
//! ÿ_d the sliding laws feed forward through a second-order command filter
//! (docs/trajectories.md).
//!
//! The loop asks for the acceleration a = p̈_d + kp (p_d − p) + kd (ṗ_d − ṗ) in x and y, and
//! finds the tilt that points the thrust there while the altitude law holds z: with NED's
//! ẍ = −(sinφ sinψ + cosφ sinθ cosψ) U1/m and ÿ = −(−sinφ cosψ + cosφ sinθ sinψ) U1/m
//! (docs/model.md), rotating a into the heading ψ gives a_f = −T cosφ sinθ forward and
//! a_l = −T sinφ to the left, with T cosφ cosθ = g − z̈_d from the altitude channel, so
//! θ_c = atan(−a_f / (g − z̈_d)) and φ_c = atan(−a_l cosθ_c / (g − z̈_d)).

use crate::lanes::{Real, atan, sin_cos};
use crate::plant::State;
use crate::reference::ReferenceSample;

/// The position loop's parameters. In a scenario: `[position]`'s `gains`, `max_tilt` and
/// `filter`. `V`: one run's `f64`, or W runs' lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionLoop<V = f64> {
    /// kp, 1/s², on x and y. Default 4: ω = 2 rad/s, a tenth of the command filter's.
    pub kp: V,
    /// kd, 1/s, on x and y. Default 4 = 2√kp: critically damped.
    pub kd: V,
    /// The largest roll or pitch reference the loop asks for, rad. Default 0.3 (17°). It must
    /// lie inside the roll and pitch constraints: it is their sup|y_d|.
    pub max_tilt: V,
    /// The command filter's natural frequency ω_f, rad/s (critically damped). Default 20.
    pub filter: V,
}

crate::lanewise!(PositionLoop {
    kp,
    kd,
    max_tilt,
    filter
});

impl Default for PositionLoop {
    fn default() -> Self {
        Self {
            kp: 4.0,
            kd: 4.0,
            max_tilt: 0.3,
            filter: 20.0,
        }
    }
}

impl PositionLoop {
    /// The roll and pitch commands (φ_c, θ_c), rad, that fly `x` towards `path` = (x, y, z)
    /// references, under gravity `g` (m/s²; the controller's model's): within ±max_tilt.
    pub fn tilt(&self, x: &State, path: &[ReferenceSample; 3], g: f64) -> [f64; 2] {
        let path = path.map(|r| [r.value, r.rate, r.acceleration]);
        self.lane_tilt(x.horizontal(), sin_cos(x.angles()[2]), &path, g)
    }
}

impl<V: Real> PositionLoop<V> {
    /// [`PositionLoop::tilt`] in each lane, from `[x, y, ẋ, ẏ]` (m, m/s), (sin ψ, cos ψ) and the
    /// path's `[value, rate, acceleration]` in x, y and z.
    #[inline(always)]
    pub fn lane_tilt(&self, [px, py, vx, vy]: [V; 4], (sin_psi, cos_psi): (V, V), path: &[[V; 3]; 3], g: V) -> [V; 2] {
        let wanted = |[value, rate, acceleration]: [V; 3], p: V, v: V| {
            acceleration + self.kp * (value - p) + self.kd * (rate - v)
        };
        let (ax, ay) = (wanted(path[0], px, vx), wanted(path[1], py, vy));
        let forward = ax * cos_psi + ay * sin_psi;
        let left = ax * sin_psi - ay * cos_psi;
        // The thrust's vertical share; a path that asks to fall faster than g gets none.
        let lift = (g - path[2][2]).larger(g * 0.1);
        let (low, high) = (-self.max_tilt, self.max_tilt);
        let pitch = atan(-forward / lift).clamp_to(low, high);
        let roll = atan(-left * sin_cos(pitch).1 / lift).clamp_to(low, high);
        [roll, pitch]
    }
}

/// A critically damped second-order command filter, ÿ_d = ω² (y_c − y_d) − 2ω ẏ_d: it turns a
/// command held between samples into a reference with a continuous rate and a bounded
/// acceleration, advanced exactly (no integration error) over each step. `V`: one run's `f64`,
/// or W runs' lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandFilter<V = f64> {
    /// ω_f, rad/s.
    omega: V,
    /// y_d and ẏ_d now.
    value: V,
    rate: V,
}

crate::lanewise!(CommandFilter { omega, value, rate });

impl CommandFilter {
    /// e^(−ω_f dt), the step's decay, for [`Self::advance`]: one `exp` serves every filter of the
    /// same ω_f over the same step.
    pub fn decay(&self, dt: f64) -> f64 {
        (-self.omega * dt).exp()
    }
}

impl<V: Real> CommandFilter<V> {
    /// At rest at `value`.
    pub fn new(omega: V, value: V) -> Self {
        Self {
            omega,
            value,
            rate: value.splat(0.0),
        }
    }

    /// y_d, ẏ_d and ÿ_d now, under command `command`, as `[value, rate, acceleration]`.
    #[inline(always)]
    pub fn lane_sample(&self, command: V) -> [V; 3] {
        let w = self.omega;
        [
            self.value,
            self.rate,
            w * w * (command - self.value) - w * 2.0 * self.rate,
        ]
    }

    /// Advance by `dt` (s) with `command` held, `decay` being [`CommandFilter::decay`] of `dt`:
    /// e = y_d − y_c obeys ë + 2ω ė + ω² e = 0, whose solution is e(t) = (e0 + (ė0 + ω e0) t) e^(−ωt).
    #[inline(always)]
    pub fn advance(&mut self, command: V, dt: V, decay: V) {
        let w = self.omega;
        let (e0, de0) = (self.value - command, self.rate);
        let slope = de0 + w * e0;
        self.value = command + (e0 + slope * dt) * decay;
        self.rate = (slope - w * (e0 + slope * dt)) * decay;
    }
}

impl CommandFilter {
    /// y_d, ẏ_d and ÿ_d now, under command `command`.
    pub fn sample(&self, command: f64) -> ReferenceSample {
        let [value, rate, acceleration] = self.lane_sample(command);
        ReferenceSample {
            value,
            rate,
            acceleration,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::Channel;

    fn still(value: f64) -> ReferenceSample {
        ReferenceSample {
            value,
            ..Default::default()
        }
    }

    #[test]
    fn on_the_path_at_rest_the_loop_asks_for_no_tilt() {
        let x = State::zeros();
        let tilt = PositionLoop::default().tilt(&x, &[still(0.0), still(0.0), still(1.0)], 9.81);
        assert_eq!(tilt, [0.0, 0.0]);
    }

    /// Under NED's ẍ = −cosφ sinθ U1/m, moving towards +x needs θ < 0; towards +y, φ > 0.
    #[test]
    fn the_tilt_points_the_thrust_at_the_wanted_acceleration() {
        let x = State::zeros();
        let pl = PositionLoop::default();
        let [roll, pitch] = pl.tilt(&x, &[still(0.1), still(0.0), still(1.0)], 9.81);
        assert_eq!(roll, 0.0);
        assert!((pitch - (-0.4f64 / 9.81).atan()).abs() < 1e-15, "θ_c = {pitch}");
        let [roll, pitch] = pl.tilt(&x, &[still(0.0), still(0.1), still(1.0)], 9.81);
        assert_eq!(pitch, 0.0);
        assert!((roll - (0.4f64 / 9.81).atan()).abs() < 1e-15, "φ_c = {roll}");
        // Headed ψ = π/2, +x is to the vehicle's right: roll, not pitch.
        let mut turned = State::zeros();
        turned.set_output(Channel::Yaw, std::f64::consts::FRAC_PI_2, 0.0);
        let [roll, pitch] = pl.tilt(&turned, &[still(0.1), still(0.0), still(1.0)], 9.81);
        assert!(pitch.abs() < 1e-15 && roll < 0.0, "φ_c = {roll}, θ_c = {pitch}");
    }

    #[test]
    fn the_tilt_stays_within_max_tilt() {
        let pl = PositionLoop::default();
        // Far off towards −x (θ > 0) and +y (φ > 0).
        let [roll, pitch] = pl.tilt(&State::zeros(), &[still(-50.0), still(50.0), still(1.0)], 9.81);
        assert_eq!([roll, pitch], [pl.max_tilt, pl.max_tilt]);
        let [roll, pitch] = pl.tilt(&State::zeros(), &[still(50.0), still(-50.0), still(1.0)], 9.81);
        assert_eq!([roll, pitch], [-pl.max_tilt, -pl.max_tilt]);
    }

    /// The exact step agrees with the ODE: its rate and acceleration are the derivatives of its
    /// value, and it settles on the command without overshoot.
    #[test]
    fn the_command_filter_is_critically_damped_and_exact() {
        let mut filter = CommandFilter::new(20.0, 0.0);
        let (dt, mut previous) = (1e-4, filter.sample(1.0));
        for _ in 0..20_000 {
            filter.advance(1.0, dt, filter.decay(dt));
            let now = filter.sample(1.0);
            assert!(now.value <= 1.0 + 1e-12, "no overshoot: {}", now.value);
            let rate = (now.value - previous.value) / dt;
            assert!((rate - 0.5 * (now.rate + previous.rate)).abs() < 1e-3, "ẏ_d");
            let acceleration = (now.rate - previous.rate) / dt;
            assert!(
                (acceleration - 0.5 * (now.acceleration + previous.acceleration)).abs() < 1e-2,
                "ÿ_d"
            );
            previous = now;
        }
        assert!((filter.sample(1.0).value - 1.0).abs() < 1e-12);
    }
}
