//! Position references (`core/src/trajectory/`): the analytic derivatives, the splines' constraints and
//! minimality, the bounds, and the errors.

use quadviz_core::reference::ReferenceSample;
use quadviz_core::trajectory::{Smoothness, Spline, Trajectory};
use std::f64::consts::PI;

const SMOOTHNESSES: [Smoothness; 2] = [Smoothness::Jerk, Smoothness::Snap];

/// Four waypoints (NED: z = 1 m is a metre below the origin) at unequal segment times.
const POINTS: [[f64; 3]; 4] = [[0.0, 0.0, 1.0], [2.0, 1.0, 1.5], [3.0, -1.0, 2.0], [1.0, 0.0, 1.0]];
const TIMES: [f64; 4] = [0.0, 1.5, 4.0, 5.0];

fn spline(smoothness: Smoothness) -> Spline {
    Spline::new(&POINTS, &TIMES, smoothness).expect("valid waypoints")
}

/// Every kind, with centres off the origin so that the offsets are exercised.
fn trajectories() -> Vec<Trajectory> {
    vec![
        Trajectory::Constant {
            position: [0.5, -1.0, 2.0],
        },
        Trajectory::Waypoints(spline(Smoothness::Jerk)),
        Trajectory::Waypoints(spline(Smoothness::Snap)),
        Trajectory::Circle {
            center: [1.0, -2.0, 1.5],
            radius: 2.0,
            period: 5.0,
        },
        Trajectory::Lemniscate {
            center: [-1.0, 0.5, 3.0],
            amplitude: 3.0,
            period: 8.0,
        },
    ]
}

/// The times to check a path at: a grid across the run and beyond, and either side of every
/// waypoint time, just inside the segments.
fn check_times() -> Vec<f64> {
    let mut times: Vec<f64> = (0..=800).map(|k| -1.0 + k as f64 * 0.01).collect();
    for t in TIMES {
        times.extend([t - 1e-4, t - 2e-5, t, t + 2e-5, t + 1e-4]);
    }
    times
}

#[test]
fn derivatives_match_finite_differences_for_every_kind() {
    let h = 1e-5;
    for path in trajectories() {
        for t in check_times() {
            let (before, now, after) = (path.sample(t - h), path.sample(t), path.sample(t + h));
            for axis in 0..3 {
                let rate = (after[axis].value - before[axis].value) / (2.0 * h);
                let acceleration = (after[axis].rate - before[axis].rate) / (2.0 * h);
                assert!(
                    (rate - now[axis].rate).abs() < 1e-6,
                    "{path:?}, axis {axis}, t = {t}: rate {} but the difference gives {rate}",
                    now[axis].rate
                );
                assert!(
                    (acceleration - now[axis].acceleration).abs() < 1e-4,
                    "{path:?}, axis {axis}, t = {t}: acceleration {} but the difference gives {acceleration}",
                    now[axis].acceleration
                );
            }
        }
    }
}

#[test]
fn splines_pass_every_waypoint_at_its_time_rest_at_both_ends_and_hold_outside() {
    for smoothness in SMOOTHNESSES {
        let spline = spline(smoothness);
        assert_eq!(spline.smoothness(), smoothness);
        assert_eq!(spline.points(), &POINTS);
        assert_eq!(spline.times(), &TIMES);
        for (point, t) in POINTS.iter().zip(TIMES) {
            // At the time, and from either side (the left limit is the previous piece's end).
            for at in [t - 1e-12, t, t + 1e-12] {
                let sample = spline.sample(at);
                for axis in 0..3 {
                    assert!(
                        (sample[axis].value - point[axis]).abs() < 1e-9,
                        "{smoothness:?}: p({at})[{axis}] = {} but the waypoint is {}",
                        sample[axis].value,
                        point[axis]
                    );
                }
            }
        }
        // At rest at both ends, from inside too: rate and acceleration are continuous there.
        let (first, last) = (TIMES[0], TIMES[3]);
        for t in [first, first + 1e-7, last - 1e-7, last] {
            for s in spline.sample(t) {
                assert!(
                    s.rate.abs() < 1e-9 && s.acceleration.abs() < 1e-5,
                    "{smoothness:?} at t = {t}: {s:?}"
                );
            }
        }
        // Outside, it holds its end points exactly at rest.
        for (t, point) in [
            (-3.0, POINTS[0]),
            (first - 1e-9, POINTS[0]),
            (last + 1e-9, POINTS[3]),
            (100.0, POINTS[3]),
        ] {
            let sample = spline.sample(t);
            let expected = point.map(|value| ReferenceSample {
                value,
                ..Default::default()
            });
            assert_eq!(sample, expected, "{smoothness:?} at t = {t}");
            assert_eq!(Trajectory::Waypoints(spline.clone()).sample(t), expected);
        }
    }
}

