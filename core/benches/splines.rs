//! `cargo bench -p quadviz-core --bench splines [-- N …]`: the time to build (validate and
//! solve) the minimum-snap and minimum-jerk splines through N waypoints, N = 100, 400, 1000 and
//! 4000 unless given, medians of 5 builds each, interleaved; and to build the same minimum-snap
//! spline again, as a campaign's next run does (its thread's last solution is reused). The
//! waypoints wander over a few metres with segment times from 0.1 s to 50 s.

use std::hint::black_box;
use std::time::Instant;

use quadviz_core::trajectory::{Smoothness, Spline};

const TIMINGS: usize = 5;

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// `count` waypoints several metres apart and their times (the route of the minimiser's own test).
fn route(count: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
    let points = (0..count)
        .map(|k| {
            let k = k as f64;
            [
                5.0 * (0.7 * k).sin(),
                3.0 * (1.3 * k).cos(),
                1.0 + 0.5 * (0.37 * k).sin(),
            ]
        })
        .collect();
    let durations = [1.0, 0.1, 2.5, 50.0, 0.4, 1.7, 0.1, 8.0];
    let mut times = vec![0.0];
    for k in 1..count {
        times.push(times[k - 1] + durations[k % durations.len()]);
    }
    (points, times)
}

/// Seconds to build the spline once.
fn build(points: &[[f64; 3]], times: &[f64], smoothness: Smoothness) -> f64 {
    let started = Instant::now();
    black_box(Spline::new(black_box(points), black_box(times), smoothness).expect("valid waypoints"));
    started.elapsed().as_secs_f64()
}

fn main() {
    // `cargo bench` passes `--bench`; the numbers are the sizes.
    let mut sizes: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    if sizes.is_empty() {
        sizes = vec![100, 400, 1000, 4000];
    }
    for count in sizes {
        let (points, times) = route(count);
        let (mut snap, mut jerk, mut again) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..TIMINGS {
            jerk.push(build(&points, &times, Smoothness::Jerk));
            snap.push(build(&points, &times, Smoothness::Snap));
            again.push(build(&points, &times, Smoothness::Snap));
        }
        println!(
            "{count} waypoints: minimum snap {:.3} ms, minimum jerk {:.3} ms, the same snap again {:.3} ms (medians of {TIMINGS})",
            1e3 * median(snap),
            1e3 * median(jerk),
            1e3 * median(again)
        );
    }
}
