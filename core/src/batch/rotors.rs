//! The rotors of one controller's vehicles over the lanes, where every lane's is exact (the
//! controller's model is the plant, the rotors ideal): the command's rotor speeds through the
//! mixer, and the input the plant feels (the command, unless a rotor clamps at Ω = 0) held over
//! the steps to the next sample, as `sim::Rotors::apply` and `held` give them for a run alone.
//! Ideal rotors clip nothing but a speed that is not a number (to Ω_min = 0): the mixer's speeds
//! are ≥ 0 and there is no upper limit.

use pulp::Simd;

use super::group::Group;
use super::vectors::gather;
use crate::plant::{lane_inputs_from_rotor_speeds, lane_residual, lane_rotor_speeds_squared};

/// One controller's exact rotors in lanes.
pub(super) struct ExactRotors<V> {
    /// The plant's (and model's) thrust and drag coefficients.
    coefficients: [V; 2],
    /// U1..U4 held over the current step, and its Ωr (rad/s).
    pub applied: [V; 4],
    pub omega_r: V,
    /// The Ωr of the speeds last commanded, for the controller's next sample, rad/s.
    pub controller_omega_r: V,
    /// The last command U1..U4, and how many rotors it clamped at Ω = 0.
    pub command: [V; 4],
    pub clamped: V,
}

impl Group {
    /// Controller `c`'s rotors in lanes, if every lane's vehicle is exact.
    #[inline(always)]
    pub fn exact_rotors<S: Simd>(&self, simd: S, c: usize) -> Option<ExactRotors<S::f64s>> {
        if !self.runs.iter().all(|run| run.vehicles[c].exact) {
            return None;
        }
        let zero = simd.splat_f64s(0.0);
        Some(ExactRotors {
            coefficients: [
                gather::<S>(|lane| self.runs[lane].vehicle.thrust_coefficient),
                gather::<S>(|lane| self.runs[lane].vehicle.drag_coefficient),
            ],
            applied: [zero; 4],
            omega_r: zero,
            controller_omega_r: zero,
            command: [zero; 4],
            clamped: zero,
        })
    }
}

impl<V: Copy> ExactRotors<V> {
    /// Realise U1..U4 `inputs` in the lanes of `flown`.
    #[inline(always)]
    pub fn apply<S: Simd<f64s = V>>(&mut self, simd: S, flown: S::m64s, inputs: [V; 4]) {
        let (zero, one) = (simd.splat_f64s(0.0), simd.splat_f64s(1.0));
        let squared = lane_rotor_speeds_squared(simd, self.coefficients, inputs);
        let mut speeds = squared;
        let mut limited = squared;
        let mut clamped = zero;
        for k in 0..4 {
            let negative = simd.less_than_f64s(squared[k], zero);
            clamped = simd.add_f64s(clamped, simd.select_f64s(negative, one, zero));
            speeds[k] = simd.select_f64s(negative, zero, simd.sqrt_f64s(squared[k]));
            let unknown = simd.not_m64s(simd.equal_f64s(speeds[k], speeds[k]));
            limited[k] = simd.select_f64s(unknown, zero, speeds[k]);
        }
        let none = simd.equal_f64s(clamped, zero);
        let mixed = lane_inputs_from_rotor_speeds(simd, self.coefficients, speeds);
        for k in 0..4 {
            let applied = simd.select_f64s(none, inputs[k], mixed[k]);
            self.applied[k] = simd.select_f64s(flown, applied, self.applied[k]);
            self.command[k] = simd.select_f64s(flown, inputs[k], self.command[k]);
        }
        self.clamped = simd.select_f64s(flown, clamped, self.clamped);
        self.omega_r = simd.select_f64s(flown, lane_residual(simd, speeds), self.omega_r);
        let commanded = lane_residual(simd, limited);
        self.controller_omega_r = simd.select_f64s(flown, commanded, self.controller_omega_r);
    }
}
