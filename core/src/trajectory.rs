//! Position references p_d(t) = (x, y, z) in metres, NED (z points down: 1 m below the origin is
//! z = +1), each axis with its first two derivatives, all analytic, so that a position loop can
//! feed ṗ_d and p̈_d forward as the channels' references do (see [`crate::reference`]).
//!
//! A trajectory is a fixed point, a circle, a figure eight, or a spline through timed waypoints. The
//! spline is the minimum-jerk or minimum-snap one: one implementation with the order r as data
//! (see [`Spline`]).

use crate::reference::ReferenceSample;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// How waypoints are joined: the derivative whose integrated square the spline minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Smoothness {
    /// Minimise ∫ (d³p/dt³)² dt: quintic pieces, continuous up to the snap (4th derivative).
    Jerk,
    /// Minimise ∫ (d⁴p/dt⁴)² dt: degree-7 pieces, continuous up to the 6th derivative, so the
    /// thrust's second derivative has no jumps along the way.
    Snap,
}

impl Smoothness {
    /// r, the order of the minimised derivative: 3 for jerk, 4 for snap. Each piece has degree
    /// 2r − 1 (2r coefficients).
    pub fn order(self) -> usize {
        match self {
            Smoothness::Jerk => 3,
            Smoothness::Snap => 4,
        }
    }
}

/// A position reference, NED, metres. Every kind is defined for all t (s), so that a run may start
/// before or outlast it.
#[derive(Debug, Clone, PartialEq)]
pub enum Trajectory {
    /// Hold one point.
    Constant {
        /// (x, y, z), m.
        position: [f64; 3],
    },
    /// Through waypoints at given times (see [`Spline`]).
    Waypoints(Spline),
    /// A horizontal circle about `center` (its z is the altitude):
    /// x = cx + r cos(2π t / period), y = cy + r sin(2π t / period). With x north and y east it
    /// turns clockwise seen from above (from north towards east); a negative period reverses it.
    Circle {
        /// (cx, cy, cz), m.
        center: [f64; 3],
        /// r, m.
        radius: f64,
        /// One lap, s, ≠ 0.
        period: f64,
    },
    /// A horizontal figure eight (lemniscate of Gerono) about `center`:
    /// x = cx + a sin(ωt), y = cy + (a/2) sin(2ωt), ω = 2π/period, z = cz. It crosses its centre
    /// at t = 0 and t = period/2, where it is fastest (√2·aω).
    Lemniscate {
        /// (cx, cy, cz), m.
        center: [f64; 3],
        /// a, the half-width along x, m (the half-width along y is a/2).
        amplitude: f64,
        /// One whole eight, s, ≠ 0.
        period: f64,
    },
}

impl Trajectory {
    /// (x, y, z) samples at t (s): m, m/s, m/s². Before the first waypoint time and after the
    /// last, a Waypoints path holds its end point at rest.
    pub fn sample(&self, t: f64) -> [ReferenceSample; 3] {
        match self {
            Trajectory::Constant { position } => position.map(hold),
            Trajectory::Waypoints(spline) => spline.sample(t),
            Trajectory::Circle { center, radius, period } => {
                let omega = 2.0 * PI / period;
                let (s, c) = (omega * t).sin_cos();
                [
                    ReferenceSample {
                        value: center[0] + radius * c,
                        rate: -radius * omega * s,
                        acceleration: -radius * omega * omega * c,
                    },
                    ReferenceSample {
                        value: center[1] + radius * s,
                        rate: radius * omega * c,
                        acceleration: -radius * omega * omega * s,
                    },
                    hold(center[2]),
                ]
            }
            Trajectory::Lemniscate {
                center,
                amplitude,
                period,
            } => {
                let omega = 2.0 * PI / period;
                let (s, c) = (omega * t).sin_cos();
                let (s2, c2) = (2.0 * omega * t).sin_cos();
                [
                    ReferenceSample {
                        value: center[0] + amplitude * s,
                        rate: amplitude * omega * c,
                        acceleration: -amplitude * omega * omega * s,
                    },
                    ReferenceSample {
                        value: center[1] + 0.5 * amplitude * s2,
                        rate: amplitude * omega * c2,
                        acceleration: -2.0 * amplitude * omega * omega * s2,
                    },
                    hold(center[2]),
                ]
            }
        }
    }