#[test]
fn splines_are_continuous_through_the_interior_waypoints_up_to_the_jerk() {
    let (epsilon, delta) = (1e-9, 1e-5);
    for smoothness in SMOOTHNESSES {
        let spline = spline(smoothness);
        for &t in &TIMES[1..3] {
            let (left, right) = (spline.sample(t - epsilon), spline.sample(t + epsilon));
            // The jerk from either side, by one-sided differences of the acceleration.
            let (left_far, right_far) = (spline.sample(t - epsilon - delta), spline.sample(t + epsilon + delta));
            for axis in 0..3 {
                let (l, r) = (left[axis], right[axis]);
                // Over 2ε = 2 ns, each moves by its derivative times 2 ns: well under these.
                assert!(
                    (l.value - r.value).abs() < 1e-7,
                    "{smoothness:?} at {t}: value {l:?} vs {r:?}"
                );
                assert!(
                    (l.rate - r.rate).abs() < 1e-6,
                    "{smoothness:?} at {t}: rate {l:?} vs {r:?}"
                );
                assert!(
                    (l.acceleration - r.acceleration).abs() < 1e-5,
                    "{smoothness:?} at {t}: acceleration {l:?} vs {r:?}"
                );
                let jerk_left = (l.acceleration - left_far[axis].acceleration) / delta;
                let jerk_right = (right_far[axis].acceleration - r.acceleration) / delta;
                assert!(
                    (jerk_left - jerk_right).abs() < 1e-3 * (1.0 + jerk_left.abs()),
                    "{smoothness:?} at {t}, axis {axis}: jerk {jerk_left} before, {jerk_right} after"
                );
            }
        }
    }
}

/// ∫ |dʳp/dtʳ|² dt over [t0, t1] (summed over the axes), by the midpoint rule over 4000 cells,
/// the r-th derivative from central differences of the acceleration. The difference's step is
/// below half a cell, so no difference straddles t0 or t1 (where dʳp jumps).
fn cost(acceleration: impl Fn(f64) -> [f64; 3], t0: f64, t1: f64, r: usize) -> f64 {
    let cells = 4000;
    let width = (t1 - t0) / cells as f64;
    let h = 1e-4_f64.min(0.25 * width);
    (0..cells)
        .map(|k| {
            let t = t0 + (k as f64 + 0.5) * width;
            let (before, now, after) = (acceleration(t - h), acceleration(t), acceleration(t + h));
            (0..3)
                .map(|axis| {
                    let derivative = match r {
                        3 => (after[axis] - before[axis]) / (2.0 * h),
                        4 => (after[axis] - 2.0 * now[axis] + before[axis]) / (h * h),
                        _ => unreachable!("r is 3 or 4"),
                    };
                    derivative * derivative
                })
                .sum::<f64>()
                * width
        })
        .sum()
}

fn accelerations(path: &Spline) -> impl Fn(f64) -> [f64; 3] + '_ {
    |t| path.sample(t).map(|s| s.acceleration)
}

/// The k-th derivative at t of Σ c_j tʲ.
fn polynomial_derivative(coefficients: &[f64], k: usize, t: f64) -> f64 {
    coefficients
        .iter()
        .enumerate()
        .skip(k)
        .map(|(j, c)| c * (j - k + 1..=j).map(|m| m as f64).product::<f64>() * t.powi((j - k) as i32))
        .sum()
}

