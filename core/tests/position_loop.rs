//! `[position]`: the outer loop flies every kind of trajectory on the paper's vehicle through any
//! inner law, each vehicle's tilt references stay within ±max_tilt and carry their own rates,
//! the two lessons keep their promises, and a position scenario's mistakes are located errors.

use std::path::Path;

use quadviz_core::channel::Channel;
use quadviz_core::scenario::Scenario;
use quadviz_core::sim::{Frame, Simulation};
use quadviz_core::simulate;
use quadviz_core::summary::ControllerSummary;

const FIGURE_EIGHT: &str = include_str!("../../scenarios/figure-eight.toml");
const WAYPOINTS: &str = include_str!("../../scenarios/waypoints.toml");

fn parse(text: &str) -> Scenario {
    Scenario::parse(text, Path::new("position.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The paper's OS4 flying `trajectory` with SMC-BLF and PID under δ = sin t on every channel;
/// `start` is the `[start]` table.
fn on_the_os4(trajectory: &str, start: &str) -> String {
    format!(
        r#"
duration = 10.0
[start]
{start}
[position]
reference = {trajectory}
command_filter = 40.0
[channels.roll]
constraint = 0.4
gains = {{ c1 = 10.0, kappa = 5.0, l_delta = 1.0 }}
disturbance = {{ amplitude = 1.0, omega = 1.0 }}
[channels.pitch]
constraint = 0.4
gains = {{ c1 = 10.0, kappa = 5.0, l_delta = 1.0 }}
disturbance = {{ amplitude = 1.0, omega = 1.0 }}
[channels.yaw]
reference = {{ kind = "constant", value = 0.0 }}
constraint = 0.3
gains = {{ c1 = 5.0, kappa = 4.0, l_delta = 1.0 }}
disturbance = {{ amplitude = 1.0, omega = 1.0 }}
[channels.altitude]
constraint = 2.0
gains = {{ c1 = 5.0, kappa = 4.0, l_delta = 1.0 }}
disturbance = {{ amplitude = 1.0, omega = 1.0 }}
[[controllers]]
name = "SMC-BLF"
law = "smc-blf"
[[controllers]]
name = "PID"
law = "pid"
"#
    )
}

fn every_constraint_held(c: &ControllerSummary) -> bool {
    c.fault.is_none() && c.channels.values().all(|m| m.constraint_held)
}

fn position_rms(c: &ControllerSummary) -> f64 {
    c.position
        .as_ref()
        .expect("a [position] run has a position summary")
        .rms_error
}

#[test]
fn every_kind_of_trajectory_flies_the_papers_vehicle_through_every_inner_law() {
    let kinds = [
        // A step of 0.58 m at t = 0: its RMS is mostly the approach.
        (r#"{ kind = "constant", position = [0.5, -0.3, 1.0] }"#, "", 0.2),
        (
            r#"{ kind = "circle", center = [0.0, 0.0, 1.0], radius = 1.0, period = 10.0 }"#,
            "x = 1.0\nvy = 0.6283",
            0.03,
        ),
        (
            r#"{ kind = "lemniscate", center = [0.0, 0.0, 1.0], amplitude = 1.0, period = 10.0 }"#,
            "vx = 0.6283\nvy = 0.6283",
            0.03,
        ),
        (
            r#"{ kind = "waypoints", points = [[0.0, 0.0, 1.0], [1.0, 0.5, 0.8], [0.0, 1.0, 1.0]], times = [0.0, 4.0, 8.0], smoothness = "jerk" }"#,
            "",
            0.03,
        ),
        (
            r#"{ kind = "waypoints", points = [[0.0, 0.0, 1.0], [1.0, 0.5, 0.8], [0.0, 1.0, 1.0]], times = [0.0, 4.0, 8.0] }"#,
            "",
            0.03,
        ),
    ];
    for (trajectory, start, bound) in kinds {
        let summary = simulate(&parse(&on_the_os4(trajectory, start)));
        for c in &summary.controllers {
            assert!(
                every_constraint_held(c),
                "{trajectory}: {} held every constraint",
                c.name
            );
            let rms = position_rms(c);
            assert!(
                rms < bound,
                "{trajectory}: {} flew within {rms} m RMS, not < {bound}",
                c.name
            );
        }
    }
}

/// A held point off the start is reached: the error at the end is small, and the error the
/// summary reports is the distance from that point.
#[test]
fn a_constant_position_is_reached_and_held() {
    let scenario = parse(&on_the_os4(r#"{ kind = "constant", position = [0.5, -0.3, 1.0] }"#, ""));
    let mut last = None;
    Simulation::new(&scenario).run_to_end(|frame| last = Some(frame.clone()));
    let frame = last.unwrap();
    for v in &frame.controllers {
        let [x, y, _, _] = v.state.horizontal();
        assert!((x - 0.5).abs() < 5e-3 && (y + 0.3).abs() < 5e-3, "at ({x}, {y})");
    }
    let summary = simulate(&scenario);
    let max = summary.controllers[0].position.as_ref().unwrap().max_error;
    assert!(
        (max - (0.5f64.hypot(0.3))).abs() < 1e-9,
        "the largest error is the start's: {max}"
    );
}

/// Each vehicle's roll and pitch references stay within ±max_tilt even when the loop asks for
/// more, and their rates are their values' derivatives (the filter's exact step).
#[test]
fn tilt_references_stay_within_max_tilt_and_carry_their_own_rates() {
    // A point 20 m away: the loop saturates its tilt.
    let text = on_the_os4(r#"{ kind = "constant", position = [20.0, -20.0, 1.0] }"#, "")
        .replace("command_filter = 40.0", "command_filter = 40.0\nmax_tilt = 0.25");
    let scenario = parse(&text);
    let mut frames: Vec<Frame> = Vec::new();
    Simulation::new(&scenario).run_to_end(|frame| frames.push(frame.clone()));
    let dt = scenario.dt;
    let mut saturated = 0;
    for pair in frames.windows(2) {
        for i in 0..pair[0].controllers.len() {
            for channel in [Channel::Roll, Channel::Pitch] {
                let (now, next) = (pair[0].reference(i, channel), pair[1].reference(i, channel));
                assert!(now.value.abs() <= 0.25 + 1e-12, "{channel:?} y_d = {}", now.value);
                saturated += usize::from(now.value.abs() > 0.2499);
                // The trapezoid of the rates against the step of the values, to within the
                // trapezoid's own error (second order in dt, of the size of ÿ_d dt).
                let slope = (next.value - now.value) / dt;
                let allowed =
                    0.1 * dt * (now.acceleration.abs() + next.acceleration.abs()) + 1e-3 * now.rate.abs() + 1e-9;
                assert!(
                    (slope - 0.5 * (now.rate + next.rate)).abs() <= allowed,
                    "{channel:?} at t = {}: ẏ_d = {} but y_d moves at {slope}",
                    pair[0].time,
                    now.rate
                );
            }
        }
    }
    assert!(
        saturated > 1000,
        "the loop asked for more than max_tilt: {saturated} samples at it"
    );
    // Every vehicle kept its roll and pitch inside their constraints.
    for c in &simulate(&scenario).controllers {
        assert!(c.channels[Channel::Roll].constraint_held && c.channels[Channel::Pitch].constraint_held);
    }
}

/// The loop closes on each vehicle's own position: two vehicles with different inner laws get
/// different tilt references, and the frame's shared roll reference is not theirs.
#[test]
fn each_vehicle_gets_its_own_tilt_references() {
    let scenario = parse(&on_the_os4(
        r#"{ kind = "lemniscate", center = [0.0, 0.0, 1.0], amplitude = 1.0, period = 10.0 }"#,
        "",
    ));
    let mut differ = 0;
    Simulation::new(&scenario).run_to_end(|frame| {
        let (a, b) = (frame.reference(0, Channel::Roll), frame.reference(1, Channel::Roll));
        differ += usize::from(a.value != b.value);
        assert_eq!(frame.controllers[0].tilt.map(|[roll, _]| roll.value), Some(a.value));
        // Yaw and altitude are shared.
        assert_eq!(frame.reference(0, Channel::Yaw), frame.reference(1, Channel::Yaw));
        assert_eq!(
            frame.reference(1, Channel::Altitude).value,
            frame.trajectory.unwrap()[2].value
        );
    });
    assert!(
        differ > 5000,
        "the two vehicles' roll references differ: {differ} steps"
    );
}

#[test]
fn the_figure_eight_lesson_flies_within_a_tenth_of_a_metre_and_holds_every_constraint() {
    let summary = simulate(&parse(FIGURE_EIGHT));
    let best = summary
        .controllers
        .iter()
        .map(position_rms)
        .fold(f64::INFINITY, f64::min);
    assert!(best < 0.1, "the best position RMS is {best} m");
    for c in &summary.controllers {
        assert!(every_constraint_held(c), "{} held every constraint", c.name);
        assert_eq!(c.position.as_ref().unwrap().box_held, Some(true), "{}: the box", c.name);
    }
    let names: Vec<&str> = summary.controllers.iter().map(|c| c.law.as_str()).collect();
    assert_eq!(names, ["smc-blf", "pid"]);
}

#[test]
fn the_waypoints_lesson_holds_the_ceiling_while_smc_saturates_its_rotors() {
    let summary = simulate(&parse(WAYPOINTS));
    for c in &summary.controllers {
        assert!(every_constraint_held(c), "{} held every constraint", c.name);
        assert!(position_rms(c) < 0.1, "{}: {} m", c.name, position_rms(c));
        let saturated: f64 = c.rotor_saturation.unwrap().iter().sum();
        if c.law == "smc" {
            assert!(saturated > 4.0, "SMC's chattering saturates its rotors: {saturated} s");
        } else {
            assert_eq!(saturated, 0.0, "{} never saturates a rotor", c.name);
        }
    }
    // The ceiling is the altitude corridor's lower bound, and the climb comes within 0.2 m of it.
    let altitude = &summary.controllers[0].channels[Channel::Altitude];
    assert!(
        altitude.margin > 0.0 && altitude.margin < 0.2,
        "margin {}",
        altitude.margin
    );
}

/// (field, message) of the located error `text` gives.
fn error_of(text: &str) -> (String, String) {
    let error = Scenario::parse(text, Path::new("position.toml")).expect_err("a mistake");
    let d = error.diagnostic().unwrap_or_else(|| panic!("a located error: {error}"));
    (d.field.clone(), d.message.clone())
}

#[test]
fn a_position_scenarios_mistakes_are_located_errors_that_say_what_is_valid() {
    let base = on_the_os4(
        r#"{ kind = "circle", center = [0.0, 0.0, 1.0], radius = 1.0, period = 10.0 }"#,
        "",
    );
    let cases = [
        (
            base.replace(
                "[channels.roll]\n",
                "[channels.roll]\nreference = { kind = \"constant\", value = 0.0 }\n",
            ),
            "channels.roll.reference",
            "[position] sets roll's reference",
        ),
        (
            base.replace("[channels.roll]\n", "[channels.roll]\ninitial = { value = 0.35 }\n"),
            "channels.roll.initial.value",
            "within ±max_tilt",
        ),
        (
            base.replace(
                "[channels.pitch]\nconstraint = 0.4\n",
                "[channels.pitch]\nconstraint = 0.4\nbarrier = \"corridor\"\n",
            ),
            "channels.pitch.barrier",
            "fixed",
        ),
        (
            base.replace(
                "[channels.pitch]\nconstraint = 0.4\n",
                "[channels.pitch]\nlower = -0.4\nupper = 0.4\n",
            ),
            "channels.pitch.lower",
            "constraint = h_c",
        ),
        (
            base.replace("command_filter = 40.0", "command_filter = 40.0\nmax_tilt = 0.4"),
            // The channel has no reference of its own to blame.
            "position.max_tilt",
            "h_b = h_c − sup|y_d|",
        ),
        (
            base.replace("radius = 1.0", "radius = 0.0"),
            "position.reference.radius",
            "> 0",
        ),
        (
            base.replace("command_filter = 40.0", "command_filter = 0.0"),
            "position.command_filter",
            "> 0",
        ),
        (
            base.replace(
                "command_filter = 40.0",
                "command_filter = 40.0\nbox = { lower = [0, 0, 0], upper = [1, -1, 2] }",
            ),
            "position.box.upper",
            "empty in y",
        ),
        (
            base.replace(
                r#"{ kind = "circle", center = [0.0, 0.0, 1.0], radius = 1.0, period = 10.0 }"#,
                r#"{ kind = "waypoints", points = [[0, 0, 1], [1, 0, 1]], times = [0.0, 0.0] }"#,
            ),
            "position.reference.times",
            "increasing",
        ),
        (
            base.replace(
                r#"{ kind = "circle", center = [0.0, 0.0, 1.0], radius = 1.0, period = 10.0 }"#,
                r#"{ kind = "waypoints", points = [[0, 0, 1]], times = [0.0] }"#,
            ),
            "position.reference.points",
            "2",
        ),
        (
            base.replace("center = [0.0, 0.0, 1.0]", "center = [0.0, 1.0]"),
            "position.reference",
            "exactly 3",
        ),
    ];
    for (text, field, needle) in cases {
        let (got, message) = error_of(&text);
        assert_eq!(got, field, "{message}");
        assert!(message.contains(needle), "{field}: {message:?} says {needle:?}");
    }
    // Without [position], every channel needs its own reference.
    let plain = base
        .replace("[position]\n", "[dropped]\n")
        .split("[dropped]")
        .next()
        .unwrap()
        .to_owned()
        + &base[base.find("[channels.roll]").unwrap()..];
    let (field, message) = error_of(&plain);
    assert_eq!(field, "channels.roll", "{message}");
    assert!(message.contains("missing field `reference`"), "{message}");
}
