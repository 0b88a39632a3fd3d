//! Every command level of the `Controller` trait flies the paper's vehicle from the paper's
//! initial state (scenarios/paper.toml, δ = sin t on every channel): small controllers written
//! here, one per level, each tracking the paper's references within a stated tolerance.

use std::path::Path;

use quadviz_core::channel::{Channel, PerChannel};
use quadviz_core::control::{Command, ControlFault, Controller, Decision, Observation};
use quadviz_core::plant::Inputs;
use quadviz_core::scenario::Scenario;
use quadviz_core::sim::{Frame, Simulation};

const PAPER: &str = include_str!("../../scenarios/paper.toml");
/// The paper's scenario with `make`'s controller in place of the file's.
fn paper_with(make: impl Fn() -> Box<dyn Controller> + Send + Sync + 'static) -> Scenario {
    let mut scenario = Scenario::parse(PAPER, Path::new("paper.toml")).unwrap();
    scenario.controllers.clear();
    scenario.add_controller("mine", make).unwrap();
    scenario
}

/// Every frame of the run of the scenario's only controller; the test fails on a fault.
fn fly(scenario: &Scenario) -> Vec<Frame> {
    let mut frames = Vec::new();
    Simulation::new(scenario).run_to_end(|frame| frames.push(frame.clone()));
    let faults: Vec<_> = frames.iter().flat_map(|f| f.faults.clone()).collect();
    assert!(faults.is_empty(), "{faults:?}");
    assert_eq!(frames.last().map(|f| f.time), Some(scenario.duration), "ran to the end");
    frames
}

/// The largest |y − y_d| per channel over the frames from `from` s on.
fn worst_error(frames: &[Frame], from: f64) -> PerChannel<f64> {
    PerChannel::from_fn(|channel| {
        frames
            .iter()
            .filter(|f| f.time >= from)
            .map(|f| (f.controllers[0].state.output(channel) - f.references[channel].value).abs())
            .fold(0.0, f64::max)
    })
}

/// U1 from a PD on the altitude error through the model: z̈ = z̈_d − 25 η1 − 10 η2 (ω = 5 rad/s,
/// critically damped).
fn thrust(o: &Observation) -> f64 {
    let r = &o.references[Channel::Altitude];
    let eta1 = o.state.output(Channel::Altitude) - r.value;
    let eta2 = o.state.rate(Channel::Altitude) - r.rate;
    let wanted = r.acceleration - 25.0 * eta1 - 10.0 * eta2;
    let f = o.coefficients.drift(Channel::Altitude, o.state, o.omega_r);
    (wanted - f) / o.coefficients.input_gain(Channel::Altitude, o.attitude)
}

fn decide(command: Command) -> Result<Decision, ControlFault> {
    Ok(Decision {
        command,
        signals: PerChannel::default(),
    })
}

/// Hands the references' angles to the attitude loop.
struct Attitude;
impl Controller for Attitude {
    fn law(&self) -> &str {
        "attitude"
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        decide(Command::ThrustAttitude {
            thrust: thrust(o),
            attitude: Channel::ATTITUDE.map(|c| o.references[c].value),
        })
    }
}

/// An outer P on the angle error, through the rate loop: ω_d = ẏ_d − 5 η1.
struct Rates;
impl Controller for Rates {
    fn law(&self) -> &str {
        "rates"
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        let rate = |c: Channel| o.references[c].rate - 5.0 * (o.state.output(c) - o.references[c].value);
        decide(Command::ThrustRates {
            thrust: thrust(o),
            rates: Channel::ATTITUDE.map(rate),
        })
    }
}

/// Level hover for the first 2 s, then the references: a PD through the model on every channel
/// (ω = 10 rad/s, critically damped), flown as the rotor speeds the model's inverse mixer gives.
struct Speeds;
impl Controller for Speeds {
    fn law(&self) -> &str {
        "speeds"
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        let tracking = o.time >= 2.0;
        let mut inputs = Inputs::zeros();
        for channel in Channel::ALL {
            let r = &o.references[channel];
            let (y_d, rate_d, acceleration_d) = match (tracking, channel) {
                (true, _) => (r.value, r.rate, r.acceleration),
                (false, Channel::Altitude) => (1.0, 0.0, 0.0),
                (false, _) => (0.0, 0.0, 0.0),
            };
            let wanted =
                acceleration_d - 100.0 * (o.state.output(channel) - y_d) - 20.0 * (o.state.rate(channel) - rate_d);
            let f = o.coefficients.drift(channel, o.state, o.omega_r);
            inputs.set_channel(channel, (wanted - f) / o.coefficients.input_gain(channel, o.attitude));
        }
        decide(Command::RotorSpeeds(o.model.rotor_speeds(&inputs).speeds))
    }
}

