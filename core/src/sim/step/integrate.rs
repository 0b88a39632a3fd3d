//! The plants of the stepper's runs over one step, in lanes: RK4 of every running vehicle with what
//! its rotors give (held in lanes for exact ones, per run for the others) and the disturbances
//! at the stage points, and each position loop per lane; then the runs' next step.

use pulp::Simd;

use super::Stepper;
use super::vectors::{StateLanes, Step};
use crate::integrate::rk4_step_of;
use crate::lanes::{Gather, Lanes, MAX, Real};
use crate::motors::MotorNoise;

impl<S: Simd> Stepper<S> {
    /// Each running plant over one step with what its rotors give, in lanes; then the next step.
    #[inline(always)]
    pub fn integrate(&mut self) {
        let simd = self.simd;
        let points = self.disturb();
        let mut noise = [[0.0; 4]; MAX];
        for (noise, run) in noise.iter_mut().zip(&mut self.runs).filter(|(_, run)| !run.done) {
            *noise = run.motor_noise.as_mut().map_or([0.0; 4], MotorNoise::draw);
        }
        let dt = self.runs[0].dt;
        for c in 0..self.slots.len() {
            let (inputs, omega_r) = match &self.slots[c].exact {
                Some(exact) => ([exact.applied; 3], [exact.omega_r; 3]),
                None => self.held(c, &noise),
            };
            let slot = &mut self.slots[c];
            let step = Step {
                coefficients: &self.plant,
                sensed: slot.attitude,
                inputs,
                omega_r,
                disturbance: &points,
            };
            let next = rk4_step_of(0.0, &StateLanes(slot.states), dt, step);
            let runs = &self.runs;
            let flying = bool::gather(simd, |lane| runs.get(lane).is_some_and(|run| !run.done && run.flies(c)));
            for (v, next) in slot.states.iter_mut().zip(next.0) {
                *v = Lanes::select(flying, next, *v);
            }
            if let Some(guidance) = &mut slot.guidance {
                guidance.advance();
            }
        }
        for run in self.runs.iter_mut().filter(|run| !run.done) {
            run.frame.step += 1;
            run.frame.time = run.frame.step as f64 * run.dt;
        }
    }

    /// What each running run's rotors of controller `c` give its plant at the step's start,
    /// middle and end (`noise`: each run's rotor noise), in lanes.
    #[inline(always)]
    fn held(&mut self, c: usize, noise: &[[f64; 4]; MAX]) -> ([[Lanes<S>; 4]; 3], [Lanes<S>; 3]) {
        let held = &mut self.held;
        for ((held, run), noise) in held.iter_mut().zip(&mut self.runs).zip(noise) {
            if !run.done && run.flies(c) {
                let vehicle = &mut run.vehicles[c];
                *held = vehicle.rotors.held(vehicle.exact, &run.plant.vehicle, run.dt, noise);
            }
        }
        let (simd, held) = (self.simd, &self.held);
        let inputs = std::array::from_fn(|point| {
            std::array::from_fn(|k| f64::gather(simd, |lane| held[lane][point].0.as_array()[k]))
        });
        let omega_r = std::array::from_fn(|point| f64::gather(simd, |lane| held[lane][point].1));
        (inputs, omega_r)
    }
}
