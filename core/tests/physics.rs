//! The plant and the integrator against closed forms (the mixer's tests are beside it, in
//! `core/src/plant/mixer.rs`).

use nalgebra::{SVector, Vector1};
use quadviz_core::channel::{Channel, PerChannel};
use quadviz_core::integrate::rk4_step;
use quadviz_core::plant::{Inputs, State, Vehicle};

#[test]
fn hover_is_an_equilibrium() {
    let vehicle = Vehicle::default();
    let c = vehicle.coefficients();
    let u = Inputs::new(vehicle.hover_thrust(), 0.0, 0.0, 0.0);
    let rotors = vehicle.rotor_speeds(&u);
    assert_eq!(rotors.clamped, 0);
    assert!(
        (rotors.speeds[0] - 225.7).abs() < 0.1,
        "hover Ω ≈ 225.7 rad/s (docs/model.md), got {}",
        rotors.speeds[0]
    );
    let mut x = State::zeros();
    x.set_output(Channel::Altitude, 1.0, 0.0); // 1 m below the origin, at rest
    let dx = c.derivative(&x, &u, rotors.residual(), &PerChannel::default());
    assert!(dx.max_abs() < 1e-12, "ẋ at hover must vanish, got {dx:?}");
    let x0 = x;
    for k in 0..1000 {
        x = rk4_step(k as f64 * 1e-3, &x, 1e-3, |_, _, x| {
            c.derivative(x, &u, rotors.residual(), &PerChannel::default())
        });
    }
    assert!((x - x0).max_abs() < 1e-12, "hover drifted over 1 s: {:?}", x - x0);
}

#[test]
fn free_fall_matches_closed_form() {
    let vehicle = Vehicle::default();
    let c = vehicle.coefficients();
    let (z0, v0) = (1.0, -2.0); // thrown upwards (z down)
    let mut x = State::zeros();
    x.set_output(Channel::Altitude, z0, v0);
    x.set_horizontal([0.5, 0.0, 0.3, 0.0]);
    let dt = 1e-3;
    for k in 0..2000 {
        x = rk4_step(k as f64 * dt, &x, dt, |_, _, x| {
            c.derivative(x, &Inputs::zeros(), 0.0, &PerChannel::default())
        });
    }
    let t = 2.0;
    let g = vehicle.gravity;
    let (z, z_rate) = (x.output(Channel::Altitude), x.rate(Channel::Altitude));
    assert!((z - (z0 + v0 * t + 0.5 * g * t * t)).abs() < 1e-9, "z = {z}");
    assert!((z_rate - (v0 + g * t)).abs() < 1e-9, "ż = {z_rate}");
    assert!(
        (x.horizontal()[0] - (0.5 + 0.3 * t)).abs() < 1e-9,
        "x drifts at constant speed without thrust"
    );
    for channel in [Channel::Roll, Channel::Pitch, Channel::Yaw] {
        assert!(
            x.output(channel).abs() + x.rate(channel).abs() < 1e-15,
            "attitude stays at rest"
        );
    }
}

/// ẏ = y cos t, y(0) = 1 has y = exp(sin t): time-varying, so the stage times matter.
fn rk4_error(steps: usize) -> f64 {
    let (t_end, dt): (f64, f64) = (2.0, 2.0 / steps as f64);
    let mut y = Vector1::new(1.0);
    for k in 0..steps {
        y = rk4_step(k as f64 * dt, &y, dt, |_, t, y| y * t.cos());
    }
    (y[0] - t_end.sin().exp()).abs()
}

#[test]
fn rk4_converges_at_fourth_order() {
    let errors: Vec<f64> = [20, 40, 80, 160].map(rk4_error).to_vec();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(
            (3.8..4.3).contains(&order),
            "observed order {order:.3} from errors {errors:?}"
        );
    }
}

#[test]
fn rk4_integrates_the_harmonic_oscillator() {
    let mut x = SVector::<f64, 2>::new(1.0, 0.0);
    let dt = 1e-3;
    for k in 0..6283 {
        x = rk4_step(k as f64 * dt, &x, dt, |_, _, x| SVector::<f64, 2>::new(x[1], -x[0]));
    }
    let t = 6283.0 * dt;
    assert!(
        (x[0] - t.cos()).abs() < 1e-11 && (x[1] + t.sin()).abs() < 1e-11,
        "{x:?}"
    );
}
