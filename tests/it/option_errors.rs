//! Bad values for the options beyond the ideal plant (motors, sensors, control rate, bounds,
//! barriers, model mismatch): exit 2, no recording, one message located at the field that says
//! what would be valid.

use crate::scenario_errors::{BASE, assert_invalid, edit, position, replace, with_top_level_table};

const FUNNEL: &str = include_str!("../../scenarios/funnel.toml");
const CORRIDOR: &str = include_str!("../../scenarios/corridor.toml");

#[test]
fn a_negative_motor_time_constant_is_rejected() {
    let text = with_top_level_table("[motors]\ntime_constant = -0.01");
    assert_invalid(
        &text,
        position(&text, "time_constant = -0.01", "-0.01"),
        "motors.time_constant",
        &["time_constant τ_m must be ≥ 0 s", "got -0.01"],
    )
    .also_by_check();
}

#[test]
fn a_max_speed_not_above_the_min_speed_is_rejected() {
    for max in ["100.0", "50.0"] {
        let text = with_top_level_table(&format!("[motors]\nmin_speed = 100.0\nmax_speed = {max}"));
        assert_invalid(
            &text,
            position(&text, &format!("max_speed = {max}"), max),
            "motors.max_speed",
            &[&format!(
                "max_speed = {} rad/s must exceed min_speed = 100 rad/s",
                max.trim_end_matches(".0")
            )],
        );
    }
}

#[test]
fn negative_noise_standard_deviations_are_rejected() {
    let text = with_top_level_table("[motors]\nnoise = -1.0");
    assert_invalid(
        &text,
        position(&text, "noise = -1.0", "-1.0"),
        "motors.noise",
        &["noise is a standard deviation and must be ≥ 0 rad/s"],
    );
    for field in ["noise", "rate_noise"] {
        let sensor = format!("sensor = {{ {field} = -0.1 }}");
        let text = edit(
            "disturbance = { amplitude = 1.0, omega = 1.0 }                   # δ = sin t, rad/s²",
            &format!("disturbance = {{ amplitude = 1.0, omega = 1.0 }}\n{sensor}"),
        );
        assert_invalid(
            &text,
            position(&text, &sensor, "-0.1"),
            &format!("channels.roll.sensor.{field}"),
            &[&format!("{field} is a standard deviation and must be ≥ 0")],
        );
    }
}

#[test]
fn a_sensor_delay_that_is_not_a_whole_number_of_samples_is_rejected() {
    // Control at 250 Hz: samples are 4 ms apart, so 6 ms is one and a half.
    let text = with_top_level_table("control_rate = 250.0");
    let text = replace(
        &text,
        "disturbance = { amplitude = 1.0, omega = 1.0 }                   # δ = sin t, rad/s²",
        "disturbance = { amplitude = 1.0, omega = 1.0 }\nsensor = { delay = 0.006 }",
    );
    assert_invalid(
        &text,
        position(&text, "sensor = { delay = 0.006 }", "0.006"),
        "channels.roll.sensor.delay",
        &[
            "delay = 0.006 s is not a whole number of control periods of 0.004 s",
            "0.008 s",
        ],
    )
    .also_by_check();
}

#[test]
fn a_control_rate_that_does_not_divide_the_simulation_rate_is_rejected() {
    let text = with_top_level_table("control_rate = 300.0");
    assert_invalid(
        &text,
        position(&text, "control_rate = 300.0", "300.0"),
        "control_rate",
        &[
            "control_rate = 300 Hz does not divide the simulation rate 1/dt = 1000 Hz",
            "500",
        ],
    );
    let text = with_top_level_table("control_rate = 2000.0");
    assert_invalid(
        &text,
        position(&text, "control_rate = 2000.0", "2000.0"),
        "control_rate",
        &["does not divide"],
    );
}

#[test]
fn a_bound_that_crosses_the_reference_is_rejected_with_when() {
    // The ceiling comes down to 1.05 m, below z_d = 1 m (z down): it crosses the reference.
    let text = replace(CORRIDOR, "from = 0.75, to = 0.85", "from = 0.75, to = 1.05");
    assert_invalid(
        &text,
        position(&text, "lower = { kind", "{"),
        "channels.altitude.lower",
        &["the bound crosses the reference: at t = ", "k_a = y_d − y_lo"],
    )
    .also_by_check();
}

