//! What a scenario's errors say: the file's words and the field at fault, never the Rust types
//! the file is read into.

use std::path::Path;

use quadviz_core::scenario::{Diagnostic, Scenario};

const PAPER: &str = include_str!("../../scenarios/paper.toml");

/// The located error of scenario text that must be refused.
fn located(text: &str) -> Diagnostic {
    let error = Scenario::parse(text, Path::new("paper.toml")).expect_err(text);
    error
        .diagnostic()
        .unwrap_or_else(|| panic!("a located error: {error}"))
        .clone()
}

/// The located error for the paper with its first `old` replaced by `new`.
fn error(old: &str, new: &str) -> Diagnostic {
    assert!(PAPER.contains(old), "{old}");
    located(&PAPER.replacen(old, new, 1))
}

#[test]
fn a_value_of_the_wrong_type_says_what_toml_would_do() {
    let smc = "law = \"smc\"\n";
    let roll_gains = "gains = { c1 = 2.0, kappa = 5.0, l_delta = 1.0 }";
    let cases = [
        (smc, "law = \"smc\"\nmodel = 5\n", "controllers[0].model", "a table"),
        (
            smc,
            "law = \"smc\"\nsafety_filter = \"cbf\"\n",
            "controllers[0].safety_filter",
            "a table with a `kind`",
        ),
        (roll_gains, "gains = 5", "channels.roll.gains", "a table"),
        (
            "reference = { kind = \"cosine\", amplitude = 0.1, omega = 1.0 }",
            "reference = 3",
            "channels.roll.reference",
            "a table with a `kind`",
        ),
        (
            "initial = { value = 0.25, rate = 1.5 }",
            "initial = \"x\"",
            "channels.roll.initial",
            "a table",
        ),
        (
            "name = \"paper\"",
            "name = \"paper\"\nposition = 5",
            "position",
            "a table",
        ),
    ];
    for (old, new, field, expected) in cases {
        let d = error(old, new);
        assert_eq!(d.field, field, "{new}: {d}");
        assert!(d.message.contains(&format!("expected {expected}")), "{new}: {d}");
        for rust in ["struct ", "enum ", "Raw", "Override", "GainTable"] {
            assert!(!d.message.contains(rust), "{new} names a Rust type: {d}");
        }
    }
}

#[test]
fn a_controllers_gain_override_is_blamed_where_it_is_given() {
    // The PID's defaults hold on every channel; kp = 10 on roll breaks kd × kp > ki there.
    let pid = include_str!("../../scenarios/pid.toml");
    let text = pid.replacen("[controllers.gains.roll]\n", "[controllers.gains.roll]\nkp = 10\n", 1);
    let d = located(&text);
    assert_eq!(d.field, "controllers[2].gains.roll.kp", "{d}");
    let line = text.lines().position(|l| l == "kp = 10").unwrap() + 1;
    assert_eq!(d.line, line, "{d}");
    assert!(d.message.contains("lower ki, or raise kp or kd"), "{d}");
    // A huge value is said in a few digits, not hundreds.
    let text = pid.replacen(
        "[controllers.gains.roll]\n",
        "[controllers.gains.roll]\nki = 1e300\n",
        1,
    );
    let d = located(&text);
    assert_eq!(d.field, "controllers[2].gains.roll.ki", "{d}");
    assert!(d.message.contains("ki = 1e300") && d.message.len() < 300, "{d}");
}

#[test]
fn a_tilt_wider_than_the_constraint_blames_max_tilt_under_position() {
    let figure_eight = include_str!("../../scenarios/figure-eight.toml");
    let text = figure_eight.replacen("max_tilt = 0.3 ", "max_tilt = 0.45 ", 1);
    let d = located(&text);
    assert_eq!(d.field, "position.max_tilt", "{d}");
    assert!(d.message.contains("sup|y_d| = 0.45 rad ≥ h_c = 0.4 rad"), "{d}");
    assert!(d.message.contains("lower [position] max_tilt"), "{d}");
}

/// The located error for the paper with `extra` appended (a table of its own).
fn error_with(base: &str, extra: &str) -> Diagnostic {
    located(&format!("{base}\n{extra}\n"))
}

#[test]
fn loops_that_diverge_as_sampled_and_rotors_that_cannot_hover_are_refused() {
    // k·dt = 5 flipped the vehicle in 19 ms; kp = 1e6 breaks kp·dt < 2 kd.
    for (extra, field, phrase) in [
        (
            "[inner_loops]\nrate_gain = 5000.0",
            "inner_loops.rate_gain",
            "k_rate·dt = 5 ≥ 2",
        ),
        (
            "[inner_loops]\nattitude_kp = 1e6",
            "inner_loops.attitude_kp",
            "kp·dt < 2 kd",
        ),
        (
            "[inner_loops]\nattitude_kd = 0.0",
            "inner_loops.attitude_kp",
            "kp·dt < 2 kd",
        ),
        (
            "[inner_loops]\nattitude_kd = 2500.0",
            "inner_loops.attitude_kd",
            "kd·dt = 2.5 ≥ 2",
        ),
        ("[motors]\nmax_speed = 1.0", "motors.max_speed", "225.6"),
    ] {
        let d = error_with(PAPER, extra);
        assert_eq!(d.field, field, "{extra}: {d}");
        assert!(d.message.contains(phrase), "{extra}: {d}");
    }
    let d = error_with(PAPER, "[vehicle]\ngravity = 1e300");
    assert_eq!(d.field, "vehicle.gravity", "{d}");
    let figure_eight = include_str!("../../scenarios/figure-eight.toml");
    let text = figure_eight.replacen("command_filter = 40.0 ", "command_filter = 1e300 ", 1);
    let d = located(&text);
    assert_eq!(d.field, "position.command_filter", "{d}");
    // The defaults, and the shipped lessons, still fly.
    for extra in [
        "[inner_loops]\nrate_gain = 50.0\nattitude_kp = 400.0\nattitude_kd = 40.0",
        "[motors]\nmax_speed = 400.0",
    ] {
        Scenario::parse(&format!("{PAPER}\n{extra}\n"), Path::new("s.toml")).unwrap_or_else(|e| panic!("{extra}: {e}"));
    }
}

#[test]
fn default_inner_loops_unstable_at_a_coarse_dt_are_a_warning_not_an_error() {
    // No controller of the paper commands at the inner loops' levels: their defaults, tuned for
    // 1 ms, do not make a coarse run invalid, but a controller brought to it at those levels
    // would diverge, which the warning says.
    let text = PAPER.replacen("dt = 0.001", "dt = 0.1", 1);
    let scenario = Scenario::parse(&text, Path::new("coarse.toml")).unwrap_or_else(|e| panic!("{e}"));
    let said: Vec<&String> = scenario
        .warnings
        .iter()
        .filter(|w| w.contains("default [inner_loops]"))
        .collect();
    assert_eq!(said.len(), 2, "the rate and the attitude loop: {:?}", scenario.warnings);
    assert!(said[0].contains("k_rate·dt = 5 ≥ 2"), "{said:?}");
}