    /// An upper bound on |p_axis(t)| over all t, m (axis 0 = x, 1 = y, 2 = z), for a symmetric
    /// constraint's barrier h_b = h_c − sup|y_d|. Exact for the analytic kinds; for a spline, the
    /// maximum over its pieces' extrema (see [`Spline::sup_abs`]).
    ///
    /// # Panics
    ///
    /// If `axis` > 2.
    pub fn sup_abs(&self, axis: usize) -> f64 {
        assert!(axis < 3, "axis {axis}: 0 = x, 1 = y, 2 = z");
        match self {
            Trajectory::Constant { position } => position[axis].abs(),
            Trajectory::Waypoints(spline) => spline.sup_abs(axis),
            Trajectory::Circle { center, radius, .. } => center[axis].abs() + if axis < 2 { radius.abs() } else { 0.0 },
            Trajectory::Lemniscate { center, amplitude, .. } => {
                let half_width = [amplitude.abs(), 0.5 * amplitude.abs(), 0.0];
                center[axis].abs() + half_width[axis]
            }
        }
    }

    /// The fastest speed |ṗ_d| along the path, m/s: what the vehicle must reach to follow it.
    /// A circle's is 2πr/period throughout; a lemniscate's is √2·aω, at its centre (where
    /// ẋ = aω cos ωt and ẏ = aω cos 2ωt are both ±aω); a spline's is found as its extrema of
    /// height are (see [`Spline::max_speed`]).
    pub fn max_speed(&self) -> f64 {
        match self {
            Trajectory::Constant { .. } => 0.0,
            Trajectory::Waypoints(spline) => spline.max_speed(),
            Trajectory::Circle { radius, period, .. } => (2.0 * PI * radius / period).abs(),
            Trajectory::Lemniscate { amplitude, period, .. } => (2.0_f64.sqrt() * amplitude * 2.0 * PI / period).abs(),
        }
    }

    /// `count` points evenly spaced in time over [0, duration] s, m, to draw the path (one point,
    /// at t = 0, if `count` is 1; none if it is 0).
    pub fn polyline(&self, duration: f64, count: usize) -> Vec<[f64; 3]> {
        let step = if count > 1 { duration / (count - 1) as f64 } else { 0.0 };
        (0..count)
            .map(|k| self.sample(k as f64 * step).map(|s| s.value))
            .collect()
    }
}

/// A sample at rest at `value`.
fn hold(value: f64) -> ReferenceSample {
    ReferenceSample {
        value,
        ..Default::default()
    }
}

/// Waypoints joined by one piecewise polynomial per axis, the minimum-jerk (quintic, r = 3) or
/// minimum-snap (degree 7, r = 4) spline through them: degree 2r − 1 per segment, passing through
/// every waypoint at its time, continuous in its derivatives up to order 2r − 2 at the interior
/// waypoints (so the vehicle passes through without stopping), and at rest (derivatives 1..r − 1
/// zero) at the first and last waypoint.
///
/// With the segment times fixed, this spline is the minimiser of ∫ (dʳp/dtʳ)² dt under those
/// constraints: the Euler–Lagrange equation of the integral is d²ʳp/dt²ʳ = 0 on each piece, and
/// its natural conditions at the free interior waypoints are the continuity of derivatives r to
/// 2r − 2 (1 to r − 1 being continuous by admissibility). So the min-jerk and min-snap cases are
/// one implementation with r ([`Smoothness::order`]) as data.
///
/// Each piece is a polynomial in the normalised time τ = (t − tᵢ)/Tᵢ ∈ [0, 1], Tᵢ = tᵢ₊₁ − tᵢ,
/// which keeps its coefficients on the scale of the positions whatever the segment times.
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    /// The waypoints, m.
    points: Vec<[f64; 3]>,
    /// Their times, s, ≥ 0 and strictly increasing.
    times: Vec<f64>,
    smoothness: Smoothness,
    /// Per segment, per axis, the 2r coefficients c_j of Σ c_j τʲ (m), lowest power first.
    pieces: Vec<[Vec<f64>; 3]>,
}

