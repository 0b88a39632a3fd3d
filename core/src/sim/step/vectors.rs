//! A plant's RK4 step over lanes, and the lanes' states.

use std::ops::{Add, Mul};

use pulp::Simd;

use crate::channel::PerChannel;
use crate::integrate::{Dynamics, Stage, StagePoint};
use crate::lanes::{Gather, Lanes, MAX};
use crate::plant::{Attitude, Coefficients, State, lanes};

/// W plants' states in lanes, x1..x12 in the plant's order.
pub(crate) type States<S> = [Lanes<S>; 12];

/// Each lane's `State` in lanes.
#[inline(always)]
pub(crate) fn lanes_of<S: Simd>(simd: S, states: &[State; MAX]) -> States<S> {
    <[f64; 12]>::gather(simd, |lane| states[lane].to_array())
}

/// W plants' states with the sums and scalings RK4 takes: each component as a run's own
/// `State` does it.
#[derive(Clone, Copy)]
pub(super) struct StateLanes<S: Simd>(pub States<S>);

impl<S: Simd> Add for StateLanes<S> {
    type Output = Self;

    #[inline(always)]
    fn add(mut self, other: Self) -> Self {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a = *a + b;
        }
        self
    }
}

impl<S: Simd> Mul<f64> for StateLanes<S> {
    type Output = Self;

    #[inline(always)]
    fn mul(mut self, k: f64) -> Self {
        for a in &mut self.0 {
            *a = *a * k;
        }
        self
    }
}

/// One controller's plants over a step, at RK4's stages: the input and Ωr each feels at the
/// step's start, middle and end, the attitude sensed at its start, δ at the stage points.
pub(super) struct Step<'a, S: Simd> {
    pub coefficients: &'a Coefficients<Lanes<S>>,
    pub sensed: Attitude<Lanes<S>>,
    pub inputs: [[Lanes<S>; 4]; 3],
    pub omega_r: [Lanes<S>; 3],
    pub disturbance: &'a [PerChannel<Lanes<S>>; 3],
}

impl<S: Simd> Dynamics<StateLanes<S>> for Step<'_, S> {
    #[inline(always)]
    fn derivative(&mut self, stage: Stage, _: f64, x: &StateLanes<S>) -> StateLanes<S> {
        let attitude = if stage == Stage::First {
            self.sensed
        } else {
            Attitude::from_angles(lanes::angles(&x.0))
        };
        let point = match stage.point() {
            StagePoint::Start => 0,
            StagePoint::Middle => 1,
            StagePoint::End => 2,
        };
        let (input, omega_r, d) = (&self.inputs[point], self.omega_r[point], &self.disturbance[point]);
        StateLanes(self.coefficients.lane_derivative(&x.0, &attitude, input, omega_r, d))
    }
}
