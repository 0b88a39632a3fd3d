//! `law = "super-twisting"`: the super-twisting algorithm, v = k1 |σ|^½ sgn σ − w with
//! ẇ = −k2 sgn σ (w is the law's state): a continuous input that brings σ to 0 under a
//! disturbance of bounded rate |δ̇| ≤ L.

use super::{nowhere, Assumes, C1, C1_POSITIVE, Condition, GainSpec, KAPPA, KAPPA_POSITIVE, L_DELTA, L_DELTA_BOUND};
use super::{LawKind, LawSpec, PLAIN, SIGMA, Sliding, build_sliding};
use crate::channel::PerChannel;
use crate::control::{Barrier, Errors, Gains, Signal, SignalValues, SlidingLaw, Slope, sgn};
use crate::lanes::Real;
use crate::numbers::{number, round6};

pub struct SuperTwisting;

impl LawKind for SuperTwisting {
    const SPEC: LawSpec = LawSpec {
        name: "super-twisting",
        summary: "v = k1 |σ|^½ sgn σ − w, ẇ = −k2 sgn σ: continuous, σ → 0 for |δ̇| ≤ L when k2 > L and k1² ≥ 4 L (k2 + L)/(k2 − L) (Levant 1998)",
        gains: &[C1, KAPPA, L_DELTA, K1, K2, L_RATE],
        conditions: &[C1_POSITIVE, L_DELTA_BOUND, KAPPA_POSITIVE, L_RATE_BOUND, K1_POSITIVE, K2_ABOVE_L, K1_LEAST],
        signals: &[SIGMA, TWISTING],
        assumes: Assumes::RateBound,
        // Its finite-time bound depends on constants its sufficient condition does not give.
        sliding: Some(Sliding { integral: true, ..PLAIN }),
        build: build_sliding,
    };

    #[inline(always)]
    fn robust_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, _barrier: &Barrier<V>) -> (V, V::Mask) {
        let v = law.gains.k1 * e.sigma.abs().sqrt() * e.sigma.sgn() - law.twisting;
        (v, nowhere(e.sigma))
    }

    /// σ and w.
    fn signal_values(law: &SlidingLaw, e: &Errors, _slope: &Slope, _barrier: &Barrier) -> SignalValues {
        [e.sigma, law.twisting, 0.0, 0.0]
    }
}

impl Gains {
    /// The least k1 the super-twisting condition allows for k2 and L (k2 > L):
    /// √(4 L (k2 + L)/(k2 − L)) (Levant 1998, the sufficient condition for |δ̇| ≤ L).
    pub fn least_k1(&self) -> f64 {
        (4.0 * self.l_rate * (self.k2 + self.l_rate) / (self.k2 - self.l_rate)).sqrt()
    }
}

impl SlidingLaw {
    /// The rate of w at this sample: −k2 sgn σ, channel acceleration units per s.
    pub fn twisting_rate(&self, e: &Errors) -> f64 {
        -self.gains.k2 * sgn(e.sigma)
    }
}

const K1: GainSpec = GainSpec {
    name: "k1",
    unit: "(rad/s)^½/s or (m/s)^½/s",
    default: Some(Gains::DEFAULT_K1),
    meaning: "the gain k1 on |σ|^½ sgn σ",
    slot: |g| &mut g.sliding.k1,
};

const K2: GainSpec = GainSpec {
    name: "k2",
    unit: "rad/s³ or m/s³",
    default: Some(Gains::DEFAULT_K2),
    meaning: "the gain k2 on sgn σ in ẇ",
    slot: |g| &mut g.sliding.k2,
};

const L_RATE: GainSpec = GainSpec {
    name: "l_rate",
    unit: "rad/s³ or m/s³",
    default: Some(Gains::DEFAULT_L_RATE),
    meaning: "the bound L ≥ |δ̇| on the disturbance's rate",
    slot: |g| &mut g.sliding.l_rate,
};

/// Levant (1998), Automatica 34(3), the differentiator's condition for |δ̇| ≤ L: L ≥ 0, k1 > 0,
/// k2 > L and k1² ≥ 4 L (k2 + L)/(k2 − L).
const L_RATE_BOUND: Condition = Condition {
    fields: &["l_rate"],
    holds: |g| g.sliding.l_rate >= 0.0,
    why: |g| {
        format!(
            "l_rate is a bound on |δ̇| and must be ≥ 0 (rad/s³ or m/s³), got {}",
            number(g.sliding.l_rate)
        )
    },
};

const K1_POSITIVE: Condition = Condition {
    fields: &["k1"],
    holds: |g| g.sliding.k1 > 0.0,
    why: |g| format!("k1 must be > 0, got {}", g.sliding.k1),
};

const K2_ABOVE_L: Condition = Condition {
    fields: &["k2", "l_rate"],
    holds: |g| g.sliding.k2 > g.sliding.l_rate,
    why: |g| {
        let Gains { k2, l_rate, .. } = g.sliding;
        format!(
            "for law = \"super-twisting\", k2 = {} must exceed l_rate = {} (Levant 1998: k2 > L for |δ̇| ≤ L), e.g. k2 = {}",
            number(k2),
            number(l_rate),
            number(4.0 * l_rate.max(0.25))
        )
    },
};

const K1_LEAST: Condition = Condition {
    fields: &["k1", "k2", "l_rate"],
    holds: |g| g.sliding.k1 >= g.sliding.least_k1(),
    why: |g| {
        let Gains { k1, k2, l_rate, .. } = g.sliding;
        let least = g.sliding.least_k1();
        format!(
            "for law = \"super-twisting\", k1 = {} is below √(4 L (k2 + L)/(k2 − L)) = {} for k2 = {}, L = l_rate = {} (Levant 1998: k1² ≥ 4 L (k2 + L)/(k2 − L)): use k1 ≥ {}, or a larger k2",
            number(k1),
            number(round6(least)),
            number(k2),
            number(l_rate),
            number((least * 1000.0).ceil() / 1000.0)
        )
    },
};

/// w, in channel acceleration units.
const TWISTING: Signal = Signal {
    name: "twisting",
    symbol: "w",
    units: PerChannel::new(["rad/s²", "rad/s²", "rad/s²", "m/s²"]),
};
