//! The position loop's cost (docs/trajectories.md): figure-eight.toml flown with its `[position]`
//! loop, against the same vehicle, laws and disturbance tracking a fixed attitude and altitude
//! without one, interleaved; and the minimum-snap spline's own cost per sample.

use std::path::Path;
use std::time::Instant;

use quadviz::scenario::Scenario;
use quadviz::trajectory::{Smoothness, Spline};

use super::{median, sim_rate};

fn figure_eight_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/figure-eight.toml"))
        .expect("figure-eight.toml")
}

/// The lesson without `[position]`: roll, pitch and altitude hold constant references instead.
fn unpositioned(text: &str) -> String {
    let start = text.find("\n[position]").expect("the lesson has [position]");
    let end = text.find("\n[channels.roll]").expect("and channels");
    let mut plain = format!("{}{}", &text[..start], &text[end..]);
    for (channel, value) in [("roll", 0.0), ("pitch", 0.0), ("altitude", 1.0)] {
        let header = format!("\n[channels.{channel}]");
        let at = plain.find(&header).expect("the channel") + 1;
        let line_end = at + plain[at..].find('\n').expect("a line") + 1;
        plain.insert_str(
            line_end,
            &format!("reference = {{ kind = \"constant\", value = {value:.1} }}\n"),
        );
    }
    plain
}

pub fn cost() {
    let text = figure_eight_text();
    let positioned = Scenario::parse(&text, Path::new("figure-eight.toml")).expect("valid");
    let plain = Scenario::parse(&unpositioned(&text), Path::new("plain.toml")).expect("valid without [position]");
    let (mut with, mut without) = (Vec::new(), Vec::new());
    for _ in 0..9 {
        without.push(1e9 / sim_rate(&plain));
        with.push(1e9 / sim_rate(&positioned));
    }
    let (with, without) = (median(with), median(without));
    let points: Vec<[f64; 3]> = (0..9)
        .map(|k| [k as f64, (k % 3) as f64, 1.0 + 0.1 * k as f64])
        .collect();
    let times: Vec<f64> = (0..9).map(|k| 1.5 * k as f64).collect();
    let spline = Spline::new(&points, &times, Smoothness::Snap).expect("valid waypoints");
    let samples = 1_000_000;
    let started = Instant::now();
    for k in 0..samples {
        std::hint::black_box(spline.sample(std::hint::black_box(k as f64 * 1.2e-5)));
    }
    let sample_ns = started.elapsed().as_secs_f64() * 1e9 / samples as f64;
    println!(
        "1d. position loop, figure-eight.toml: median {with:.0} ns per controller-step against {without:.0} ns without [position] (+{:.0} ns, {:.2}×), interleaved over 9 runs each; a minimum-snap sample through 9 waypoints: {sample_ns:.0} ns",
        with - without,
        with / without
    );
}
