//! Moving numbers between runs and lanes, and a plant's RK4 step over lanes. Loops, not closures,
//! around every SIMD operation: a closure's body may not be inlined, and outside the lanes'
//! compiled context each operation would be a call.

use std::ops::{Add, Mul};

use pulp::Simd;

use crate::channel::PerChannel;
use crate::integrate::{Dynamics, Stage, StagePoint};
use crate::plant::{Attitude, Coefficients, State, lanes};

/// The widest lanes there are.
pub(super) const MAX: usize = 8;

/// The lanes of `f(lane)` for each lane.
#[inline(always)]
pub(super) fn gather<S: Simd>(f: impl Fn(usize) -> f64) -> S::f64s {
    let values: [f64; MAX] = std::array::from_fn(|lane| if lane < S::F64_LANES { f(lane) } else { 0.0 });
    S::as_simd_f64s(&values).0[0]
}

/// Each lane's value of `v`.
#[inline(always)]
pub(super) fn scatter<S: Simd>(v: S::f64s) -> [f64; MAX] {
    let mut values = [0.0; MAX];
    S::as_mut_simd_f64s(&mut values).0[0] = v;
    values
}

/// Whether each lane of `mask` is set.
#[inline(always)]
pub(super) fn lanes_set<S: Simd>(simd: S, mask: S::m64s) -> [bool; MAX] {
    scatter::<S>(simd.select_f64s(mask, simd.splat_f64s(1.0), simd.splat_f64s(0.0))).map(|v| v != 0.0)
}

/// A mask set in the lanes where `set` is.
#[inline(always)]
pub(super) fn mask<S: Simd>(simd: S, set: &[bool; MAX]) -> S::m64s {
    simd.greater_than_f64s(gather::<S>(|lane| f64::from(u8::from(set[lane]))), simd.splat_f64s(0.5))
}

/// Each lane's state of the states `x` in lanes.
#[inline(always)]
pub(super) fn states_of<S: Simd>(x: &[S::f64s; 12]) -> [State; MAX] {
    let components = x.map(scatter::<S>);
    std::array::from_fn(|lane| State::from_array(std::array::from_fn(|i| components[i][lane])))
}

/// W plants' states in lanes, with the sums and scalings RK4 takes: each component as a run's
/// own `State` does it.
#[derive(Clone, Copy)]
pub(super) struct StateLanes<S: Simd>(pub S, pub [S::f64s; 12]);

impl<S: Simd> Add for StateLanes<S> {
    type Output = Self;

    #[inline(always)]
    fn add(mut self, other: Self) -> Self {
        for (a, b) in self.1.iter_mut().zip(other.1) {
            *a = self.0.add_f64s(*a, b);
        }
        self
    }
}

impl<S: Simd> Mul<f64> for StateLanes<S> {
    type Output = Self;

    #[inline(always)]
    fn mul(mut self, k: f64) -> Self {
        let k = self.0.splat_f64s(k);
        for a in &mut self.1 {
            *a = self.0.mul_f64s(*a, k);
        }
        self
    }
}

/// One controller's plants over a step, at RK4's stages: the input and Ωr each feels at the
/// step's start, middle and end, the attitude sensed at its start, δ at the stage points.
pub(super) struct Step<'a, S: Simd> {
    pub simd: S,
    pub coefficients: &'a Coefficients<S::f64s>,
    pub sensed: Attitude<S::f64s>,
    pub inputs: [[S::f64s; 4]; 3],
    pub omega_r: [S::f64s; 3],
    pub disturbance: &'a [PerChannel<S::f64s>; 3],
}

impl<S: Simd> Dynamics<StateLanes<S>> for Step<'_, S> {
    #[inline(always)]
    fn derivative(&mut self, stage: Stage, _: f64, x: &StateLanes<S>) -> StateLanes<S> {
        let simd = self.simd;
        let attitude = if stage == Stage::First {
            self.sensed
        } else {
            Attitude::from_angles(simd, lanes::angles(&x.1))
        };
        let point = match stage.point() {
            StagePoint::Start => 0,
            StagePoint::Middle => 1,
            StagePoint::End => 2,
        };
        let (input, omega_r, d) = (&self.inputs[point], self.omega_r[point], &self.disturbance[point]);
        StateLanes(
            simd,
            self.coefficients
                .lane_derivative(simd, &x.1, &attitude, input, omega_r, d),
        )
    }
}
