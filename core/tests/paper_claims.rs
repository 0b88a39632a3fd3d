//! The paper's claims, on `scenarios/paper.toml` (docs/model.md's experiment).

use std::path::Path;

use quadviz_core::scenario::Scenario;
use quadviz_core::sim::Simulation;
use quadviz_core::simulate;
use quadviz_core::summary::{ChannelSummary, ControllerSummary, Summary};

fn paper() -> Scenario {
    Scenario::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper.toml"
    )))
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
    let metrics = simulate(&paper());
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
    let metrics = simulate(&paper());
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

/// docs/scenarios.md, under the summary table: "once η1 has decayed the BLF inputs are 1000–1600×
/// smoother (steady TV/s)", and over the whole run "only ~25× less". The run is bit-identical, so
/// the ratios are fixed numbers: these ranges are its figures, with room only for its rounding.
#[test]
fn smc_blf_input_chatters_as_much_less_as_the_docs_say() {
    let metrics = simulate(&paper());
    for (smc, blf) in pairs(&metrics) {
        // Once the transient is over (t ≥ 5 s) the BLF inputs are smooth.
        let steady = smc.steady_chattering / blf.steady_chattering;
        assert!(
            (1000.0..=1650.0).contains(&steady),
            "{}: steady-state TV ratio {steady}, docs/scenarios.md says 1000–1600×",
            smc.channel
        );
        // Over the whole run the BLF law's κ|η1|/√(h_b² − η1²)·sgn σ term chatters while |η1| is
        // still large (its first second), so the ratio is smaller there.
        let whole = smc.chattering / blf.chattering;
        assert!(
            (24.0..=30.0).contains(&whole),
            "{}: whole-run TV ratio {whole}, docs/scenarios.md says ~25×",
            smc.channel
        );
    }
}

/// The initial errors of `paper.toml`, by hand from the file: (c1, κ, L_δ, h_b, η1(0), σ(0)) per
/// channel, with η1 = y − y_d, η2 = ẏ − ẏ_d and σ = c1 η1 + η2 (eq. 22, `Errors::new`).
/// roll: y_d = 0.1 cos t, y(0) = 0.25, ẏ(0) = 1.5, h_b = 0.35 − 0.1: η1 = 0.15, σ = 2·0.15 + 1.5.
/// pitch: y_d = −0.1 cos t, y(0) = −0.25, ẏ(0) = −1.5: the mirror image.
/// yaw: y_d = 0.2 cos 0.5t, y(0) = 0.30, ẏ(0) = 1.3, h_b = 0.40 − 0.2: η1 = 0.1, σ = 0.2 + 1.3.
/// altitude: z_d = 1 + 0.2 cos t, z(0) = 1.30, ż(0) = 1.5, h_b = 1.40 − 1.2: η1 = 0.1, σ = 1.7.
const PAPER_INITIAL: [(&str, f64, f64, f64, f64, f64, f64); 4] = [
    ("roll", 2.0, 5.0, 1.0, 0.25, 0.15, 1.8),
    ("pitch", 2.0, 5.0, 1.0, 0.25, -0.15, -1.8),
    ("yaw", 2.0, 4.0, 1.0, 0.20, 0.1, 1.5),
    ("altitude", 2.0, 4.0, 1.0, 0.20, 0.1, 1.7),
];

#[test]
fn reaching_times_are_within_the_theorems_bounds_computed_by_hand() {
    let scenario = paper();
    let metrics = simulate(&scenario);
    let [smc, blf] = [controller(&metrics, "SMC"), controller(&metrics, "SMC-BLF")];
    for (k, (name, c1, kappa, l_delta, h_b, eta1, sigma0)) in PAPER_INITIAL.into_iter().enumerate() {
        // The hand values are the file's: a change to paper.toml shows here first.
        let channel = quadviz_core::channel::Channel::ALL[k];
        let spec = &scenario.channels[channel];
        let gains = spec.gains;
        assert_eq!((gains.c1, gains.kappa, gains.l_delta), (c1, kappa, l_delta), "{name}");
        let r0 = spec
            .reference
            .signal()
            .expect("the paper's references are signals of time")
            .sample(0.0);
        assert!(
            (spec.initial.0 - r0.value - eta1).abs() < 1e-12
                && (c1 * eta1 + spec.initial.1 - r0.rate - sigma0).abs() < 1e-12,
            "{name}: η1(0), σ(0) from {:?} against {r0:?}",
            spec.initial
        );
        // Eq. 30 as MODEL.md states it: t_r ≤ √2 |σ(0)| / (κ − L_δ).
        let eq30 = std::f64::consts::SQRT_2 * sigma0.abs() / (kappa - l_delta);
        // Eq. 46: t_r ≤ (√2/κ) √(|σ(0)| + ½ ln(h_b² / (h_b² − η1(0)²))).
        let potential = 0.5 * (h_b * h_b / (h_b * h_b - eta1 * eta1)).ln();
        let eq46 = std::f64::consts::SQRT_2 / kappa * (sigma0.abs() + potential).sqrt();
        for (c, bound) in [(smc, eq30), (blf, eq46)] {
            let m = &c.channels[channel];
            let summarised = m.reaching_bound.expect("the sliding laws declare their bound");
            assert!(
                (summarised - bound).abs() < 1e-12,
                "{} {name}: the summary's bound {summarised} s, by hand {bound} s",
                c.name,
            );
            let reached = m
                .reaching_time
                .unwrap_or_else(|| panic!("{} {name}: σ never reached 0", c.name));
            assert!(
                reached <= bound,
                "{} {name}: reached at {reached} s > {bound} s",
                c.name
            );
        }
        // V = σ²/2 gives the tighter |σ(0)|/(κ − L_δ) for SMC; it holds too.
        let tight = sigma0.abs() / (kappa - l_delta);
        let reached = smc.channels[channel].reaching_time.unwrap();
        assert!(reached <= tight, "SMC {name}: reached at {reached} s > {tight} s");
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
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/paper.toml")).unwrap();
    let noisy = |seed: u64| {
        let text = text
            .replace("duration = 10.0", &format!("duration = 2.0\nseed = {seed}"))
            .replace(
                "disturbance = { amplitude = 1.0, omega = 1.0 }",
                "disturbance = { amplitude = 0.5, omega = 1.0, noise = 0.4 }",
            );
        simulate(&Scenario::parse(&text, Path::new("noisy.toml")).unwrap())
    };
    let (first, again, other) = (noisy(7), noisy(7), noisy(8));
    assert_eq!(first, again);
    assert_ne!(first, other);
}
