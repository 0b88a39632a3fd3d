//! Classical fourth-order Runge–Kutta, telling the dynamics which stage it evaluates: a caller
//! can then hold or precompute what each stage needs (the disturbance at the step's start,
//! middle and end; the attitude it already has for the start) without comparing times.

use std::ops::{Add, Mul};

/// One of RK4's four evaluations of ẋ within a step from t over dt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// k1, at t, on the step's initial state.
    First,
    /// k2, at t + dt/2.
    Second,
    /// k3, at t + dt/2.
    Third,
    /// k4, at t + dt.
    Fourth,
}

/// Where in the step a [`Stage`] is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StagePoint {
    /// t.
    Start,
    /// t + dt/2.
    Middle,
    /// t + dt.
    End,
}

impl Stage {
    pub fn point(self) -> StagePoint {
        match self {
            Stage::First => StagePoint::Start,
            Stage::Second | Stage::Third => StagePoint::Middle,
            Stage::Fourth => StagePoint::End,
        }
    }
}

impl StagePoint {
    /// The time of this point in the step from `t` over `dt`, exactly as [`rk4_step`] forms it.
    pub fn time(self, t: f64, dt: f64) -> f64 {
        match self {
            StagePoint::Start => t,
            StagePoint::Middle => t + 0.5 * dt,
            StagePoint::End => t + dt,
        }
    }
}

/// ẋ at one of RK4's stages: a closure `|stage, t, x| ...`, or a type whose `derivative` is
/// inlined (a closure's body need not be, and over SIMD lanes it must, to be compiled for the
/// lanes' instructions).
pub trait Dynamics<X> {
    fn derivative(&mut self, stage: Stage, t: f64, x: &X) -> X;
}

impl<X, F: FnMut(Stage, f64, &X) -> X> Dynamics<X> for F {
    #[inline(always)]
    fn derivative(&mut self, stage: Stage, t: f64, x: &X) -> X {
        self(stage, t, x)
    }
}

/// One RK4 step of ẋ = f(stage, t, x) from `(t, x)` over `dt`. Inputs the caller holds fixed
/// inside `f` are held over the step (zero-order hold).
#[inline(always)]
pub fn rk4_step<X>(t: f64, x: &X, dt: f64, f: impl FnMut(Stage, f64, &X) -> X) -> X
where
    X: Copy + Add<Output = X> + Mul<f64, Output = X>,
{
    rk4_step_of(t, x, dt, f)
}

/// [`rk4_step`] of any [`Dynamics`]. Inlined, so that over SIMD lanes it is compiled for the
/// lanes' instructions.
#[inline(always)]
pub fn rk4_step_of<X>(t: f64, x: &X, dt: f64, mut f: impl Dynamics<X>) -> X
where
    X: Copy + Add<Output = X> + Mul<f64, Output = X>,
{
    let half = 0.5 * dt;
    let x = *x;
    let mid = StagePoint::Middle.time(t, dt);
    let k1 = f.derivative(Stage::First, t, &x);
    let k2 = f.derivative(Stage::Second, mid, &(x + k1 * half));
    let k3 = f.derivative(Stage::Third, mid, &(x + k2 * half));
    let k4 = f.derivative(Stage::Fourth, StagePoint::End.time(t, dt), &(x + k3 * dt));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_come_in_order_at_their_times() {
        let mut seen = Vec::new();
        rk4_step(1.0, &0.0_f64, 0.5, |stage, time, _| {
            seen.push((stage, stage.point(), time));
            0.0
        });
        assert_eq!(
            seen,
            [
                (Stage::First, StagePoint::Start, 1.0),
                (Stage::Second, StagePoint::Middle, 1.25),
                (Stage::Third, StagePoint::Middle, 1.25),
                (Stage::Fourth, StagePoint::End, 1.5),
            ]
        );
    }
}