#[test]
fn thrust_and_attitude_track_the_paper_s_references() {
    let frames = fly(&paper_with(|| Box::new(Attitude)));
    let worst = worst_error(&frames, 2.0);
    // The PD's lag kd/kp · |ẏ_d| ≤ 0.1 · 0.1 rad and δ/kp ≤ 1/400 rad.
    for channel in Channel::ATTITUDE {
        assert!(worst[channel] < 0.02, "{channel:?}: {}", worst[channel]);
    }
    // δ/25 = 0.04 m at worst for the thrust's PD.
    assert!(
        worst[Channel::Altitude] < 0.05,
        "altitude: {}",
        worst[Channel::Altitude]
    );
    let last = &frames[frames.len() - 1].controllers[0];
    assert!(
        matches!(last.level_command, Command::ThrustAttitude { .. }),
        "{:?}",
        last.level_command
    );
}

#[test]
fn thrust_and_rates_from_an_outer_p_track_the_paper_s_references() {
    let frames = fly(&paper_with(|| Box::new(Rates)));
    let worst = worst_error(&frames, 2.0);
    // δ/k_rate = 0.02 rad/s of rate error, 0.004 rad through the outer P, plus the lag.
    for channel in Channel::ATTITUDE {
        assert!(worst[channel] < 0.006, "{channel:?}: {}", worst[channel]);
    }
    // δ/25 = 0.04 m at worst for the thrust's PD.
    assert!(
        worst[Channel::Altitude] < 0.05,
        "altitude: {}",
        worst[Channel::Altitude]
    );
}

#[test]
fn rotor_speeds_hold_hover_then_track_the_paper_s_references() {
    let frames = fly(&paper_with(|| Box::new(Speeds)));
    let hover: Vec<_> = frames.iter().filter(|f| (1.5..2.0).contains(&f.time)).collect();
    for f in &hover {
        let x = &f.controllers[0].state;
        for channel in Channel::ATTITUDE {
            assert!(
                x.output(channel).abs() < 0.02,
                "{channel:?} at {} s: {}",
                f.time,
                x.output(channel)
            );
        }
        assert!((x.output(Channel::Altitude) - 1.0).abs() < 0.05, "z at {} s", f.time);
    }
    let worst = worst_error(&frames, 4.0);
    // δ/kp = 0.01 rad (or m) at worst.
    for channel in Channel::ALL {
        assert!(worst[channel] < 0.012, "{channel:?}: {}", worst[channel]);
    }
    // The rotors fly exactly the speeds commanded (ideal rotors, no limit reached).
    let last = &frames[frames.len() - 1].controllers[0];
    let Command::RotorSpeeds(speeds) = last.level_command else {
        panic!("{:?}", last.level_command)
    };
    assert_eq!(last.rotor_speeds, speeds);
}

#[test]
fn the_attitude_loop_runs_at_every_step_not_only_at_the_control_samples() {
    let mut scenario = paper_with(|| Box::new(Attitude));
    scenario.control_every = 10;
    let frames = fly(&scenario);
    let between = frames[1..10].iter().map(|f| f.controllers[0]);
    let first = frames[0].controllers[0];
    for vehicle in between {
        assert_eq!(vehicle.level_command, first.level_command, "held between samples");
        assert_ne!(
            vehicle.command.channel(Channel::Roll),
            first.command.channel(Channel::Roll),
            "re-flown"
        );
    }
}

/// Commands rotor 1 at 400 rad/s and the others at hover's.
struct OneFast;
impl Controller for OneFast {
    fn law(&self) -> &str {
        "one-fast"
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        let hover = o
            .model
            .rotor_speeds(&Inputs::new(o.model.hover_thrust(), 0.0, 0.0, 0.0));
        let mut speeds = hover.speeds;
        speeds[0] = 400.0;
        decide(Command::RotorSpeeds(speeds))
    }
}

