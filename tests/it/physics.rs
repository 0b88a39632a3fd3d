//! The plant, the integrator and the mixer against closed forms.

use nalgebra::{SVector, Vector1};
use quadviz::integrate::rk4_step;
use quadviz::model::{Inputs, State, Vehicle};

#[test]
fn hover_is_an_equilibrium() {
    let vehicle = Vehicle::default();
    let c = vehicle.coefficients();
    let u = Inputs::new(vehicle.hover_thrust(), 0.0, 0.0, 0.0);
    let rotors = vehicle.rotor_speeds(&u);
    assert_eq!(rotors.clamped, 0);
    assert!(
        (rotors.speeds[0] - 225.7).abs() < 0.1,
        "hover Ω ≈ 225.7 rad/s (MODEL.md), got {}",
        rotors.speeds[0]
    );
    let mut x = State::zeros();
    x[6] = 1.0; // 1 m below the origin
    let dx = c.derivative(&x, &u, rotors.residual(), &[0.0; 4]);
    assert!(dx.amax() < 1e-12, "ẋ at hover must vanish, got {dx:?}");
    let x0 = x;
    for k in 0..1000 {
        x = rk4_step(k as f64 * 1e-3, &x, 1e-3, |_, x| {
            c.derivative(x, &u, rotors.residual(), &[0.0; 4])
        });
    }
    assert!((x - x0).amax() < 1e-12, "hover drifted over 1 s: {:?}", x - x0);
}

#[test]
fn free_fall_matches_closed_form() {
    let vehicle = Vehicle::default();
    let c = vehicle.coefficients();
    let (z0, v0) = (1.0, -2.0); // thrown upwards (z down)
    let mut x = State::zeros();
    x[6] = z0;
    x[7] = v0;
    x[8] = 0.5;
    x[9] = 0.3;
    let dt = 1e-3;
    for k in 0..2000 {
        x = rk4_step(k as f64 * dt, &x, dt, |_, x| {
            c.derivative(x, &Inputs::zeros(), 0.0, &[0.0; 4])
        });
    }
    let t = 2.0;
    let g = vehicle.gravity;
    assert!((x[6] - (z0 + v0 * t + 0.5 * g * t * t)).abs() < 1e-9, "z = {}", x[6]);
    assert!((x[7] - (v0 + g * t)).abs() < 1e-9, "ż = {}", x[7]);
    assert!(
        (x[8] - (0.5 + 0.3 * t)).abs() < 1e-9,
        "x drifts at constant speed without thrust"
    );
    assert!(x.rows(0, 6).amax() < 1e-15, "attitude stays at rest");
}

/// ẏ = y cos t, y(0) = 1 has y = exp(sin t): time-varying, so the stage times matter.
fn rk4_error(steps: usize) -> f64 {
    let (t_end, dt): (f64, f64) = (2.0, 2.0 / steps as f64);
    let mut y = Vector1::new(1.0);
    for k in 0..steps {
        y = rk4_step(k as f64 * dt, &y, dt, |t, y| y * t.cos());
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
        x = rk4_step(k as f64 * dt, &x, dt, |_, x| SVector::<f64, 2>::new(x[1], -x[0]));
    }
    let t = 6283.0 * dt;
    assert!(
        (x[0] - t.cos()).abs() < 1e-11 && (x[1] + t.sin()).abs() < 1e-11,
        "{x:?}"
    );
}

#[test]
fn mixer_round_trips_inputs_and_rotor_speeds() {
    let vehicle = Vehicle::default();
    for (i, u) in [
        Inputs::new(6.3765, 0.0, 0.0, 0.0),
        Inputs::new(8.0, 0.1, -0.05, 0.02),
        Inputs::new(5.0, -0.2, 0.15, -0.03),
        Inputs::new(12.0, 0.3, 0.3, 0.05),
    ]
    .iter()
    .enumerate()
    {
        let rotors = vehicle.rotor_speeds(u);
        assert_eq!(rotors.clamped, 0, "case {i}");
        let back = vehicle.inputs_from_rotor_speeds(&rotors.speeds);
        assert!(
            (back - u).amax() < 1e-12 * u.amax().max(1.0),
            "case {i}: {u:?} → {back:?}"
        );
        let again = vehicle.rotor_speeds(&back);
        for (a, b) in rotors.speeds.iter().zip(again.speeds) {
            assert!((a - b).abs() < 1e-9, "case {i}: Ω round trip");
        }
    }
}

#[test]
fn mixer_clamps_and_counts_rotors_that_would_spin_backwards() {
    let vehicle = Vehicle::default();
    let rotors = vehicle.rotor_speeds(&Inputs::new(0.1, 0.5, 0.0, 0.0));
    assert_eq!(
        rotors.clamped, 1,
        "rotor 2 needs Ω² < 0 for a large roll torque at low thrust"
    );
    assert_eq!(rotors.speeds[1], 0.0);
    assert!(rotors.speeds.iter().all(|w| w.is_finite() && *w >= 0.0));
}
