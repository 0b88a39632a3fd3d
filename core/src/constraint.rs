//! Output constraints y_lo(t) ≤ y ≤ y_hi(t) and the barrier they give the SMC-BLF law, with the
//! conditions under which the law's guarantee carries over (docs/time-varying-constraints.md).

use crate::control::Barrier;
/// What a controller is given of a constraint at each sample.
pub use crate::control::{Corridor, CorridorChange};
use crate::reference::{Reference, ReferenceSample};

/// Where a channel's output must stay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bounds {
    /// The paper's |y| ≤ h_c (eq. 14), channel units.
    Symmetric(f64),
    /// y_lo(t) ≤ y ≤ y_hi(t), each constant or a smooth signal of time.
    Between { lower: Reference, upper: Reference },
}

/// How the barrier on the error is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BarrierSpec {
    /// A constant symmetric barrier |η1| < h_b, channel units (the paper's).
    Fixed(f64),
    /// The exact corridor: k_a(t) = y_d(t) − y_lo(t) below, k_b(t) = y_hi(t) − y_d(t) above.
    Corridor,
}

/// One channel's constraint, as a scenario sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    pub bounds: Bounds,
    pub barrier: BarrierSpec,
}

impl Constraint {
    /// The corridor, and how fast it moves, at time `t` (s), where the reference is `reference`.
    pub fn at(&self, t: f64, reference: &ReferenceSample) -> Corridor {
        let (lower, upper) = match self.bounds {
            Bounds::Symmetric(h_c) => (
                ReferenceSample {
                    value: -h_c,
                    ..Default::default()
                },
                ReferenceSample {
                    value: h_c,
                    ..Default::default()
                },
            ),
            Bounds::Between { lower, upper } => (lower.sample(t), upper.sample(t)),
        };
        // A fixed barrier is constant: its derivatives are zero.
        let barrier = |of: fn(&ReferenceSample) -> f64, fixed: f64| match self.barrier {
            BarrierSpec::Fixed(_) => Barrier::symmetric(fixed),
            BarrierSpec::Corridor => Barrier {
                below: of(reference) - of(&lower),
                above: of(&upper) - of(reference),
            },
        };
        let h_b = self.fixed_barrier().unwrap_or(0.0);
        Corridor {
            lower: lower.value,
            upper: upper.value,
            barrier: barrier(|s| s.value, h_b),
            rate: CorridorChange {
                lower: lower.rate,
                upper: upper.rate,
                barrier: barrier(|s| s.rate, 0.0),
            },
            acceleration: CorridorChange {
                lower: lower.acceleration,
                upper: upper.acceleration,
                barrier: barrier(|s| s.acceleration, 0.0),
            },
        }
    }

    /// h_c of a symmetric constant constraint.
    pub fn symmetric_bound(&self) -> Option<f64> {
        match self.bounds {
            Bounds::Symmetric(h_c) => Some(h_c),
            Bounds::Between { .. } => None,
        }
    }

    /// h_b of a fixed barrier.
    pub fn fixed_barrier(&self) -> Option<f64> {
        match self.barrier {
            BarrierSpec::Fixed(h_b) => Some(h_b),
            BarrierSpec::Corridor => None,
        }
    }

    /// Whether the bounds or the barrier move with time or with the reference.
    pub fn varies(&self) -> bool {
        !matches!(
            (self.bounds, self.barrier),
            (Bounds::Symmetric(_), BarrierSpec::Fixed(_))
        )
    }
}

/// Where the guarantee's conditions first fail over a run, if they do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConditionFailure {
    /// The reference touches or leaves [y_lo, y_hi]: k_a or k_b ≤ 0 (`side` says which).
    ReferenceOutside { time: f64, side: Side, room: f64 },
    /// A fixed barrier wider than the corridor: |y| could leave it within the barrier.
    BarrierWider { time: f64, side: Side, room: f64 },
    /// The barrier closes faster than e^(−c1 t): c1 + k̇/k < 0. `rate` is k̇/k (1/s) where the
    /// barrier closes fastest, at `time`.
    ClosesTooFast { time: f64, side: Side, rate: f64 },
}

/// Which side of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// k_a: between the lower bound and the reference.
    Below,
    /// k_b: between the reference and the upper bound.
    Above,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Below => "k_a = y_d − y_lo",
            Side::Above => "k_b = y_hi − y_d",
        }
    }
}

/// The most samples a run's conditions are checked at; a longer run is checked at this many
/// evenly spaced instants.
const MAX_CHECKS: u64 = 1_000_000;