#[test]
fn the_motors_limits_clip_a_rotor_speeds_command() {
    let mut scenario = paper_with(|| Box::new(OneFast));
    scenario.motors.max_speed = Some(300.0);
    scenario.duration = 0.1;
    scenario.steps = 100;
    let frames = fly(&scenario);
    let vehicle = &frames[50].controllers[0];
    assert_eq!(vehicle.rotor_speeds[0], 300.0);
    assert_eq!(vehicle.saturated, [true, false, false, false]);
    assert!(vehicle.rotor_speeds[1] < 300.0);
    assert_eq!(vehicle.actual_rotor_speeds[0], 300.0, "the rotor holds its limit");
}

#[test]
fn a_safety_filter_refuses_a_command_that_is_not_a_wrench() {
    let text = PAPER.replace(
        "law = \"smc\"",
        "law = \"smc\"\nsafety_filter = { kind = \"cbf\", alpha1 = 20.0, alpha2 = 20.0 }",
    );
    let mut scenario = Scenario::parse(&text, Path::new("paper.toml")).unwrap();
    assert!(scenario.controllers[0].safety_filter.is_some());
    scenario.controllers[0].design = quadviz_core::control::Design::Custom(std::sync::Arc::new(|| Box::new(Attitude)));
    let mut faults = Vec::new();
    Simulation::new(&scenario).run_to_end(|frame| faults.extend(frame.faults.iter().cloned()));
    let (index, fault) = faults.first().expect("it stops");
    assert_eq!(*index, 0);
    assert!(format!("{fault}").contains("filters only a wrench"), "{fault}");
}

/// Asks for a NaN roll rate.
struct NanRate;
impl Controller for NanRate {
    fn law(&self) -> &str {
        "nan-rate"
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        decide(Command::ThrustRates {
            thrust: o.model.hover_thrust(),
            rates: [f64::NAN, 0.0, 0.0],
        })
    }
}

#[test]
fn a_level_command_that_is_not_finite_stops_its_run() {
    let mut faults = Vec::new();
    Simulation::new(&paper_with(|| Box::new(NanRate))).run_to_end(|frame| faults.extend(frame.faults.iter().cloned()));
    assert_eq!(faults, [(0, quadviz_core::sim::Fault::NonFinite)]);
}

/// Commands a roll rate of 0.5 rad/s, no pitch or yaw rate, and hover's thrust.
struct Spin;
impl Controller for Spin {
    fn law(&self) -> &str {
        "spin"
    }
    fn command(&mut self, o: &Observation) -> Result<Decision, ControlFault> {
        decide(Command::ThrustRates {
            thrust: thrust(o),
            rates: [0.5, 0.0, 0.0],
        })
    }
}

/// `[inner_loops]` sets the rate loop's gain: from rest, φ̇ reaches 0.5 (1 − e^(−k_rate t)).
#[test]
fn the_inner_loops_gains_come_from_the_scenario_file() {
    let text = PAPER.replace(
        "initial = { value = 0.25, rate = 1.5 }",
        "initial = { value = 0.0, rate = 0.0 }",
    );
    assert_ne!(text, PAPER, "roll starts at rest");
    for (gain, table) in [(50.0, ""), (10.0, "\n[inner_loops]\nrate_gain = 10.0\n")] {
        let mut scenario = Scenario::parse(&format!("{text}{table}"), Path::new("loops.toml")).unwrap();
        assert_eq!(scenario.inner_loops.rate.gain, gain);
        scenario.controllers.clear();
        scenario.add_controller("spin", || Box::new(Spin)).unwrap();
        let frames = fly(&Scenario {
            duration: 0.1,
            steps: 100,
            ..scenario
        });
        let rate = frames[100].controllers[0].state.rate(Channel::Roll);
        // δ = sin t adds ∫ sin t dt ≤ 0.005 rad/s over 0.1 s.
        let expected = 0.5 * (1.0 - (-gain * 0.1f64).exp());
        assert!(
            (rate - expected).abs() < 0.01,
            "k_rate = {gain}: φ̇(0.1) = {rate}, not {expected}"
        );
    }
    let error = Scenario::parse(
        &format!("{PAPER}\n[inner_loops]\nattitude_kp = -1.0\n"),
        Path::new("loops.toml"),
    )
    .expect_err("kp < 0");
    let d = error.diagnostic().unwrap();
    assert_eq!(d.field, "inner_loops.attitude_kp");
    assert!(d.message.contains("> 0"), "{}", d.message);
}