impl Spline {
    /// The spline through `points` (m) at `times` (s).
    ///
    /// Errors, saying what is wrong and what would be valid, when there are fewer than 2 points,
    /// `points.len() != times.len()`, a number is not finite, a time is < 0, or the times are not
    /// strictly increasing.
    pub fn new(points: &[[f64; 3]], times: &[f64], smoothness: Smoothness) -> Result<Spline, String> {
        if points.len() < 2 {
            return Err(format!(
                "a spline needs at least 2 waypoints, got {}: give a start and an end (or use a constant path)",
                points.len()
            ));
        }
        if points.len() != times.len() {
            return Err(format!(
                "{} waypoints but {} times: give exactly one time per waypoint",
                points.len(),
                times.len()
            ));
        }
        if let Some((i, point)) = points
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|v| !v.is_finite()))
        {
            return Err(format!(
                "waypoint {i} is {point:?}: every coordinate must be a finite number of metres"
            ));
        }
        if let Some((i, time)) = times.iter().enumerate().find(|(_, t)| !t.is_finite()) {
            return Err(format!(
                "time {i} is {time}: every time must be a finite number of seconds"
            ));
        }
        if let Some((i, time)) = times.iter().enumerate().find(|(_, t)| **t < 0.0) {
            return Err(format!("time {i} is {time} s: times must be ≥ 0 (the run starts at 0)"));
        }
        if let Some(i) = (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
            return Err(format!(
                "times must be strictly increasing, but time {i} ({} s) is not after time {} ({} s)",
                times[i],
                i - 1,
                times[i - 1]
            ));
        }
        let pieces = solve(points, times, smoothness.order())?;
        Ok(Spline {
            points: points.to_vec(),
            times: times.to_vec(),
            smoothness,
            pieces,
        })
    }

    /// Whether it minimises jerk or snap.
    pub fn smoothness(&self) -> Smoothness {
        self.smoothness
    }

    /// The waypoints, m, to draw them.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// The waypoints' times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// (x, y, z) samples at t (s): m, m/s, m/s². Outside [t₀, tₙ] it holds its end point at rest.
    pub fn sample(&self, t: f64) -> [ReferenceSample; 3] {
        let (first, last) = (self.times[0], self.times[self.times.len() - 1]);
        if t <= first {
            return self.points[0].map(hold);
        }
        if t >= last {
            return self.points[self.points.len() - 1].map(hold);
        }
        // t₀ < t < tₙ, so 1 ≤ partition_point ≤ n − 1: the segment i with tᵢ ≤ t < tᵢ₊₁.
        let i = self.times.partition_point(|&ti| ti <= t) - 1;
        let duration = self.times[i + 1] - self.times[i];
        let tau = (t - self.times[i]) / duration;
        let piece = &self.pieces[i];
        std::array::from_fn(|axis| {
            let [p, d1, d2] = horner(&piece[axis], tau);
            ReferenceSample {
                value: p,
                rate: d1 / duration,
                acceleration: d2 / (duration * duration),
            }
        })
    }

    /// An upper bound on |p_axis(t)|, m: the largest |p| at the waypoints and at the roots of ṗ
    /// inside each segment, plus a relative margin of 1e-9. The roots are bracketed by the sign
    /// changes of ṗ over 256 steps per segment and refined by bisection; a pair of extrema closer
    /// than a step could be missed, but then p barely moves between them (the margin covers it in
    /// every practical case).
    ///
    /// # Panics
    ///
    /// If `axis` > 2.
    pub fn sup_abs(&self, axis: usize) -> f64 {
        assert!(axis < 3, "axis {axis}: 0 = x, 1 = y, 2 = z");
        let sup = self
            .pieces
            .iter()
            .flat_map(|piece| {
                let coefficients = &piece[axis];
                stationary_points(|tau| horner(coefficients, tau)[1])
                    .into_iter()
                    .map(move |tau| horner(coefficients, tau)[0].abs())
            })
            .fold(0.0, f64::max);
        sup * (1.0 + SUP_MARGIN)
    }

    /// The fastest speed |ṗ|, m/s: the largest |ṗ| at the waypoints and where d|ṗ|²/dt = 2 ṗ·p̈
    /// changes sign inside each segment, found as [`Spline::sup_abs`] finds extrema, with the same
    /// margin.
    pub fn max_speed(&self) -> f64 {
        let sup = self
            .pieces
            .iter()
            .zip(self.times.windows(2))
            .flat_map(|(piece, window)| {
                let duration = window[1] - window[0];
                let derivatives = move |tau: f64| piece.each_ref().map(|c| horner(c, tau));
                stationary_points(move |tau| derivatives(tau).iter().map(|[_, d1, d2]| d1 * d2).sum())
                    .into_iter()
                    .map(move |tau| derivatives(tau).iter().map(|[_, d1, _]| d1 * d1).sum::<f64>().sqrt() / duration)
            })
            .fold(0.0, f64::max);
        sup * (1.0 + SUP_MARGIN)
    }
}