/// φ(t) = Πᵢ (t − tᵢ) · ((t − t₀)(tₙ − t))^(r−1), as coefficients: zero at every waypoint, and
/// with derivatives 1..r − 1 zero at both ends, so s + εφ is admissible for every ε.
fn admissible_bump(r: usize) -> Vec<f64> {
    let multiply = |a: &[f64], b: &[f64]| {
        let mut product = vec![0.0; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                product[i + j] += x * y;
            }
        }
        product
    };
    let (first, last) = (TIMES[0], TIMES[3]);
    let mut bump = vec![1.0];
    for t in TIMES {
        bump = multiply(&bump, &[-t, 1.0]);
    }
    for _ in 1..r {
        bump = multiply(&bump, &[-first, 1.0]);
        bump = multiply(&bump, &[last, -1.0]);
    }
    bump
}

#[test]
fn minimum_jerk_and_snap_splines_cost_less_than_stopping_at_every_waypoint_or_a_perturbed_spline() {
    for smoothness in SMOOTHNESSES {
        let r = smoothness.order();
        let spline = spline(smoothness);
        let (first, last) = (TIMES[0], TIMES[3]);
        let optimal = cost(accelerations(&spline), first, last, r);

        // (a) Rest to rest on every segment: the same order's spline through each pair alone.
        let stopping: f64 = (0..3)
            .map(|i| {
                let piece = Spline::new(&POINTS[i..i + 2], &TIMES[i..i + 2], smoothness).expect("valid");
                cost(accelerations(&piece), TIMES[i], TIMES[i + 1], r)
            })
            .sum();
        assert!(
            optimal < 0.9 * stopping,
            "{smoothness:?}: the spline costs {optimal}, stopping at every waypoint {stopping}"
        );

        // (b) Perturbed along x by ±εφ, φ admissible: both cost more, and by the same amount
        // (the first variation vanishes: the cost is ε²∫(dʳφ)² either way).
        let bump = admissible_bump(r);
        let peak = (0..=1000)
            .map(|k| polynomial_derivative(&bump, 0, first + (last - first) * k as f64 / 1000.0).abs())
            .fold(0.0, f64::max);
        let mut perturbed = [0.0; 2];
        for (signed, sign) in perturbed.iter_mut().zip([1.0, -1.0]) {
            let epsilon = sign * 0.3 / peak; // 30 cm at most
            *signed = cost(
                |t| {
                    let mut a = accelerations(&spline)(t);
                    a[0] += epsilon * polynomial_derivative(&bump, 2, t);
                    a
                },
                first,
                last,
                r,
            );
        }
        let [plus, minus] = perturbed;
        let increase = 0.5 * (plus + minus) - optimal;
        assert!(
            plus > optimal && minus > optimal && increase > 1e-4 * optimal,
            "{smoothness:?}: the spline costs {optimal}, perturbed {plus} and {minus}"
        );
        assert!(
            (plus - minus).abs() < 1e-3 * increase,
            "{smoothness:?}: the first variation should vanish, but ±ε cost {plus} and {minus} (optimal {optimal})"
        );
    }
}

