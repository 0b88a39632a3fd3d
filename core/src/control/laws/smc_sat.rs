//! `law = "smc-sat"`: boundary-layer SMC, v = κ sat(σ/φ): continuous, and ultimately
//! |σ| ≤ φ L_δ/κ.

use super::{nowhere, Assumes, C1, C1_POSITIVE, Condition, GainSpec, KAPPA, KAPPA_POSITIVE, L_DELTA, L_DELTA_BOUND};
use super::{LawKind, LawSpec, PLAIN, QUADRATIC, SIGMA, build_sliding, kappa_above};
use crate::control::{Barrier, Errors, Gains, SlidingLaw};
use crate::lanes::Real;
use crate::numbers::number;

pub struct SmcSat;

impl LawKind for SmcSat {
    const SPEC: LawSpec = LawSpec {
        name: "smc-sat",
        summary: "v = κ sat(σ/φ): continuous; |σ| enters the layer φ within (|σ0| − φ)⁺/(κ − L_δ) and ends within φ L_δ/κ",
        gains: &[C1, KAPPA, L_DELTA, PHI],
        conditions: &[C1_POSITIVE, L_DELTA_BOUND, KAPPA_POSITIVE, KAPPA_ABOVE_L_DELTA, PHI_POSITIVE],
        signals: &[SIGMA, QUADRATIC],
        assumes: Assumes::Bound,
        // It need never reach σ = 0: see [`SlidingLaw::layer_reaching_bound`].
        sliding: Some(PLAIN),
        build: build_sliding,
    };

    #[inline(always)]
    fn robust_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, _barrier: &Barrier<V>) -> (V, V::Mask) {
        (law.gains.kappa * (e.sigma / law.gains.phi).sat(), nowhere(e.sigma))
    }
}

/// φ, the boundary layer's width.
const PHI: GainSpec = GainSpec {
    name: "phi",
    unit: "rad/s or m/s",
    default: Some(Gains::DEFAULT_PHI),
    meaning: "the boundary layer's width φ on σ",
    slot: |g| &mut g.sliding.phi,
};

const KAPPA_ABOVE_L_DELTA: Condition = Condition {
    fields: &["kappa", "l_delta"],
    holds: |g| g.sliding.kappa > g.sliding.l_delta,
    why: |g| kappa_above("smc-sat", "κ > L_δ brings σ into the layer and keeps it within φ L_δ/κ", g),
};

const PHI_POSITIVE: Condition = Condition {
    fields: &["phi"],
    holds: |g| g.sliding.phi > 0.0,
    why: |g| {
        format!(
            "phi is the boundary layer's width on σ and must be > 0 (rad/s or m/s), got {}",
            number(g.sliding.phi)
        )
    },
};

impl SlidingLaw {
    /// Outside the layer σ̇ = −κ sgn σ + δ, so d|σ|/dt ≤ −(κ − L_δ) and |σ| ≤ φ within
    /// (|σ0| − φ)⁺/(κ − L_δ), s. Inside it σ̇ = −(κ/φ) σ + δ, so |σ| ends within φ L_δ/κ
    /// ([`Self::layer_bound`]).
    pub fn layer_reaching_bound(&self, e0: &Errors) -> f64 {
        let Gains {
            kappa, l_delta, phi, ..
        } = self.gains;
        (e0.sigma.abs() - phi).max(0.0) / (kappa - l_delta)
    }

    /// The ultimate bound on |σ| for |δ| ≤ L_δ < κ: φ L_δ/κ, channel rate units.
    pub fn layer_bound(&self) -> f64 {
        self.gains.phi * self.gains.l_delta / self.gains.kappa
    }
}