/// The relative margin on a spline's numerically found extrema.
const SUP_MARGIN: f64 = 1e-9;

/// Steps per segment over which a derivative's sign changes are bracketed.
const ROOT_GRID: usize = 256;

/// τ = 0, τ = 1, and the roots in (0, 1) of `derivative` where it changes sign: bracketed over
/// [`ROOT_GRID`] steps, refined by bisection to the resolution of f64.
fn stationary_points(derivative: impl Fn(f64) -> f64) -> Vec<f64> {
    let mut points = vec![0.0, 1.0];
    let mut previous = (0.0, derivative(0.0));
    for k in 1..=ROOT_GRID {
        let tau = k as f64 / ROOT_GRID as f64;
        let value = derivative(tau);
        if value == 0.0 {
            points.push(tau);
        } else if previous.1 * value < 0.0 {
            let (mut lo, mut hi) = (previous.0, tau);
            let lo_sign = previous.1.signum();
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if derivative(mid).signum() == lo_sign {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            points.push(0.5 * (lo + hi));
        }
        previous = (tau, value);
    }
    points
}

/// p(τ), p′(τ), p″(τ) of Σ c_j τʲ (coefficients lowest power first), by Horner's scheme carried
/// through two derivatives.
fn horner(coefficients: &[f64], tau: f64) -> [f64; 3] {
    let (mut p, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for &c in coefficients.iter().rev() {
        d2 = d2 * tau + d1;
        d1 = d1 * tau + p;
        p = p * tau + c;
    }
    [p, d1, 2.0 * d2]
}

/// j (j − 1) … (j − k + 1): the factor of τ^(j−k) in the k-th derivative of τʲ (0 if k > j).
fn falling(j: usize, k: usize) -> f64 {
    if k > j {
        0.0
    } else {
        (j - k + 1..=j).map(|m| m as f64).product()
    }
}

/// The coefficients of the order-r spline through `points` at `times` (validated: at least two,
/// finite, strictly increasing), per segment, per axis.
///
/// One square system of 2r·n unknowns for n segments, in the coefficients of the pieces in τ:
/// per segment, its position at both ends (2n rows); at the first and last waypoint, derivatives
/// 1..r − 1 zero (2(r − 1)); at each interior waypoint, derivatives 1..2r − 2 continuous in t
/// ((2r − 2)(n − 1)). A k-th derivative in t is the one in τ over Tᵏ; a continuity row is
/// multiplied by min(Tᵢ₋₁, Tᵢ)ᵏ, so its entries stay on the scale of the τ derivatives whatever
/// the segment times (tested from 0.1 s to 50 s). The matrix is the same for x, y and z: it is
/// factored once.
fn solve(points: &[[f64; 3]], times: &[f64], r: usize) -> Result<Vec<[Vec<f64>; 3]>, String> {
    let segments = points.len() - 1;
    let width = 2 * r;
    let size = width * segments;
    let durations: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let mut matrix = DMatrix::<f64>::zeros(size, size);
    let mut rhs = DMatrix::<f64>::zeros(size, 3);
    let mut row = 0;
    for i in 0..segments {
        // Position at τ = 0 and τ = 1.
        matrix[(row, i * width)] = 1.0;
        rhs.row_mut(row).copy_from_slice(&points[i]);
        row += 1;
        for j in 0..width {
            matrix[(row, i * width + j)] = 1.0;
        }
        rhs.row_mut(row).copy_from_slice(&points[i + 1]);
        row += 1;
    }
    let last = (segments - 1) * width;
    for k in 1..r {
        // At rest at both ends (the right-hand side is zero, so no time scaling is needed).
        matrix[(row, k)] = falling(k, k);
        row += 1;
        for j in k..width {
            matrix[(row, last + j)] = falling(j, k);
        }
        row += 1;
    }
    for i in 1..segments {
        let (before, after) = (durations[i - 1], durations[i]);
        let shortest = before.min(after);
        for k in 1..=width - 2 {
            let (scale_before, scale_after) = ((shortest / before).powi(k as i32), (shortest / after).powi(k as i32));
            for j in k..width {
                matrix[(row, (i - 1) * width + j)] = falling(j, k) * scale_before;
            }
            matrix[(row, i * width + k)] = -falling(k, k) * scale_after;
            row += 1;
        }
    }
    debug_assert_eq!(row, size, "2n + 2(r − 1) + (2r − 2)(n − 1) = 2rn rows");
    // The system is regular whenever the times strictly increase (the minimiser of a strictly
    // convex integral over the admissible set is unique, and it is the only solution of these
    // conditions), so None would mean a numerical breakdown: an error, not a panic.
    let solution = matrix.lu().solve(&rhs).ok_or_else(|| {
        format!("the spline's linear system is singular for times {times:?}: try segment times closer in scale")
    })?;
    if solution.iter().any(|c| !c.is_finite()) {
        return Err(format!(
            "the spline's coefficients overflow for times {times:?}: try segment times closer in scale"
        ));
    }
    Ok((0..segments)
        .map(|i| std::array::from_fn(|axis| (0..width).map(|j| solution[(i * width + j, axis)]).collect()))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horner_gives_the_value_and_two_derivatives() {
        // 1 + 2τ + 3τ² + 4τ³ at τ = 0.5: 3.25; 2 + 6τ + 12τ² = 8; 6 + 24τ = 18.
        assert_eq!(horner(&[1.0, 2.0, 3.0, 4.0], 0.5), [3.25, 8.0, 18.0]);
    }

    #[test]
    fn falling_factorials() {
        assert_eq!(falling(5, 0), 1.0);
        assert_eq!(falling(5, 2), 20.0);
        assert_eq!(falling(3, 3), 6.0);
        assert_eq!(falling(2, 3), 0.0);
    }

    #[test]
    fn a_two_point_minimum_jerk_spline_is_the_rest_to_rest_quintic() {
        // 10τ³ − 15τ⁴ + 6τ⁵, the same polynomial as Reference::MinimumJerk.
        let spline = Spline::new(&[[0.0; 3], [1.0, 2.0, -1.0]], &[1.0, 3.0], Smoothness::Jerk).expect("valid");
        let expected = [0.0, 0.0, 0.0, 10.0, -15.0, 6.0];
        for (c, e) in spline.pieces[0][0].iter().zip(expected) {
            assert!((c - e).abs() < 1e-12, "{:?}", spline.pieces[0][0]);
        }
    }
}
