//! The CBF safety filter (docs/safety-filter.md): it holds the constraints a controller alone
//! would leave, meets every barrier condition it can at every sample, leaves a command that
//! already meets them untouched, and counts, bounds and survives the samples where no input can.

use std::path::Path;

use quadviz_core::channel::Channel;
use quadviz_core::plant::Attitude;
use quadviz_core::scenario::Scenario;
use quadviz_core::sim::{Frame, Simulation};
use quadviz_core::simulate;
use quadviz_core::summary::ControllerSummary;

const LESSON: &str = include_str!("../../scenarios/safety_filter.toml");
const PAPER: &str = include_str!("../../scenarios/paper.toml");
const FUNNEL_RATE: &str = include_str!("../../scenarios/funnel_rate.toml");

fn parse(text: &str) -> Scenario {
    Scenario::parse(text, Path::new("filter.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// `base` with its controllers replaced by `controllers` (TOML).
fn with_controllers(base: &str, controllers: &str) -> String {
    let cut = base.find("[[controllers]]").expect("the base has controllers");
    format!("{}{controllers}", &base[..cut])
}

fn held_everywhere(c: &ControllerSummary) -> bool {
    c.channels.values().all(|m| m.constraint_held) && c.fault.is_none()
}

/// Every frame of a run, handed to `each`.
fn for_each_frame(scenario: &Scenario, mut each: impl FnMut(&Frame)) {
    let mut simulation = Simulation::new(scenario);
    loop {
        each(simulation.frame());
        if simulation.is_done() {
            break;
        }
        simulation.advance();
    }
}

#[test]
fn a_pid_with_the_cbf_filter_holds_the_papers_constraints_on_every_channel() {
    let summary = simulate(&parse(LESSON));
    let [pid, filtered, smc, smc_filtered] = &summary.controllers[..] else {
        panic!("four controllers: {:?}", summary.controllers.len());
    };
    for (alone, with_filter) in [(pid, filtered), (smc, smc_filtered)] {
        assert!(
            alone.channels.values().all(|m| !m.constraint_held),
            "{} alone leaves every bound",
            alone.name
        );
        assert!(held_everywhere(with_filter), "{} holds every bound", with_filter.name);
        let filter = with_filter.safety_filter.as_ref().expect("a filter's summary");
        assert_eq!(filter.samples, 10_001);
        assert!(filter.changed > 0 && filter.changed < filter.samples / 10, "{filter:?}");
        assert_eq!(filter.infeasible, 0, "{filter:?}");
        assert!(
            filter.mean_change.values().all(|m| m.is_finite() && *m > 0.0),
            "{filter:?}"
        );
    }
    assert!(pid.safety_filter.is_none());
}

#[test]
fn every_law_of_a_scenario_file_holds_the_paper_with_the_filter() {
    for law in ["smc", "smc-blf", "smc-sat", "super-twisting", "pid", "smc-blf-rate"] {
        let controllers =
            format!("[[controllers]]\nname = \"filtered\"\nlaw = \"{law}\"\nsafety_filter = {{ kind = \"cbf\" }}\n");
        let summary = simulate(&parse(&with_controllers(PAPER, &controllers)));
        let c = &summary.controllers[0];
        assert!(held_everywhere(c), "{law}: {c:?}");
        assert_eq!(c.safety_filter.as_ref().map(|f| f.infeasible), Some(0), "{law}");
    }
}

#[test]
fn moving_bounds_enter_through_their_derivatives() {
    // funnel_rate.toml's funnels close four times faster than smc-blf accepts; a PID filtered
    // by the CBF holds them too.
    let controllers = "[[controllers]]\nname = \"PID+CBF\"\nlaw = \"pid\"\nsafety_filter = { kind = \"cbf\" }\n";
    let summary = simulate(&parse(&with_controllers(FUNNEL_RATE, controllers)));
    let c = &summary.controllers[0];
    assert!(held_everywhere(c), "{c:?}");
    assert!(c.safety_filter.as_ref().is_some_and(|f| f.infeasible == 0));
}

#[test]
fn a_command_that_meets_every_condition_flies_unchanged_bit_for_bit() {
    // The default PID stays well inside the paper's bounds: the filter never acts, and the run
    // is the unfiltered one exactly.
    let plain = "[[controllers]]\nname = \"PID\"\nlaw = \"pid\"\n";
    let filtered = format!("{plain}safety_filter = {{ kind = \"cbf\" }}\n");
    let a = simulate(&parse(&with_controllers(PAPER, plain)));
    let mut b = simulate(&parse(&with_controllers(PAPER, &filtered)));
    let filter = b.controllers[0].safety_filter.take().expect("a filter's summary");
    assert_eq!((filter.changed, filter.infeasible), (0, 0));
    assert_eq!(a, b);
}

/// The filter's conditions at one frame, recomputed here from the frame's own data: per channel
/// a = g u and the bounds on it that the high-order CBF asks for the worst |δ| ≤ L_δ. `omega_r`
/// is Ωr of the rotor speeds the previous sample commanded, as the controller saw it.
fn conditions(scenario: &Scenario, frame: &Frame, i: usize, omega_r: f64) -> [(f64, f64, f64); 4] {
    let v = &frame.controllers[i];
    let cbf = scenario.controllers[i].safety_filter.expect("filtered");
    let coefficients = scenario.controllers[i].model.coefficients();
    let mut seen = v.state;
    for (channel, [value, rate]) in v.measured.iter() {
        seen.set_output(channel, *value, *rate);
    }
    let attitude = Attitude::of(&seen);
    let (a1, a2) = (cbf.alpha1, cbf.alpha2);
    Channel::ALL.map(|c| {
        let (y, rate, k) = (seen.output(c), seen.rate(c), &frame.corridors[c]);
        let f = coefficients.drift(c, &seen, omega_r);
        let g = coefficients.input_gain(c, &attitude);
        let l = cbf.l_delta[c];
        let upper = k.acceleration.upper - f - l + (a1 + a2) * (k.rate.upper - rate) + a1 * a2 * (k.upper - y);
        let lower = k.acceleration.lower - f + l - (a1 + a2) * (rate - k.rate.lower) - a1 * a2 * (y - k.lower);
        (g * v.command.channel(c), lower, upper)
    })
}

#[test]
fn where_the_filter_acts_its_command_meets_every_barrier_condition() {
    let scenario = parse(LESSON);
    let filtered = 1; // PID+CBF
    let mut acted = 0;
    let mut omega_r = 0.0;
    for_each_frame(&scenario, |frame| {
        let v = &frame.controllers[filtered];
        let previous_omega_r = omega_r;
        let [w1, w2, w3, w4] = v.rotor_speeds;
        omega_r = -w1 + w2 - w3 + w4;
        let Some(filtering) = v.filter.filter(|_| v.active) else {
            return;
        };
        if filtering.nominal == v.command {
            return;
        }
        acted += 1;
        let checked = conditions(&scenario, frame, filtered, previous_omega_r);
        for (c, (a, lower, upper)) in Channel::ALL.into_iter().zip(checked) {
            // The interior-point solver meets each condition to within its tolerance.
            let slack = 1e-6 * (1.0 + a.abs());
            assert!(
                a <= upper + slack && a >= lower - slack,
                "t = {}: {} a = {a} outside [{lower}, {upper}]",
                frame.time,
                c.name()
            );
        }
    });
    assert!(acted > 10, "the filter acted at {acted} samples");
}

#[test]
fn infeasible_samples_are_counted_and_fly_the_least_violation_within_the_rotors_limits() {
    // Rotors that top out at 240 rad/s (hover is 225.7): too little thrust to brake the paper's
    // altitude against L_δ = 1, so some samples have no input that meets every condition.
    let cut = PAPER.find("[[controllers]]").unwrap();
    let text = format!(
        "{}[motors]\nmax_speed = 240.0\n\n[[controllers]]\nname = \"SMC+CBF\"\nlaw = \"smc\"\nsafety_filter = {{ kind = \"cbf\" }}\n",
        &PAPER[..cut]
    );
    let scenario = parse(&text);
    let mut infeasible = 0;
    let mut last_total = 0;
    for_each_frame(&scenario, |frame| {
        let v = &frame.controllers[0];
        let filtering = v.filter.expect("filtered");
        infeasible += u64::from(filtering.infeasible);
        last_total = filtering.totals.infeasible;
        assert!(v.command.is_finite() && filtering.barrier_functions.values().flatten().all(|h| h.is_finite()));
        assert!(
            v.rotor_speeds.iter().all(|w| *w <= 240.0 + 1e-6),
            "t = {}: {:?}",
            frame.time,
            v.rotor_speeds
        );
        assert_eq!(v.clamped, 0, "the filter's command needs no rotor clamped at Ω = 0");
    });
    assert!(infeasible > 0, "the tight rotors made some samples infeasible");
    assert_eq!(last_total, infeasible, "the running count is every infeasible sample");
    let summary = simulate(&scenario);
    assert_eq!(
        summary.controllers[0].safety_filter.as_ref().map(|f| f.infeasible),
        Some(infeasible)
    );
}

/// The error for the paper with one filtered PID whose `safety_filter` table is `filter`.
fn filter_error(filter: &str) -> (String, String, usize) {
    let controllers = format!("[[controllers]]\nname = \"PID\"\nlaw = \"pid\"\nsafety_filter = {filter}\n");
    let text = with_controllers(PAPER, &controllers);
    let error = Scenario::parse(&text, Path::new("filter.toml")).unwrap_err();
    let d = error.diagnostic().unwrap_or_else(|| panic!("a located error: {error}"));
    (d.field.clone(), d.message.clone(), d.line)
}

#[test]
fn an_alpha1_too_small_for_the_initial_state_is_a_located_error_naming_the_least_that_works() {
    // Roll starts 0.1 rad below its bound, closing at 1.5 rad/s: ψ1(0) ≥ 0 needs α1 ≥ 15.
    let (field, message, line) = filter_error("{ kind = \"cbf\", alpha1 = 10.0 }");
    assert_eq!(field, "controllers[0].safety_filter.alpha1");
    assert!(
        message.contains("roll starts h = 0.1 rad from its upper bound"),
        "{message}"
    );
    assert!(line > 30, "the controller's line, got {line}");
    // The suggestion is the 15 that docs/safety-filter.md gives, though 0.35 − 0.25 rounds
    // below 0.1 in floating point; and it is accepted.
    let suggested: f64 = message.rsplit("use alpha1 ≥ ").next().unwrap().parse().unwrap();
    assert_eq!(suggested, 15.0, "{message}");
    let accepted = format!(
        "[[controllers]]\nname = \"PID\"\nlaw = \"pid\"\nsafety_filter = {{ kind = \"cbf\", alpha1 = {suggested:?} }}\n"
    );
    Scenario::parse(&with_controllers(PAPER, &accepted), Path::new("filter.toml")).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_filter_parameter_out_of_range_or_unknown_is_a_located_error() {
    let (field, message, _) = filter_error("{ kind = \"cbf\", alpha2 = 0.0 }");
    assert_eq!(field, "controllers[0].safety_filter.alpha2");
    assert!(message.contains("alpha2 (1/s) must be > 0, got 0"), "{message}");
    let (field, message, _) = filter_error("{ kind = \"mpc\" }");
    assert!(field.starts_with("controllers[0].safety_filter"), "{field}");
    assert!(message.contains("cbf"), "names the valid kind: {message}");
    let (field, message, _) = filter_error("{ kind = \"cbf\", alpha = 3.0 }");
    assert!(field.starts_with("controllers[0].safety_filter"), "{field}");
    assert!(message.contains("alpha1"), "names the valid fields: {message}");
}

#[test]
fn for_a_barrier_law_the_filter_keeps_the_error_inside_the_barrier_not_only_the_bounds() {
    // The paper's roll constraint with a fixed barrier h_b = 0.2, narrower than h_c − sup|y_d|
    // = 0.25: SMC-BLF's filter keeps y within y_d ± h_b, the PID's within ±h_c. Roll starts
    // 0.05 rad inside the barrier, closing at 1.5 rad/s: ψ1(0) ≥ 0 needs α1 ≥ 30 there.
    let text = PAPER.replacen(
        "constraint = 0.35                                                # h_c, rad; h_b = 0.35 − 0.1 = 0.25",
        "constraint = 0.35\nbarrier = 0.2",
        1,
    );
    assert_ne!(text, PAPER, "the roll constraint line is found");
    let controllers = "[[controllers]]\nname = \"BLF\"\nlaw = \"smc-blf\"\nsafety_filter = { kind = \"cbf\", alpha1 = 40.0 }\n\
                       [[controllers]]\nname = \"PID\"\nlaw = \"pid\"\nsafety_filter = { kind = \"cbf\" }\n";
    let scenario = parse(&with_controllers(&text, controllers));
    let mut checked = 0;
    for_each_frame(&scenario, |frame| {
        let y_d = frame.references[Channel::Roll].value;
        for (i, (lower, upper)) in [(y_d - 0.2, y_d + 0.2), (-0.35, 0.35)].into_iter().enumerate() {
            let v = &frame.controllers[i];
            let Some(filtering) = v.filter.filter(|_| v.active) else {
                continue;
            };
            let y = v.measured[Channel::Roll][0];
            let [h_lo, h_hi] = filtering.barrier_functions[Channel::Roll];
            assert!(
                (h_lo - (y - lower)).abs() < 1e-12 && (h_hi - (upper - y)).abs() < 1e-12,
                "{}",
                frame.time
            );
            checked += 1;
        }
    });
    assert_eq!(checked, 2 * 10_001);
    let summary = simulate(&scenario);
    assert!(summary.controllers.iter().all(held_everywhere), "{summary:?}");
}

#[test]
fn an_alpha_beyond_what_the_control_period_allows_is_a_located_error() {
    // α·T = 3 at 1 kHz: the filter, acting once a sample, held nothing.
    for (filter, field) in [
        (
            "{ kind = \"cbf\", alpha1 = 3000.0 }",
            "controllers[0].safety_filter.alpha1",
        ),
        (
            "{ kind = \"cbf\", alpha2 = 1e6 }",
            "controllers[0].safety_filter.alpha2",
        ),
    ] {
        let (got, message, _) = filter_error(filter);
        assert_eq!(got, field, "{message}");
        assert!(message.contains("α·T") && message.contains("≤ 1000 1/s"), "{message}");
    }
    // α·T = 1 is the edge the discrete condition allows.
    let accepted = "[[controllers]]\nname = \"PID\"\nlaw = \"pid\"\nsafety_filter = { kind = \"cbf\", alpha1 = 20.0, alpha2 = 1000.0 }\n";
    Scenario::parse(&with_controllers(PAPER, accepted), Path::new("filter.toml")).unwrap_or_else(|e| panic!("{e}"));
}
