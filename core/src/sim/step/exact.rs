//! The rotors of one controller's vehicles over the lanes, where every lane's is exact (the
//! controller's model is the plant, the rotors ideal): the command's rotor speeds through the
//! mixer, and the input the plant feels (the command, unless a rotor clamps at Ω = 0) held over
//! the steps to the next sample, as `sim::Rotors::apply` and `held` give them for a run alone.
//! Ideal rotors clip nothing but a speed that is not a number (to Ω_min = 0): the mixer's speeds
//! are ≥ 0 and there is no upper limit.

use pulp::Simd;

use super::Run;
use crate::lanes::{Gather, Lanes, Mask, Real};
use crate::plant::{lane_inputs_from_rotor_speeds, lane_residual, lane_rotor_speeds_squared};

/// One controller's exact rotors in lanes.
pub(crate) struct ExactRotors<S: Simd> {
    /// The plant's (and model's) thrust and drag coefficients.
    coefficients: [Lanes<S>; 2],
    /// U1..U4 held over the current step, and its Ωr (rad/s).
    pub applied: [Lanes<S>; 4],
    pub omega_r: Lanes<S>,
    /// The Ωr of the speeds last commanded, for the controller's next sample, rad/s.
    pub controller_omega_r: Lanes<S>,
    /// The last command U1..U4, and how many rotors it clamped at Ω = 0.
    pub command: [Lanes<S>; 4],
    pub clamped: Lanes<S>,
}

impl<S: Simd> ExactRotors<S> {
    /// The rotors of one controller's vehicles in `runs`, one per lane, every one exact.
    #[inline(always)]
    pub fn new(simd: S, runs: &[Run]) -> Self {
        let zero = Lanes::splat_in(simd, 0.0);
        let vehicle = |lane: usize| &runs[lane].plant.vehicle;
        ExactRotors {
            coefficients: [
                f64::gather(simd, |lane| vehicle(lane).thrust_coefficient),
                f64::gather(simd, |lane| vehicle(lane).drag_coefficient),
            ],
            applied: [zero; 4],
            omega_r: zero,
            controller_omega_r: zero,
            command: [zero; 4],
            clamped: zero,
        }
    }

    /// Realise U1..U4 `inputs` in the lanes of `flown`.
    #[inline(always)]
    pub fn apply(&mut self, flown: Mask<S>, inputs: [Lanes<S>; 4]) {
        let zero = inputs[0].splat(0.0);
        let squared = lane_rotor_speeds_squared(self.coefficients, inputs);
        let mut speeds = squared;
        let mut limited = squared;
        let mut clamped = zero;
        for k in 0..4 {
            let negative = squared[k].less_than(zero);
            clamped = clamped + Lanes::select(negative, zero.splat(1.0), zero);
            speeds[k] = Lanes::select(negative, zero, squared[k].sqrt());
            limited[k] = Lanes::select(speeds[k].is_nan(), zero, speeds[k]);
        }
        let none = clamped.equals(zero);
        let mixed = lane_inputs_from_rotor_speeds(self.coefficients, speeds);
        for k in 0..4 {
            let applied = Lanes::select(none, inputs[k], mixed[k]);
            self.applied[k] = Lanes::select(flown, applied, self.applied[k]);
            self.command[k] = Lanes::select(flown, inputs[k], self.command[k]);
        }
        self.clamped = Lanes::select(flown, clamped, self.clamped);
        self.omega_r = Lanes::select(flown, lane_residual(speeds), self.omega_r);
        let commanded = lane_residual(limited);
        self.controller_omega_r = Lanes::select(flown, commanded, self.controller_omega_r);
    }
}