/// Check the conditions at every step of a run of `steps` steps of `dt` (s): the reference
/// inside the bounds, a fixed barrier inside them, and (for SMC-BLF, `c1` given) the barrier
/// closing no faster than e^(−c1 t). Also returns the narrowest barrier seen, channel units.
pub fn check(
    constraint: &Constraint,
    reference: &dyn Fn(f64) -> ReferenceSample,
    steps: u64,
    dt: f64,
    c1: Option<f64>,
) -> Result<f64, ConditionFailure> {
    let samples = steps.min(MAX_CHECKS);
    let spacing = steps as f64 * dt / samples as f64;
    let mut narrowest = f64::INFINITY;
    // The fastest closing, as (k̇/k, time, side).
    let mut fastest = (0.0, 0.0, Side::Above);
    for j in 0..=samples {
        let time = j as f64 * spacing;
        let r = reference(time);
        let c = constraint.at(time, &r);
        let room = Barrier {
            below: r.value - c.lower,
            above: c.upper - r.value,
        };
        for (side, room, k, k_rate) in [
            (Side::Below, room.below, c.barrier.below, c.rate.barrier.below),
            (Side::Above, room.above, c.barrier.above, c.rate.barrier.above),
        ] {
            if room <= 0.0 {
                return Err(ConditionFailure::ReferenceOutside { time, side, room });
            }
            if k > room + 1e-12 {
                return Err(ConditionFailure::BarrierWider { time, side, room });
            }
            if k_rate / k < fastest.0 {
                fastest = (k_rate / k, time, side);
            }
            narrowest = narrowest.min(k);
        }
    }
    match c1 {
        Some(c1) if c1 + fastest.0 < 0.0 => Err(ConditionFailure::ClosesTooFast {
            time: fastest.1,
            side: fastest.2,
            rate: fastest.0,
        }),
        _ => Ok(narrowest),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn funnel(from: f64, to: f64, rate: f64) -> Reference {
        Reference::Funnel { from, to, rate }
    }

    fn between(lower: Reference, upper: Reference) -> Constraint {
        Constraint {
            bounds: Bounds::Between { lower, upper },
            barrier: BarrierSpec::Corridor,
        }
    }

    const ZERO: Reference = Reference::Constant { value: 0.0 };

    #[test]
    fn the_paper_case_is_a_fixed_symmetric_corridor() {
        let paper = Constraint {
            bounds: Bounds::Symmetric(0.35),
            barrier: BarrierSpec::Fixed(0.25),
        };
        let c = paper.at(
            3.0,
            &ReferenceSample {
                value: 0.1,
                ..Default::default()
            },
        );
        assert_eq!((c.lower, c.upper, c.barrier), (-0.35, 0.35, Barrier::symmetric(0.25)));
        assert!(!paper.varies());
        assert!(c.excludes(0.36) && c.excludes(-0.36) && !c.excludes(0.35));
    }

    #[test]
    fn a_corridor_barrier_is_the_room_on_each_side_of_the_reference() {
        let c = between(Reference::Constant { value: -0.2 }, Reference::Constant { value: 0.5 });
        let corridor = c.at(
            0.0,
            &ReferenceSample {
                value: 0.1,
                rate: 0.3,
                ..Default::default()
            },
        );
        assert!((corridor.barrier.below - 0.3).abs() < 1e-15);
        assert!((corridor.barrier.above - 0.4).abs() < 1e-15);
        assert_eq!(
            corridor.rate.barrier,
            Barrier {
                below: 0.3,
                above: -0.3
            }
        );
    }

    #[test]
    fn a_moving_corridor_gives_its_bounds_and_barriers_derivatives() {
        // y_hi = 0.4 e^(−2t) + 0.1: ẏ_hi = −0.8 e^(−2t), ÿ_hi = 1.6 e^(−2t); y_lo = −0.3 still.
        let c = between(Reference::Constant { value: -0.3 }, funnel(0.5, 0.1, 2.0));
        let reference = ReferenceSample {
            value: 0.0,
            rate: 0.2,
            acceleration: -0.5,
        };
        let t: f64 = 0.5;
        let decay = (-2.0 * t).exp();
        let corridor = c.at(t, &reference);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(corridor.rate.upper, -0.8 * decay) && close(corridor.acceleration.upper, 1.6 * decay));
        assert_eq!((corridor.rate.lower, corridor.acceleration.lower), (0.0, 0.0));
        assert!(close(corridor.rate.barrier.above, -0.8 * decay - 0.2));
        assert!(close(corridor.acceleration.barrier.above, 1.6 * decay + 0.5));
        assert!(close(corridor.rate.barrier.below, 0.2) && close(corridor.acceleration.barrier.below, -0.5));
        let fixed = Constraint {
            barrier: BarrierSpec::Fixed(0.2),
            ..c
        };
        let still = fixed.at(t, &reference);
        assert_eq!(
            (still.rate.barrier, still.acceleration.barrier),
            (Barrier::default(), Barrier::default())
        );
    }

    #[test]
    fn a_funnel_closing_faster_than_c1_allows_is_caught_where_it_is_fastest() {
        // k_b = 0.4 e^(−3t) + 0.1 around y_d = 0: k̇/k = −1.2/0.5 = −2.4 at t = 0, its fastest.
        let c = between(funnel(-0.5, -0.1, 3.0), funnel(0.5, 0.1, 3.0));
        match check(&c, &|t| ZERO.sample(t), 1000, 1e-3, Some(2.0)) {
            Err(ConditionFailure::ClosesTooFast { time, rate, .. }) => {
                assert_eq!(time, 0.0);
                assert!((rate + 2.4).abs() < 1e-12, "{rate}");
            }
            other => panic!("{other:?}"),
        }
        let narrowest = check(&c, &|t| ZERO.sample(t), 1000, 1e-3, Some(2.5)).expect("c1 = 2.5 > 2.4 holds");
        assert!((narrowest - (0.4 * (-3.0_f64).exp() + 0.1)).abs() < 1e-12);
    }

    #[test]
    fn a_bound_crossing_the_reference_is_caught() {
        // The upper bound comes down through y_d = 0 at t = ln 2.
        let c = between(Reference::Constant { value: -1.0 }, funnel(0.5, -0.5, 1.0));
        assert!(matches!(
            check(&c, &|t| ZERO.sample(t), 5000, 1e-3, None),
            Err(ConditionFailure::ReferenceOutside { side: Side::Above, .. })
        ));
    }

    #[test]
    fn a_fixed_barrier_wider_than_the_corridor_is_caught() {
        let c = Constraint {
            bounds: Bounds::Between {
                lower: Reference::Constant { value: -0.1 },
                upper: Reference::Constant { value: 0.3 },
            },
            barrier: BarrierSpec::Fixed(0.2),
        };
        assert!(matches!(
            check(&c, &|t| ZERO.sample(t), 10, 1e-3, None),
            Err(ConditionFailure::BarrierWider { side: Side::Below, .. })
        ));
    }
}