#[test]
fn sup_abs_bounds_every_sample_and_is_tight_for_a_spline_that_overshoots() {
    // Through the repeated z = 2 the spline overshoots: sup |z| is above every waypoint's.
    let points = [[0.0, 0.0, 1.0], [1.0, 2.0, 2.0], [2.0, 3.0, 2.0], [3.0, 0.0, 1.0]];
    let mut all = trajectories();
    for smoothness in SMOOTHNESSES {
        let overshooting = Spline::new(&points, &TIMES, smoothness).expect("valid");
        let samples: Vec<[f64; 3]> = (0..=200_000)
            .map(|k| overshooting.sample(-1.0 + 7.0 * k as f64 / 200_000.0).map(|s| s.value))
            .collect();
        let highest_z = samples.iter().map(|p| p[2].abs()).fold(0.0, f64::max);
        assert!(
            highest_z > 2.001,
            "{smoothness:?}: expected an overshoot above z = 2, got {highest_z}"
        );
        for axis in 0..3 {
            let dense = samples.iter().map(|p| p[axis].abs()).fold(0.0, f64::max);
            let sup = overshooting.sup_abs(axis);
            assert!(
                dense <= sup && sup - dense < 1e-6,
                "{smoothness:?}, axis {axis}: sup_abs {sup}, densely sampled maximum {dense}"
            );
        }
        all.push(Trajectory::Waypoints(overshooting));
    }
    for path in all {
        let samples: Vec<[ReferenceSample; 3]> = (0..=20_000).map(|k| path.sample(-1.0 + k as f64 * 5e-4)).collect();
        for axis in 0..3 {
            let sup = path.sup_abs(axis);
            let dense = samples.iter().map(|s| s[axis].value.abs()).fold(0.0, f64::max);
            assert!(
                dense <= sup + 1e-12,
                "{path:?}, axis {axis}: |p| reaches {dense} > sup_abs {sup}"
            );
            assert!(
                sup - dense < 1e-6,
                "{path:?}, axis {axis}: sup_abs {sup} is loose ({dense})"
            );
        }
        let fastest = samples
            .iter()
            .map(|s| s.iter().map(|a| a.rate * a.rate).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        let max_speed = path.max_speed();
        assert!(
            fastest <= max_speed + 1e-12 && max_speed - fastest < 1e-6,
            "{path:?}: max_speed {max_speed}, densely sampled {fastest}"
        );
    }
}

#[test]
fn a_circle_keeps_its_radius_altitude_and_speed() {
    let (center, radius, period) = ([1.0, -2.0, 1.5], 2.0, 5.0);
    let circle = Trajectory::Circle { center, radius, period };
    let speed = 2.0 * PI * radius / period;
    assert!((circle.max_speed() - speed).abs() < 1e-12);
    for k in 0..=1000 {
        let [x, y, z] = circle.sample(k as f64 * 0.013);
        assert!(((x.value - center[0]).hypot(y.value - center[1]) - radius).abs() < 1e-12);
        assert!((x.rate.hypot(y.rate) - speed).abs() < 1e-12);
        // Centripetal: |a| = v²/r, pointing at the centre.
        assert!((x.acceleration.hypot(y.acceleration) - speed * speed / radius).abs() < 1e-12);
        assert_eq!((z.value, z.rate, z.acceleration), (center[2], 0.0, 0.0));
    }
}

#[test]
fn a_lemniscate_crosses_its_centre_twice_a_period_within_its_spans_fastest_there() {
    let (center, amplitude, period) = ([-1.0, 0.5, 3.0], 3.0, 8.0);
    let eight = Trajectory::Lemniscate {
        center,
        amplitude,
        period,
    };
    let omega = 2.0 * PI / period;
    for t in [0.0, period / 2.0, period] {
        let [x, y, z] = eight.sample(t);
        assert!(
            (x.value - center[0]).abs() < 1e-12 && (y.value - center[1]).abs() < 1e-12,
            "at t = {t}"
        );
        assert!((x.rate.hypot(y.rate) - 2.0_f64.sqrt() * amplitude * omega).abs() < 1e-12);
        assert_eq!(z.value, center[2]);
    }
    let samples: Vec<[f64; 3]> = eight.polyline(period, 100_001);
    assert_eq!(samples.len(), 100_001);
    let span = |axis: usize| {
        let values = samples.iter().map(|p| p[axis] - center[axis]);
        (
            values.clone().fold(f64::INFINITY, f64::min),
            values.fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let ((x_lo, x_hi), (y_lo, y_hi), (z_lo, z_hi)) = (span(0), span(1), span(2));
    assert!(
        (x_lo + amplitude).abs() < 1e-6 && (x_hi - amplitude).abs() < 1e-6,
        "x in [{x_lo}, {x_hi}]"
    );
    assert!(
        (y_lo + amplitude / 2.0).abs() < 1e-6 && (y_hi - amplitude / 2.0).abs() < 1e-6,
        "y in [{y_lo}, {y_hi}]"
    );
    assert_eq!((z_lo, z_hi), (0.0, 0.0));
    assert!((eight.max_speed() - 2.0_f64.sqrt() * amplitude * omega).abs() < 1e-12);
}

#[test]
fn polyline_spaces_its_points_evenly_in_time() {
    let path = Trajectory::Waypoints(spline(Smoothness::Snap));
    let line = path.polyline(5.0, 11);
    assert_eq!(line.len(), 11);
    for (k, point) in line.iter().enumerate() {
        assert_eq!(*point, path.sample(k as f64 * 0.5).map(|s| s.value));
    }
    assert_eq!(path.polyline(5.0, 1), vec![POINTS[0]]);
    assert!(path.polyline(5.0, 0).is_empty());
}

/// Waypoints, times, and what the error must say.
type Invalid<'a> = (&'a [[f64; 3]], &'a [f64], &'a str);

#[test]
fn spline_new_rejects_each_invalid_input_naming_the_problem() {
    let p = [[0.0; 3], [1.0, 0.0, 1.0], [2.0, 1.0, 1.0]];
    let cases: [Invalid; 8] = [
        (&p[..1], &[0.0], "at least 2 waypoints"),
        (&[], &[], "at least 2 waypoints"),
        (&p, &[0.0, 1.0], "3 waypoints but 2 times"),
        (&[[0.0; 3], [f64::NAN, 0.0, 0.0]], &[0.0, 1.0], "waypoint 1"),
        (
            &[[0.0; 3], [0.0, f64::INFINITY, 0.0]],
            &[0.0, 1.0],
            "finite number of metres",
        ),
        (&p, &[0.0, 1.0, f64::INFINITY], "time 2 is inf"),
        (&p, &[-0.5, 1.0, 2.0], "must be ≥ 0"),
        (
            &p,
            &[0.0, 1.0, 1.0],
            "strictly increasing, but time 2 (1 s) is not after time 1 (1 s)",
        ),
    ];
    for (points, times, expected) in cases {
        for smoothness in SMOOTHNESSES {
            match Spline::new(points, times, smoothness) {
                Ok(spline) => panic!("{points:?} at {times:?} should be rejected, got {spline:?}"),
                Err(message) => assert!(message.contains(expected), "expected {expected:?} in {message:?}"),
            }
        }
    }
    let decreasing = Spline::new(&p, &[0.0, 2.0, 1.0], Smoothness::Jerk).expect_err("decreasing");
    assert!(decreasing.contains("strictly increasing"), "{decreasing}");
}

#[test]
fn splines_with_segment_times_from_a_tenth_to_fifty_seconds_still_pass_their_waypoints() {
    let points = [
        [0.0, 0.0, 1.0],
        [0.2, -0.1, 1.1],
        [30.0, 20.0, 5.0],
        [30.1, 20.05, 5.1],
        [0.0, 0.0, 1.0],
    ];
    let times = [0.0, 0.1, 50.1, 50.2, 100.2];
    let scale = 30.0;
    for smoothness in SMOOTHNESSES {
        let spline = Spline::new(&points, &times, smoothness).expect("valid");
        for (point, t) in points.iter().zip(times) {
            for at in [t - 1e-11, t, t + 1e-11] {
                let sample = spline.sample(at);
                for axis in 0..3 {
                    let error = (sample[axis].value - point[axis]).abs();
                    assert!(
                        error < 1e-9 * scale,
                        "{smoothness:?}: p({at})[{axis}] = {}, the waypoint is {} (error {error})",
                        sample[axis].value,
                        point[axis]
                    );
                }
            }
        }
        // Still smooth through the waypoints between short and long segments.
        for &t in &times[1..4] {
            let (left, right) = (spline.sample(t - 1e-10), spline.sample(t + 1e-10));
            for axis in 0..3 {
                let (l, r) = (left[axis], right[axis]);
                assert!(
                    (l.rate - r.rate).abs() < 1e-6 * (1.0 + l.rate.abs()),
                    "{smoothness:?} at {t}: rate {l:?} vs {r:?}"
                );
                assert!(
                    (l.acceleration - r.acceleration).abs() < 1e-5 * (1.0 + l.acceleration.abs()),
                    "{smoothness:?} at {t}: acceleration {l:?} vs {r:?}"
                );
            }
        }
    }
}

/// `count` waypoints of a flight wandering over tens of metres, with segment times cycling through
/// 0.1 s to 50 s so that short and long segments meet, and a zigzag of ±5 cm.
fn long_route(count: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
    let cycle = [1.0, 0.1, 2.5, 50.0, 0.4, 1.7, 0.1, 8.0];
    let mut times: Vec<f64> = vec![0.0];
    for k in 1..count {
        times.push(times[k - 1] + cycle[k % cycle.len()]);
    }
    let points = times
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let zigzag = if k % 2 == 0 { 0.05 } else { -0.05 };
            [
                20.0 * (0.05 * t).sin() + zigzag,
                15.0 * (0.031 * t + 1.0).sin(),
                1.0 + 0.5 * (0.2 * t).sin(),
            ]
        })
        .collect();
    (points, times)
}

