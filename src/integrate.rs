//! Classical fourth-order Runge–Kutta.

use nalgebra::SVector;

/// One RK4 step of ẋ = f(t, x) from `(t, x)` over `dt`. Inputs the caller holds fixed inside `f`
/// are held over the step (zero-order hold).
pub fn rk4_step<const N: usize>(
    t: f64,
    x: &SVector<f64, N>,
    dt: f64,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
) -> SVector<f64, N> {
    let half = 0.5 * dt;
    let k1 = f(t, x);
    let k2 = f(t + half, &(x + k1 * half));
    let k3 = f(t + half, &(x + k2 * half));
    let k4 = f(t + dt, &(x + k3 * dt));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
}
