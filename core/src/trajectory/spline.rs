//! The minimum-jerk and minimum-snap splines through timed waypoints.

use std::cell::RefCell;
use std::sync::Arc;

use super::minimiser::{Pieces, solve};
use super::{Smoothness, hold};
use crate::reference::ReferenceSample;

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
    pieces: Arc<Pieces>,
}

thread_local! {
    /// The last spline built on this thread. A campaign's runs, whose waypoints do not vary in
    /// the usual case, then solve it once per worker thread rather than once per run.
    static LAST: RefCell<Option<Spline>> = const { RefCell::new(None) };
}

/// Whether two lists of numbers are the same bit for bit (so that −0 is not taken for 0, which
/// could change the solution's bits).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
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
        let solved_before = LAST.with_borrow(|last| {
            last.as_ref()
                .filter(|s| {
                    s.smoothness == smoothness
                        && same_bits(&s.times, times)
                        && same_bits(s.points.as_flattened(), points.as_flattened())
                })
                .cloned()
        });
        if let Some(spline) = solved_before {
            return Ok(spline);
        }
        let spline = Spline {
            points: points.to_vec(),
            times: times.to_vec(),
            smoothness,
            pieces: Arc::new(solve(points, times, smoothness.order())?),
        };
        LAST.with_borrow_mut(|last| *last = Some(spline.clone()));
        Ok(spline)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horner_gives_the_value_and_two_derivatives() {
        // 1 + 2τ + 3τ² + 4τ³ at τ = 0.5: 3.25; 2 + 6τ + 12τ² = 8; 6 + 24τ = 18.
        assert_eq!(horner(&[1.0, 2.0, 3.0, 4.0], 0.5), [3.25, 8.0, 18.0]);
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

    #[test]
    fn the_same_waypoints_are_solved_once_and_no_others_take_their_solution() {
        let points = [[0.0, 0.0, 1.0], [2.0, -1.0, 0.8], [2.0, 2.0, 0.75]];
        let times = [0.0, 2.0, 4.5];
        let first = Spline::new(&points, &times, Smoothness::Snap).expect("valid");
        let again = Spline::new(&points, &times, Smoothness::Snap).expect("valid");
        assert!(Arc::ptr_eq(&first.pieces, &again.pieces), "solved once");
        // −0 is not 0 to the cache, nor jerk snap: each is solved for itself.
        let mut negative = points;
        negative[0][0] = -0.0;
        let other = Spline::new(&negative, &times, Smoothness::Snap).expect("valid");
        assert!(!Arc::ptr_eq(&first.pieces, &other.pieces));
        let jerk = Spline::new(&negative, &times, Smoothness::Jerk).expect("valid");
        assert!(!Arc::ptr_eq(&other.pieces, &jerk.pieces));
        assert_eq!(jerk.pieces[0][0].len(), 6);
    }
}
