//! The plants of a group's runs over one step, in lanes: RK4 of every running vehicle with what
//! its rotors give (held in lanes for exact ones, per run for the others) and the disturbances
//! at the stage points; then the runs' next step.

use pulp::Simd;

use super::disturbances::Disturbances;
use super::group::Group;
use super::rotors::ExactRotors;
use super::vectors::{StateLanes, States, Step};
use crate::integrate::rk4_step_of;
use crate::lanes::{Gather, Lanes, MAX, Real};
use crate::motors::MotorNoise;
use crate::plant::{Attitude, Coefficients, Inputs};

impl Group {
    /// Each running plant over one step with what its rotors give, in lanes; then the next step.
    #[inline(always)]
    pub fn integrate<S: Simd>(
        &mut self,
        simd: S,
        plant: &Coefficients<Lanes<S>>,
        disturbances: &mut Disturbances<S>,
        rotors: &[Option<ExactRotors<S>>],
        states: &mut [States<S>],
        attitudes: &[Attitude<Lanes<S>>],
    ) {
        let points = self.disturb(simd, disturbances);
        let mut noise = [[0.0; 4]; MAX];
        for (noise, run) in noise.iter_mut().zip(&mut self.runs).filter(|(_, run)| !run.done) {
            *noise = run.motor_noise.as_mut().map_or([0.0; 4], MotorNoise::draw);
        }
        let dt = self.runs[0].dt;
        for (c, ((x, sensed), exact)) in states.iter_mut().zip(attitudes).zip(rotors).enumerate() {
            let (inputs, omega_r) = match exact {
                Some(exact) => ([exact.applied; 3], [exact.omega_r; 3]),
                None => self.held(simd, c, &noise),
            };
            let step = Step {
                coefficients: plant,
                sensed: *sensed,
                inputs,
                omega_r,
                disturbance: &points,
            };
            let next = rk4_step_of(0.0, &StateLanes(*x), dt, step);
            let runs = &self.runs;
            let flying = bool::gather(simd, |lane| runs.get(lane).is_some_and(|run| !run.done && run.flies(c)));
            for (v, next) in x.iter_mut().zip(next.0) {
                *v = Lanes::select(flying, next, *v);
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
    fn held<S: Simd>(&mut self, simd: S, c: usize, noise: &[[f64; 4]; MAX]) -> ([[Lanes<S>; 4]; 3], [Lanes<S>; 3]) {
        let mut held = [[(Inputs::zeros(), 0.0); 3]; MAX];
        for ((held, run), noise) in held.iter_mut().zip(&mut self.runs).zip(noise) {
            if !run.done && run.flies(c) {
                let vehicle = &mut run.vehicles[c];
                *held = vehicle.rotors.held(vehicle.exact, &run.vehicle, run.dt, noise);
            }
        }
        let inputs = <[[f64; 4]; 3]>::gather(simd, |lane| held[lane].map(|(u, _)| u.as_array()));
        let omega_r = <[f64; 3]>::gather(simd, |lane| held[lane].map(|(_, omega_r)| omega_r));
        (inputs, omega_r)
    }
}
