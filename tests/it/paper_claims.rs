//! The paper's claims, on `scenarios/paper.toml` (docs/model.md's experiment).

use std::path::Path;

use quadviz::scenario::Scenario;
use quadviz::session::run_headless;
use quadviz::sim::Simulation;
use quadviz::summary::{ChannelSummary, ControllerSummary, Summary};

fn paper() -> Scenario {
    Scenario::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml")))
        .expect("paper.toml is valid")
}

fn controller<'a>(metrics: &'a Summary, name: &str) -> &'a ControllerSummary {
    metrics
        .controllers
        .iter()
        .find(|c| c.name == name)
        .expect("controller in paper.toml")
}

fn pairs(metrics: &Summary) -> impl Iterator<Item = (&ChannelSummary, &ChannelSummary)> {
    controller(metrics, "SMC")
        .channels
        .values()
        .zip(controller(metrics, "SMC-BLF").channels.values())
}

#[test]
fn smc_leaves_the_constraint_on_every_channel_and_smc_blf_never_does() {
    let metrics = run_headless(&paper());
    for (smc, blf) in pairs(&metrics) {
        assert!(
            !smc.constraint_held,
            "SMC {}: max|y| = {} ≤ h_c = {:?}",
            smc.channel, smc.max_abs_output, smc.constraint
        );
        assert!(
            blf.constraint_held,
            "SMC-BLF {}: max|y| = {} > h_c = {:?}",
            blf.channel, blf.max_abs_output, blf.constraint
        );
        assert!(
            blf.max_abs_error < blf.barrier.expect("the paper's barrier is fixed"),
            "SMC-BLF {}: max|η1| = {} ≥ h_b",
            blf.channel,
            blf.max_abs_error
        );
    }
    for c in &metrics.controllers {
        assert!(c.fault.is_none(), "{} stopped: {:?}", c.name, c.fault);
        assert_eq!(c.clamped_steps, 0, "{}: rotors clamped", c.name);
    }
}

#[test]
fn both_controllers_settle_within_half_a_second_of_each_other() {
    let metrics = run_headless(&paper());
    for (smc, blf) in pairs(&metrics) {
        let (a, b) = (
            smc.settling_time.expect("SMC settles"),
            blf.settling_time.expect("SMC-BLF settles"),
        );
        assert!(
            (a - b).abs() <= 0.5,
            "{}: SMC settles at {a} s, SMC-BLF at {b} s",
            smc.channel
        );
        assert!(
            (1.0..3.0).contains(&a) && (1.0..3.0).contains(&b),
            "{}: ≈ 2 s, set by c1 = 2",
            smc.channel
        );
    }
}

#[test]
fn smc_blf_input_chatters_orders_of_magnitude_less() {
    let metrics = run_headless(&paper());
    for (smc, blf) in pairs(&metrics) {
        // Once the transient is over (t ≥ 5 s) the BLF inputs are smooth.
        let steady = smc.steady_chattering / blf.steady_chattering;
        assert!(steady >= 100.0, "{}: steady-state TV ratio {steady}", smc.channel);
        // Over the whole run the BLF law's κ|η1|/√(h_b² − η1²)·sgn σ term chatters while |η1| is
        // still large (its first second), so the ratio is smaller there.
        let whole = smc.chattering / blf.chattering;
        assert!(whole >= 20.0, "{}: whole-run TV ratio {whole}", smc.channel);
    }
}

#[test]
fn every_measured_reaching_time_is_within_its_bound() {
    let metrics = run_headless(&paper());
    for c in &metrics.controllers {
        for m in &c.channels {
            let reached = m
                .reaching_time
                .unwrap_or_else(|| panic!("{} {}: σ never reached 0", c.name, m.channel));
            assert!(
                reached <= m.reaching_bound,
                "{} {}: {reached} s > bound {} s",
                c.name,
                m.channel,
                m.reaching_bound
            );
        }
    }
}

#[test]
fn the_same_scenario_gives_bit_identical_frames() {
    let scenario = paper();
    let (mut a, mut b) = (Simulation::new(&scenario), Simulation::new(&scenario));
    loop {
        assert_eq!(a.frame(), b.frame(), "frames differ at step {}", a.frame().step);
        if a.is_done() {
            break;
        }
        a.advance();
        b.advance();
    }
    assert!(b.is_done());
}

#[test]
fn seeded_noise_is_reproducible_and_the_seed_matters() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml")).unwrap();
    let noisy = |seed: u64| {
        let text = text
            .replace("duration = 10.0", &format!("duration = 2.0\nseed = {seed}"))
            .replace(
                "disturbance = { amplitude = 1.0, omega = 1.0 }",
                "disturbance = { amplitude = 0.5, omega = 1.0, noise = 0.4 }",
            );
        run_headless(&Scenario::parse(&text, Path::new("noisy.toml")).unwrap())
    };
    let (first, again, other) = (noisy(7), noisy(7), noisy(8));
    assert_eq!(first, again);
    assert_ne!(first, other);
}
