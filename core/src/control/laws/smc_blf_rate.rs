//! `law = "smc-blf-rate"`: SMC-BLF on the rate-compensated surface σ = η2 + (c1 + k̄(t)) η1,
//! whose k̄ = √((k̇_a/k_a)² + (k̇_b/k_b)² + β) follows the barrier, so that a corridor may close
//! faster than e^(−c1 t) (docs/time-varying-constraints.md §6). Its robust term, V and bound are
//! SMC-BLF's, on its own surface.

use super::smc_blf::{self, KAPPA, LYAPUNOV};
use super::{Assumes, C1, C1_POSITIVE, Condition, GainSpec, KAPPA_POSITIVE, L_DELTA, L_DELTA_BOUND, LawKind};
use super::{LawSpec, SIGMA, Sliding, build_sliding};
use crate::channel::PerChannel;
use crate::control::{Barrier, Errors, Gains, Signal, SignalValues, SlidingLaw, Slope};
use crate::lanes::Real;
use crate::numbers::number;

pub struct SmcBlfRate;

impl LawKind for SmcBlfRate {
    const SPEC: LawSpec = LawSpec {
        name: "smc-blf-rate",
        summary: "eq. 31's v on σ = η2 + (c1 + k̄) η1, k̄ = √((k̇_a/k_a)² + (k̇_b/k_b)² + β): |η1| < k for a barrier closing faster than e^(−c1 t)",
        gains: &[C1, KAPPA, L_DELTA, BETA],
        conditions: &[C1_POSITIVE, L_DELTA_BOUND, KAPPA_POSITIVE, BETA_POSITIVE],
        signals: &[SIGMA, LYAPUNOV, COMPENSATION],
        assumes: Assumes::Bound,
        sliding: Some(Sliding {
            barrier: true,
            follows_barrier: true,
            closing_limit: false,
            integral: false,
        }),
        build: build_sliding,
    };

    #[inline(always)]
    fn robust_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, barrier: &Barrier<V>) -> (V, V::Mask) {
        smc_blf::barrier_term(law, e, barrier)
    }

    fn lyapunov(e: &Errors, barrier: &Barrier) -> f64 {
        smc_blf::lyapunov(e, barrier)
    }

    fn reaching_bound(gains: &Gains, e0: &Errors, barrier: &Barrier) -> Option<f64> {
        smc_blf::reaching_bound(gains, e0, barrier)
    }

    /// σ, V and k̄.
    fn signal_values(law: &SlidingLaw, e: &Errors, slope: &Slope, barrier: &Barrier) -> SignalValues {
        [e.sigma, law.lyapunov(e, barrier), slope.compensation, 0.0]
    }
}

/// β, the floor under k̄².
const BETA: GainSpec = GainSpec {
    name: "beta",
    unit: "1/s²",
    default: Some(Gains::DEFAULT_BETA),
    meaning: "the floor β under k̄²: k̄ ≥ √β keeps k̄ smooth (its rate divides by it)",
    slot: |g| &mut g.sliding.beta,
};

const BETA_POSITIVE: Condition = Condition {
    fields: &["beta"],
    holds: |g| g.sliding.beta > 0.0,
    why: |g| {
        format!(
            "beta is the floor under k̄² of smc-blf-rate's surface and must be > 0 1/s² (k̄̇ divides by k̄ ≥ √β), e.g. beta = {}, got {}",
            Gains::DEFAULT_BETA,
            number(g.sliding.beta)
        )
    },
};

/// k̄, by how much the surface is steeper than c1's.
const COMPENSATION: Signal = Signal {
    name: "rate_compensation",
    symbol: "k̄",
    units: PerChannel::new(["1/s", "1/s", "1/s", "1/s"]),
};