#[test]
fn a_funnel_that_closes_faster_than_c1_allows_is_rejected_with_the_c1_or_rate_that_would_do() {
    // roll: y_hi = 0.29 e^(−6 t) + 0.16 around y_d = 0.1 cos t: at t = 0, k_b = 0.35 and
    // k̇_b = −1.74, so k̇/k = −4.971 1/s, faster than c1 = 2 allows. The funnel rate that would do:
    // c1 (h0 − y_d)/(h0 − h∞) = 2 · 0.35/0.29 = 2.414 1/s.
    let text = replace(
        FUNNEL,
        "upper = { kind = \"funnel\", from = 0.45, to = 0.16, rate = 1.5 }",
        "upper = { kind = \"funnel\", from = 0.45, to = 0.16, rate = 6.0 }",
    );
    assert_invalid(
        &text,
        position(
            &text,
            "upper = { kind = \"funnel\", from = 0.45, to = 0.16, rate = 6.0 }",
            "{",
        ),
        "channels.roll.upper",
        &[
            "the barrier k_b = y_hi − y_d closes too fast for controller \"SMC-BLF\"",
            "at t = 0.000 s, k̇/k = -4.971 1/s",
            "raise c1 to at least 4.971",
            "rate = 2.414 1/s",
        ],
    )
    .also_by_check();
}

#[test]
fn constraint_and_bounds_together_or_half_a_corridor_are_rejected() {
    let text = replace(
        FUNNEL,
        "gains = { c1 = 2.0, kappa = 5.0, l_delta = 1.0 }",
        "constraint = 0.5\ngains = { c1 = 2.0, kappa = 5.0, l_delta = 1.0 }",
    );
    assert_invalid(
        &text,
        position(&text, "lower = { kind", "{"),
        "channels.roll.lower",
        &["give either `constraint = h_c` (|y| ≤ h_c) or `lower` and `upper` bounds, not both"],
    );
    let text = replace(CORRIDOR, "upper = 1.3\n", "");
    assert_invalid(
        &text,
        position(&text, "[channels.altitude]", "[channels.altitude]"),
        "channels.altitude.upper",
        &["missing field `upper`"],
    );
}

#[test]
fn a_step_is_not_a_bound_and_a_barrier_is_a_number_or_corridor() {
    let text = replace(
        CORRIDOR,
        "upper = 1.3",
        "upper = { kind = \"step\", from = 1.3, to = 1.2, time = 5.0 }",
    );
    assert_invalid(
        &text,
        position(&text, "upper = { kind = \"step\"", "{"),
        "channels.altitude.upper",
        &["upper must be smooth in time, and a step jumps"],
    );
    let text = replace(CORRIDOR, "upper = 1.3", "upper = 1.3\nbarrier = \"coridor\"");
    assert_invalid(
        &text,
        position(&text, "barrier = \"coridor\"", "\"coridor\""),
        "channels.altitude.barrier",
        &["unknown variant `coridor`", "did you mean `corridor`?"],
    );
}

#[test]
fn a_fixed_barrier_wider_than_the_corridor_is_rejected() {
    // The ceiling leaves at most 0.15 m above z_d = 1 m.
    let text = replace(CORRIDOR, "upper = 1.3", "upper = 1.3\nbarrier = 0.2");
    assert_invalid(
        &text,
        position(&text, "barrier = 0.2", "0.2"),
        "channels.altitude.barrier",
        &["the barrier is wider than the corridor", "barrier = \"corridor\""],
    );
}

#[test]
fn a_controller_model_with_a_nonpositive_mass_is_rejected() {
    let text = replace(
        BASE,
        "name = \"SMC-BLF\"\nlaw = \"smc-blf\"",
        "name = \"SMC-BLF\"\nlaw = \"smc-blf\"\nmodel = { mass = 0.0 }",
    );
    assert_invalid(
        &text,
        position(&text, "model = { mass = 0.0 }", "0.0"),
        "controllers[1].model.mass",
        &["vehicle.mass must be > 0, got 0"],
    );
}
