//! Runs stepped in SIMD lanes: each run's summary is the one it has alone, bit for bit, at every
//! lane width the CPU has, whatever its neighbours do (vehicles, gains, initial states and
//! disturbances of their own, every realism option, barrier faults, flips and divergence in
//! other lanes, a group short of its lanes, whole groups of exact vehicles), and so for every
//! law, the safety filter and the position loop: every shipped scenario, among the others.

use std::path::Path;

use quadviz_core::channel::Channel;
use quadviz_core::runs::{simulate_all_at, width};
use quadviz_core::scenario::Scenario;
use quadviz_core::simulate;

fn paper() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    std::fs::read_to_string(path)
        .expect("paper.toml")
        .replace("duration = 10.0", "duration = 2.0")
}

/// Paper runs of their own: `k` picks the vehicle, gains, initial state and disturbance; some
/// leave the barrier (SMC-BLF stops), flip or diverge; some draw disturbance noise; and some have
/// every realism option: rotors that lag, saturate and are noisy, sensors with noise, bias and
/// delay, a controller whose model is not the plant, a slower control rate, an ideal vehicle
/// beside a real one; references of other kinds than their neighbours' (a sine among cosines, a
/// funnel), a gust, and bounds that move.
fn run(k: u64) -> Scenario {
    let unit = |salt: u64| ((k.wrapping_mul(0x9e37_79b9).wrapping_add(salt * 7919)) % 1000) as f64 / 1000.0;
    let amplitude = match k % 9 {
        4 => 12.0,  // beyond κ and the barrier: SMC-BLF leaves it
        7 => 400.0, // flips or diverges
        _ => 0.5 + unit(1),
    };
    let noise = if k.is_multiple_of(3) { 0.3 } else { 0.0 };
    let mut text = paper()
        .replace("kappa = 5.0", &format!("kappa = {}", 4.0 + 2.0 * unit(2)))
        .replace(
            "initial = { value = 0.25, rate = 1.5 }",
            &format!(
                "initial = {{ value = {}, rate = {} }}",
                0.2 * unit(3),
                3.0 * unit(4) - 1.5
            ),
        )
        .replace(
            "disturbance = { amplitude = 1.0, omega = 1.0 }                   # δ = sin t, rad/s²",
            &format!(
                "disturbance = {{ amplitude = {amplitude}, omega = {}, noise = {noise} }}",
                0.5 + unit(5)
            ),
        );
    if k % 4 == 1 {
        text = text.replace(
            "constraint = 0.35                                                # h_b = 0.25",
            "constraint = 0.35\nsensor = { noise = 0.002, rate_noise = 0.02, bias = 0.001, delay = 0.004 }",
        );
    }
    if k % 5 == 2 {
        text = text.replace(
            "law = \"smc-blf\"",
            "law = \"smc-blf\"\nmodel = { mass = 0.7, iz = 0.012 }",
        );
    }
    if k % 6 == 1 {
        text = text.replace("law = \"smc\"\n", "law = \"smc\"\nideal = true\n");
    }
    let altitude = "reference = { kind = \"cosine\", offset = 1.0, amplitude = 0.2, omega = 1.0 }";
    if k % 8 == 5 {
        // A sine beside its neighbours' cosines.
        text = text.replace(
            altitude,
            "reference = { kind = \"sine\", offset = 1.0, amplitude = 0.2, omega = 1.3, phase = 1.5 }",
        );
    }
    if k % 8 == 3 {
        let yaw = "reference = { kind = \"cosine\", amplitude = 0.2, omega = 0.5 }";
        text = text.replace(
            yaw,
            "reference = { kind = \"funnel\", from = 0.2, to = 0.0, rate = 2.0 }",
        );
    }
    if k % 7 == 5 {
        // A constant push and a gust on the altitude, beside neighbours without.
        let altitude = "disturbance = { amplitude = 1.0, omega = 1.0 }                                # m/s²";
        let gust = "disturbance = { constant = 0.3, amplitude = 0.5, omega = 2.0, gust = { start = 0.4, duration = 0.3, magnitude = -0.8 } }";
        text = text.replace(altitude, gust);
    }
    if k % 10 == 7 {
        // A ceiling that comes down: the corridor moves.
        let bounds = "lower = { kind = \"funnel\", from = 0.5, to = 0.7, rate = 1.0 }\nupper = 1.5";
        text = text.replace("constraint = 1.40 ", &format!("{bounds}\n# "));
    }
    if k % 2 == 1 {
        text.push_str(&format!(
            "\n[motors]\ntime_constant = {}\nmax_speed = 400.0\nnoise = 2.0\n",
            0.02 * unit(8)
        ));
    }
    text.push_str(&format!(
        "\n[vehicle]\nmass = {}\nix = {}\n",
        0.5 + 0.3 * unit(6),
        6e-3 + 3e-3 * unit(7)
    ));
    // Top-level fields come before the tables.
    let rate = if k % 7 == 3 { "control_rate = 250.0\n" } else { "" };
    let text = format!("seed = {k}\n{rate}{text}");
    Scenario::parse(&text, Path::new("lanes.toml")).unwrap_or_else(|e| panic!("run {k}: {e}"))
}

