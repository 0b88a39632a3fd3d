//! `cargo bench -p quadviz-core --bench runs`: paper runs on one thread, stepped alone (as
//! campaigns stepped them before lanes) and in SIMD lanes at each width this CPU has, against the
//! plain loop of the same math (benches/support/plain.rs: no framework, no frames, no summary),
//! all measured in this run, interleaved: medians of 5 timings of 64 runs of scenarios/paper.toml
//! (2 controllers × 10 s at 1 kHz: 1.28 × 10⁶ controller-steps a timing).

use std::path::Path;
use std::time::Instant;

use quadviz_core::batch::{simulate_all_at, widest};
use quadviz_core::scenario::Scenario;
use quadviz_core::simulate;

#[path = "../../benches/support/plain.rs"]
mod plain;

const RUNS: usize = 64;
const TIMINGS: usize = 5;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    let text = std::fs::read_to_string(&path).expect("paper.toml");
    let scenario = Scenario::parse(&text, &path).expect("paper.toml is valid");
    let scenarios: Vec<&Scenario> = vec![&scenario; RUNS];
    let controller_steps = (RUNS * scenario.controllers.len()) as f64 * (scenario.steps + 1) as f64;
    let mut widths = vec![1];
    widths.extend([4, 8].into_iter().filter(|w| *w <= widest()));
    let mut alone = Vec::new();
    let mut plain = Vec::new();
    let mut lanes = vec![Vec::new(); widths.len()];
    for _ in 0..TIMINGS {
        let started = Instant::now();
        std::hint::black_box(scenarios.iter().map(|s| simulate(s)).collect::<Vec<_>>());
        alone.push(controller_steps / started.elapsed().as_secs_f64());
        let started = Instant::now();
        std::hint::black_box((0..RUNS).map(|_| plain::run_pair(scenario.steps as usize)).sum::<f64>());
        plain.push(controller_steps / started.elapsed().as_secs_f64());
        for (width, speeds) in widths.iter().zip(&mut lanes) {
            let started = Instant::now();
            let summaries = simulate_all_at(&scenarios, *width).expect("a width this CPU has");
            std::hint::black_box(summaries);
            speeds.push(controller_steps / started.elapsed().as_secs_f64());
        }
    }
    let (alone, plain) = (median(alone), median(plain));
    println!("{RUNS} paper runs on one thread, controller-steps per second (medians of {TIMINGS}):");
    println!("  plain loop (no frames, no summary): {:.2} M", plain / 1e6);
    println!(
        "  each run alone:                     {:.2} M ({:.2}× the plain loop)",
        alone / 1e6,
        alone / plain
    );
    for (width, speeds) in widths.iter().zip(lanes) {
        let speed = median(speeds);
        println!(
            "  in lanes, {width} wide:                  {:.2} M ({:.2}× the plain loop, {:.2}× alone)",
            speed / 1e6,
            speed / plain,
            speed / alone
        );
    }
}