#[test]
fn a_spline_through_four_thousand_waypoints_builds_passes_them_and_is_smooth_through_them() {
    let (points, times) = long_route(4000);
    for smoothness in SMOOTHNESSES {
        let spline = Spline::new(&points, &times, smoothness).expect("valid waypoints");
        for (i, (point, &t)) in points.iter().zip(&times).enumerate() {
            let sample = spline.sample(t);
            for axis in 0..3 {
                let error = (sample[axis].value - point[axis]).abs();
                assert!(
                    error < 1e-9,
                    "{smoothness:?}: waypoint {i} at {t} s, axis {axis}: p = {}, the waypoint is {} (error {error})",
                    sample[axis].value,
                    point[axis]
                );
            }
        }
        for s in spline
            .sample(times[0])
            .into_iter()
            .chain(spline.sample(times[3999] - 1e-9))
        {
            assert!(
                s.rate.abs() < 1e-8 && s.acceleration.abs() < 1e-5,
                "{smoothness:?}: {s:?}"
            );
        }
        // From either side of every 7th interior waypoint (each kind of junction, short and long
        // segments meeting): value, rate, acceleration, and the jerk by one-sided differences.
        let (epsilon, delta) = (1e-9, 1e-5);
        for i in (1..3999).step_by(7) {
            let t = times[i];
            let (left, right) = (spline.sample(t - epsilon), spline.sample(t + epsilon));
            let (left_far, right_far) = (spline.sample(t - epsilon - delta), spline.sample(t + epsilon + delta));
            for axis in 0..3 {
                let (l, r) = (left[axis], right[axis]);
                let close = |a: f64, b: f64, tolerance: f64| (a - b).abs() < tolerance * (1.0 + a.abs());
                assert!(
                    close(l.value, r.value, 1e-7) && close(l.rate, r.rate, 1e-6),
                    "{smoothness:?}, waypoint {i} at {t} s, axis {axis}: {l:?} vs {r:?}"
                );
                assert!(
                    close(l.acceleration, r.acceleration, 1e-5),
                    "{smoothness:?}, waypoint {i} at {t} s, axis {axis}: acceleration {l:?} vs {r:?}"
                );
                let jerk_left = (l.acceleration - left_far[axis].acceleration) / delta;
                let jerk_right = (right_far[axis].acceleration - r.acceleration) / delta;
                assert!(
                    close(jerk_left, jerk_right, 1e-3),
                    "{smoothness:?}, waypoint {i} at {t} s, axis {axis}: jerk {jerk_left} before, {jerk_right} after"
                );
            }
        }
    }
}