/// `text` with its duration cut to 1.5 s.
fn shortened(text: &str) -> String {
    (text.lines())
        .map(|line| {
            if line.starts_with("duration = ") {
                "duration = 1.5".to_owned()
            } else {
                line.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn json(summary: &quadviz_core::summary::Summary) -> String {
    serde_json::to_string(summary).expect("a summary serialises")
}

#[test]
fn every_run_in_lanes_has_its_summary_alone_bit_for_bit_at_every_width() {
    let mut scenarios: Vec<Scenario> = (0..37).map(run).collect();
    // Then runs without [motors], so that whole groups fly exact vehicles (the model the plant,
    // ideal rotors: their rotors go over the lanes), some of them clamping rotors or faulting.
    scenarios.extend((40..72).step_by(2).map(run));
    // A law the lanes fly per lane between ones they fly in lanes, and one of other steps.
    let pid = paper().replace("law = \"smc\"", "law = \"pid\"");
    scenarios.insert(5, Scenario::parse(&pid, Path::new("pid.toml")).expect("valid"));
    let fine = paper().replace("dt = 0.001", "dt = 0.0005");
    scenarios.insert(9, Scenario::parse(&fine, Path::new("fine.toml")).expect("valid"));
    // Every shipped scenario, shortened: every law, the safety filter, the position loop.
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&shipped)
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    for path in files.iter().filter(|p| p.extension().is_some_and(|e| e == "toml")) {
        let text = std::fs::read_to_string(path).expect("readable");
        let short = shortened(&text);
        let scenario = Scenario::parse(&short, path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // Twice, so that a group has two of it.
        scenarios.push(scenario.clone());
        scenarios.push(scenario);
    }
    let alone: Vec<String> = scenarios.iter().map(|s| json(&simulate(s))).collect();
    let faults = alone.iter().filter(|s| s.contains("\"fault\":{")).count();
    assert!(
        faults >= 3 && faults < alone.len() / 2 + 5,
        "the runs include faults: {faults}"
    );
    assert!(
        alone.iter().any(|s| s.contains("rotor_saturation")),
        "runs with [motors]"
    );
    assert!(
        alone.iter().any(|s| s.contains("model_mismatch")),
        "runs with a model not the plant"
    );
    assert!(
        scenarios.iter().any(|s| s.control_every > 1),
        "runs at a slower control rate"
    );
    assert!(
        scenarios.iter().any(|s| !s.channels[Channel::Pitch].sensor.is_ideal()),
        "runs with sensors"
    );
    assert!(
        scenarios
            .iter()
            .any(|s| s.channels[Channel::Altitude].constraint.varies()),
        "runs whose bounds move"
    );
    let clamped = alone
        .iter()
        .filter(|s| s.contains("\"clamped_steps\":") && !s.contains("\"clamped_steps\":0,"))
        .count();
    assert!(clamped > 0, "runs whose rotors clamp");
    let refs: Vec<&Scenario> = scenarios.iter().collect();
    let mut widths = vec![];
    for lanes in [1, 4, 8] {
        let Some(summaries) = simulate_all_at(&refs, lanes) else {
            assert!(lanes > width(), "{lanes} lanes are there, but were not used");
            continue;
        };
        for (i, (lanes, alone)) in summaries.iter().map(json).zip(&alone).enumerate() {
            assert_eq!(&lanes, alone, "run {i} at {lanes} lanes");
        }
        widths.push(lanes);
    }
    assert_eq!(widths.last(), Some(&width()), "the widest lanes were compared");
    eprintln!("lane widths compared with runs alone: {widths:?} ({faults} runs with a fault)");
}
