//! `law = "smc"`: the paper's finite-time sliding mode control, v = κ sgn σ (eq. 24).

use super::{nowhere, Assumes, C1, C1_POSITIVE, Condition, KAPPA, KAPPA_POSITIVE, L_DELTA, L_DELTA_BOUND, LawKind, LawSpec};
use super::{PLAIN, QUADRATIC, SIGMA, build_sliding, kappa_above};
use crate::control::{Barrier, Errors, Gains, SlidingLaw};
use crate::lanes::Real;

pub struct Smc;

impl LawKind for Smc {
    const SPEC: LawSpec = LawSpec {
        name: "smc",
        summary: "v = κ sgn σ (eq. 24): σ reaches 0 within √2 |σ0|/(κ − L_δ) (eq. 30)",
        gains: &[C1, KAPPA, L_DELTA],
        conditions: &[C1_POSITIVE, L_DELTA_BOUND, KAPPA_POSITIVE, KAPPA_ABOVE_L_DELTA],
        signals: &[SIGMA, QUADRATIC],
        assumes: Assumes::Bound,
        sliding: Some(PLAIN),
        build: build_sliding,
    };

    #[inline(always)]
    fn robust_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, _barrier: &Barrier<V>) -> (V, V::Mask) {
        (law.gains.kappa * e.sigma.sgn(), nowhere(e.sigma))
    }

    /// Eq. 30 as docs/model.md states it: √2 |σ0|/(κ − L_δ), s.
    fn reaching_bound(gains: &Gains, e0: &Errors, _barrier: &Barrier) -> Option<f64> {
        Some(std::f64::consts::SQRT_2 * e0.sigma.abs() / (gains.kappa - gains.l_delta))
    }
}

/// Eq. 28: κ > L_δ.
const KAPPA_ABOVE_L_DELTA: Condition = Condition {
    fields: &["kappa", "l_delta"],
    holds: |g| g.sliding.kappa > g.sliding.l_delta,
    why: |g| kappa_above("smc", "eq. 28: κ > L_δ", g),
};
