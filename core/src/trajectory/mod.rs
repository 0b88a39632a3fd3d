//! Position references p_d(t) = (x, y, z) in metres, NED (z points down: 1 m below the origin is
//! z = +1), each axis with its first two derivatives, all analytic, so that a position loop can
//! feed ṗ_d and p̈_d forward as the channels' references do (see [`crate::reference`]).
//!
//! A trajectory is a fixed point, a circle, a figure eight, or a spline through timed waypoints. The
//! spline is the minimum-jerk or minimum-snap one: one implementation with the order r as data
//! (see [`Spline`]).

mod hermite;
mod minimiser;
mod spline;

pub use spline::Spline;

use crate::reference::ReferenceSample;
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
    /// turns clockwise seen from above (from north towards east).
    Circle {
        /// (cx, cy, cz), m.
        center: [f64; 3],
        /// r, m.
        radius: f64,
        /// One lap, s, > 0.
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
        /// One whole eight, s, > 0.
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
