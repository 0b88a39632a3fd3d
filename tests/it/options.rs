//! The options beyond the ideal plant, in behaviour: the moving barrier holds under worst-case
//! disturbance, rotors lag as a first-order system, a slower control rate holds its command,
//! delayed sensors read the past, a mismatched model is named and costs tracking, noise is
//! seeded, and the paper's ideal vehicle stays bit-identical beside the others.

use std::path::Path;

use quadviz::channel::Channel;
use quadviz::control::Law;
use quadviz::scenario::Scenario;
use quadviz::sim::{Frame, Simulation};
use quadviz::simulate;
use quadviz::summary::Summary;

use crate::common::{Recording, quadviz, run_ok, scenario};

fn shipped(name: &str) -> String {
    std::fs::read_to_string(scenario(name)).unwrap()
}

fn parse(text: &str) -> Scenario {
    Scenario::parse(text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// `text` with every `disturbance = …` line replaced by `disturbance = {replacement}`.
fn with_disturbance(text: &str, replacement: &str) -> String {
    text.lines()
        .map(|line| {
            if line.starts_with("disturbance = ") {
                format!("disturbance = {replacement}")
            } else {
                line.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn frames(scenario: &Scenario, mut each: impl FnMut(&Scenario, &Frame)) {
    Simulation::new(scenario).run_to_end(|frame| each(scenario, frame));
}

#[test]
fn smc_blf_keeps_the_error_inside_a_moving_barrier_under_worst_case_disturbance() {
    let sign_controller =
        "\n[[controllers]]\nname = \"SMC-BLF-sign\"\nlaw = \"smc-blf\"\ndisturbance_term = \"sign\"\n";
    for lesson in ["funnel.toml", "corridor.toml"] {
        // |δ| = L_δ = 1: constant either way, and sinusoids in several phases.
        for delta in [
            "{ constant = 1.0 }",
            "{ constant = -1.0 }",
            "{ amplitude = 1.0, omega = 1.0 }",
            "{ amplitude = 1.0, omega = 3.0, phase = 1.5708 }",
            "{ amplitude = -1.0, omega = 0.5 }",
        ] {
            let scenario = parse(&(with_disturbance(&shipped(lesson), delta) + sign_controller));
            let mut checked = 0u64;
            frames(&scenario, |scenario, frame| {
                assert!(frame.faults.is_empty(), "{lesson}, δ = {delta}: {:?}", frame.faults);
                for (spec, vehicle) in scenario.controllers.iter().zip(&frame.controllers) {
                    if spec.design.sliding().is_none_or(|s| s.law != Law::SmcBlf) {
                        continue;
                    }
                    for channel in Channel::ALL {
                        let corridor = &frame.corridors[channel];
                        let eta1 = vehicle.state.output(channel) - frame.references[channel].value;
                        assert!(
                            -corridor.barrier.below < eta1 && eta1 < corridor.barrier.above,
                            "{lesson}, δ = {delta}, {} {channel:?} at t = {}: η1 = {eta1} outside (−{}, {})",
                            spec.name,
                            frame.time,
                            corridor.barrier.below,
                            corridor.barrier.above
                        );
                        checked += 1;
                    }
                }
            });
            assert_eq!(
                checked,
                2 * 4 * (scenario.steps + 1),
                "every step of both BLF controllers"
            );
        }
    }
}

#[test]
fn the_lessons_show_what_they_say() {
    let funnel = simulate(&parse(&shipped("funnel.toml")));
    let corridor = simulate(&parse(&shipped("corridor.toml")));
    for summary in [&funnel, &corridor] {
        let [smc, blf] = [&summary.controllers[0], &summary.controllers[1]];
        assert!(blf.channels.values().all(|c| c.constraint_held) && blf.fault.is_none());
        assert!(
            smc.channels.values().any(|c| !c.constraint_held),
            "SMC leaves its bounds"
        );
    }
    assert!(
        !corridor.controllers[0].channels[Channel::Altitude].constraint_held,
        "SMC touches the ceiling"
    );
    let actuators = simulate(&parse(&shipped("actuators.toml")));
    let [_, blf, ideal] = [0, 1, 2].map(|i| &actuators.controllers[i]);
    let fault = blf.fault.as_ref().expect("the saturating rotors break the guarantee");
    assert!(
        fault.cause.contains("reached the barrier") && fault.time < 0.2,
        "{fault:?}"
    );
    assert!(blf.rotor_saturation.is_some_and(|s| s.iter().any(|&t| t > 0.0)));
    assert!(ideal.fault.is_none() && ideal.channels.values().all(|c| c.constraint_held));
    assert_eq!(ideal.rotor_saturation, None, "the ideal vehicle has no rotor limits");
}

/// The paper, with a third controller `extra` appended.
fn paper_with(top: &str, extra: &str) -> String {
    let paper = shipped("paper.toml");
    let paper = paper.replacen("dt = 0.001", &format!("dt = 0.001\n{top}\n"), 1);
    format!("{paper}\n{extra}\n")
}

#[test]
fn the_ideal_vehicle_beside_non_ideal_ones_is_bit_identical_to_the_paper() {
    let noisy = "[motors]\ntime_constant = 0.02\nmax_speed = 400.0\nnoise = 1.0";
    let mut text = paper_with(
        noisy,
        "[[controllers]]\nname = \"SMC-BLF-ideal\"\nlaw = \"smc-blf\"\nideal = true",
    );
    text = text.replacen(
        "disturbance = { amplitude = 1.0, omega = 1.0 }                   # δ = sin t, rad/s²",
        "disturbance = { amplitude = 1.0, omega = 1.0 }\nsensor = { noise = 0.01, delay = 0.002 }",
        1,
    );
    let with_options = simulate(&parse(&text));
    let paper = simulate(&parse(&shipped("paper.toml")));
    let mut ideal = with_options.controllers[2].clone();
    ideal.name = "SMC-BLF".into();
    assert_eq!(ideal, paper.controllers[1]);
    assert_ne!(
        with_options.controllers[1], paper.controllers[1],
        "the options do change the others"
    );
}

#[test]
fn explicit_ideal_defaults_change_nothing() {
    let text = paper_with(
        "control_rate = 1000.0\n[motors]\ntime_constant = 0.0\nmin_speed = 0.0\nnoise = 0.0",
        "",
    )
    .replacen(
        "disturbance = { amplitude = 1.0, omega = 1.0 }                   # δ = sin t, rad/s²",
        "disturbance = { amplitude = 1.0, omega = 1.0 }\nsensor = { noise = 0.0, bias = 0.0, delay = 0.0 }",
        1,
    );
    let mut explicit = simulate(&parse(&text));
    explicit.scenario = "paper".into();
    assert_eq!(explicit, simulate(&parse(&shipped("paper.toml"))));
}

#[test]
fn rotors_with_lag_follow_their_command_as_a_first_order_system() {
    let tau = 0.05;
    let scenario = parse(&paper_with(&format!("[motors]\ntime_constant = {tau}"), ""));
    // Ω̇ = (Ω_cmd − Ω)/τ with Ω_cmd held over the step, solved exactly.
    let ratio = (-scenario.dt / tau).exp();
    let mut previous: Option<Vec<([f64; 4], [f64; 4])>> = None;
    let mut lagging = 0;
    frames(&scenario, |_, frame| {
        let now: Vec<_> = frame
            .controllers
            .iter()
            .map(|v| (v.actual_rotor_speeds, v.rotor_speeds))
            .collect();
        if let Some(before) = &previous {
            for ((actual_before, commanded), (actual, _)) in before.iter().zip(&now) {
                for k in 0..4 {
                    let expected = commanded[k] + (actual_before[k] - commanded[k]) * ratio;
                    assert!(
                        (actual[k] - expected).abs() < 1e-9 * commanded[k].abs().max(1.0),
                        "t = {}",
                        frame.time
                    );
                    lagging += usize::from((actual[k] - commanded[k]).abs() > 1.0);
                }
            }
        }
        previous = Some(now);
    });
    assert!(
        lagging > 100,
        "the rotors lag their command ({lagging} samples over 1 rad/s)"
    );
}

#[test]
fn a_slower_control_rate_holds_the_command_between_samples() {
    let scenario = parse(&paper_with("control_rate = 250.0", ""));
    assert_eq!(scenario.control_every, 4);
    let mut held = None;
    frames(&scenario, |_, frame| {
        let inputs: Vec<_> = frame.controllers.iter().map(|v| v.command).collect();
        if frame.step % 4 != 0 {
            assert_eq!(Some(&inputs), held.as_ref(), "held at step {}", frame.step);
        } else if frame.step > 0 {
            assert_ne!(Some(&inputs), held.as_ref(), "a new command at step {}", frame.step);
        }
        held = Some(inputs);
    });
}

#[test]
fn a_delayed_sensor_reads_the_state_of_that_many_samples_ago() {
    let text = paper_with("", "").replacen(
        "disturbance = { amplitude = 1.0, omega = 1.0 }                   # δ = sin t, rad/s²",
        "disturbance = { amplitude = 1.0, omega = 1.0 }\nsensor = { delay = 0.003 }",
        1,
    );
    let scenario = parse(&text);
    let mut history: Vec<Vec<(f64, f64)>> = Vec::new();
    frames(&scenario, |_, frame| {
        let truth: Vec<_> = frame
            .controllers
            .iter()
            .map(|v| (v.state.output(Channel::Roll), v.state.output(Channel::Pitch)))
            .collect();
        history.push(truth.clone());
        let seen = &history[history.len().saturating_sub(4)];
        for (v, ((roll, _), (_, pitch))) in frame.controllers.iter().zip(seen.iter().zip(&truth)) {
            assert_eq!(
                v.measured[Channel::Roll][0],
                *roll,
                "roll is 3 samples late at step {}",
                frame.step
            );
            assert_eq!(v.measured[Channel::Pitch][0], *pitch, "pitch is not delayed");
        }
    });
}

#[test]
fn a_mismatched_model_is_named_in_the_summary_and_costs_tracking() {
    // A payload: the plant weighs 0.8 kg; one SMC-BLF still believes the nominal 0.65 kg.
    let text = paper_with(
        "[vehicle]\nmass = 0.8",
        "[[controllers]]\nname = \"SMC-BLF-nominal\"\nlaw = \"smc-blf\"\nmodel = { mass = 0.65 }",
    );
    let summary: Summary = simulate(&parse(&text));
    let [exact, nominal] = [1, 2].map(|i| &summary.controllers[i]);
    assert!(exact.model_mismatch.is_empty());
    assert_eq!(nominal.model_mismatch, ["mass 0.65 kg (plant 0.8 kg)"]);
    let rms = |c: &quadviz::summary::ControllerSummary| c.channels[Channel::Altitude].rms_error;
    assert!(
        rms(nominal) > 1.5 * rms(exact),
        "{} against {}",
        rms(nominal),
        rms(exact)
    );
    assert!(
        summary
            .table()
            .contains("SMC-BLF-nominal  controller's model differs from the plant: mass 0.65 kg")
    );
}

#[test]
fn motor_and_sensor_noise_are_seeded_and_reproducible() {
    let text = shipped("actuators.toml");
    let run = |text: &str| simulate(&parse(text));
    let first = run(&text);
    assert_eq!(first, run(&text));
    let reseeded = run(&text.replacen("dt = 0.001", "seed = 1\ndt = 0.001", 1));
    assert_ne!(
        first.controllers[0], reseeded.controllers[0],
        "the seed moves the noise"
    );
}

#[test]
fn the_recording_shows_actual_rotors_realised_inputs_measured_outputs_and_moving_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("actuators.rrd");
    run_ok(
        quadviz()
            .arg(scenario("actuators.toml"))
            .arg("--save")
            .arg(&rrd)
            .arg("-q"),
    );
    let recording = Recording::open(&rrd);
    let entities = recording.entities();
    for entity in [
        "/plots/rotors/actual",
        "/plots/roll/input/realised",
        "/plots/altitude/output/measured",
    ] {
        assert!(entities.iter().any(|e| e == entity), "{entity} in {entities:?}");
    }
    assert_eq!(
        recording.scalars("/plots/rotors/actual")[0].1.len(),
        12,
        "3 controllers × 4 rotors"
    );
    let events: Vec<String> = recording.events().into_iter().map(|(_, t)| t).collect();
    assert!(
        events
            .iter()
            .any(|e| e.contains("SMC-BLF: rotor(s) Ω1") && e.contains("saturated")),
        "{events:?}"
    );

    let rrd = dir.path().join("corridor.rrd");
    run_ok(
        quadviz()
            .arg(scenario("corridor.toml"))
            .arg("--save")
            .arg(&rrd)
            .arg("-q"),
    );
    let recording = Recording::open(&rrd);
    let rows = recording.scalars("/plots/altitude/output");
    // [y_d, y_d + k_b, y_d − k_a, y_hi, y_lo, SMC, SMC-BLF]: the ceiling comes down 0.75 → 0.85.
    let (first, last) = (&rows[0].1, &rows[rows.len() - 1].1);
    assert_eq!(first[..5], [1.0, 1.3, 0.75, 1.3, 0.75]);
    assert!(
        (last[4] - 0.85).abs() < 1e-12 && (last[2] - 0.85).abs() < 1e-12,
        "{last:?}"
    );
    assert!(recording.entities().iter().any(|e| e == "/world/ceiling"));
}
