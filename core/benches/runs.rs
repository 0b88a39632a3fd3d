//! `cargo bench -p quadviz-core --bench runs`: 1000 paper runs stepped alone (each a recording's
//! run, every frame filled in) and in SIMD lanes at each width this CPU has, on one thread and on
//! two, against the plain loop of the same math (benches/support/plain.rs: no framework, no
//! frames, no summary), all measured in this run, interleaved: medians of 3 timings of 1000 runs
//! of scenarios/paper.toml (2 controllers × 10 s at 1 kHz: 2 × 10⁷ controller-steps a timing).
//! Two threads take half the runs each, as a campaign's workers take groups of runs.
//!
//! It fails (exit 1) if 8 lanes (AVX-512) on one thread are below twice the plain loop, or below
//! 1.5× per 4 lanes against 1 lane: a SIMD operation left outside the lanes' compiled context (a
//! closure that was not inlined, say) is a call, and shows here.

use std::path::Path;
use std::time::Instant;

use quadviz_core::runs::{simulate_all_at, width};
use quadviz_core::scenario::Scenario;
use quadviz_core::simulate;

#[path = "../../benches/support/plain.rs"]
mod plain;

const RUNS: usize = 1000;
const TIMINGS: usize = 3;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Seconds to step `scenarios` in lanes `width` wide on `threads` threads (each a share).
fn lanes(scenarios: &[&Scenario], width: usize, threads: usize) -> f64 {
    let started = Instant::now();
    std::thread::scope(|scope| {
        for share in scenarios.chunks(scenarios.len().div_ceil(threads)) {
            scope.spawn(move || std::hint::black_box(simulate_all_at(share, width).expect("a width this CPU has")));
        }
    });
    started.elapsed().as_secs_f64()
}

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    let text = std::fs::read_to_string(&path).expect("paper.toml");
    let scenario = Scenario::parse(&text, &path).expect("paper.toml is valid");
    let scenarios: Vec<&Scenario> = vec![&scenario; RUNS];
    let controller_steps = (RUNS * scenario.controllers.len()) as f64 * (scenario.steps + 1) as f64;
    let mut widths = vec![1];
    widths.extend([4, 8].into_iter().filter(|w| *w <= width()));
    let (mut alone, mut plain) = (Vec::new(), Vec::new());
    let mut one = vec![Vec::new(); widths.len()];
    let mut two = vec![Vec::new(); widths.len()];
    for _ in 0..TIMINGS {
        let started = Instant::now();
        std::hint::black_box(scenarios.iter().map(|s| simulate(s)).collect::<Vec<_>>());
        alone.push(started.elapsed().as_secs_f64());
        let started = Instant::now();
        std::hint::black_box((0..RUNS).map(|_| plain::run_pair(scenario.steps as usize)).sum::<f64>());
        plain.push(started.elapsed().as_secs_f64());
        for (i, width) in widths.iter().enumerate() {
            one[i].push(lanes(&scenarios, *width, 1));
            two[i].push(lanes(&scenarios, *width, 2));
        }
    }
    let speed = |seconds: f64| controller_steps / seconds;
    let (alone, plain) = (speed(median(alone)), speed(median(plain)));
    println!("{RUNS} paper runs, M controller-steps per second (medians of {TIMINGS}):");
    println!("  plain loop, one thread (no frames, no summary): {:.2}", plain / 1e6);
    println!(
        "  each run alone, one thread:                     {:.2} ({:.2}× the plain loop)",
        alone / 1e6,
        alone / plain
    );
    let mut failures = Vec::new();
    let narrowest = speed(median(one[0].clone()));
    for (i, width) in widths.iter().enumerate() {
        let (single, double) = (median(one[i].clone()), median(two[i].clone()));
        let gain = speed(single) / narrowest;
        if *width > 1 && gain < 1.5 * (*width as f64 / 4.0) {
            failures.push(format!(
                "{width} lanes are {gain:.2}× 1 lane, below {:.1}×",
                1.5 * (*width as f64 / 4.0)
            ));
        }
        if *width == 8 && speed(single) < 2.0 * plain {
            failures.push(format!(
                "{width} lanes are {:.2}× the plain loop, below 2×",
                speed(single) / plain
            ));
        }
        println!(
            "  in lanes, {width} wide: one thread {:.2} ({:.2}× the plain loop, {:.2}× alone); two threads {:.2} ({:.0} % parallel efficiency)",
            speed(single) / 1e6,
            speed(single) / plain,
            speed(single) / alone,
            speed(double) / 1e6,
            100.0 * single / (2.0 * double)
        );
    }
    if !failures.is_empty() {
        eprintln!("the lanes are slow: {}", failures.join("; "));
        std::process::exit(1);
    }
}
