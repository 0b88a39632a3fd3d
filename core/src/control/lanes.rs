//! The sliding law over lanes: its errors and input for W runs at once, each lane its own gains,
//! state, reference and barrier. A lane that leaves its barrier is marked in a mask rather than
//! returned as an error, and the others go on. The law of one run ([`SlidingLaw::input`],
//! [`Errors::new`]) is this code at `V = f64`, so that its numbers are a lane's.

use super::{Barrier, Errors, Gains, SlidingLaw, Slope};
use crate::lanes::Real;

impl<V: Real> Errors<V> {
    /// η1 = y − y_d, η2 = ẏ − ẏ_d and σ = λ η1 + η2 for `[y, ẏ]`, `[y_d, ẏ_d]` and slope λ (1/s).
    #[inline(always)]
    pub fn lanes([y, y_rate]: [V; 2], [value, rate]: [V; 2], slope: V) -> Self {
        let eta1 = y - value;
        let eta2 = y_rate - rate;
        Self {
            eta1,
            eta2,
            sigma: slope * eta1 + eta2,
        }
    }
}

impl<V: Real> Slope<V> {
    /// c1 + k̄ in each lane, 1/s.
    #[inline(always)]
    pub fn lane_value(&self) -> V {
        self.c1 + self.compensation
    }
}

impl<V: Real> Barrier<V> {
    /// k for an error η1 in each lane: k_b where η1 > 0, k_a otherwise.
    #[inline(always)]
    pub fn lane_for_error(&self, eta1: V) -> V {
        V::select(eta1.greater_than(eta1.splat(0.0)), self.above, self.below)
    }
}

impl<V: Real> SlidingLaw<V> {
    /// The robust term v in each lane ([`SlidingLaw::robust_term`]), and the lanes whose error is
    /// outside the barrier (the barrier laws only; their v there is meaningless).
    #[inline(always)]
    pub fn lane_robust_term(&self, e: &Errors<V>, barrier: &Barrier<V>) -> (V, V::Mask) {
        self.law.robust_term(self, e, barrier)
    }

    /// u = (−λ η2 − f + ÿ_d − v − λ̇ η1) / g in each lane ([`SlidingLaw::input`]) for
    /// `[f, g, ÿ_d]`, and the lanes outside the barrier.
    #[inline(always)]
    pub fn lane_input(
        &self,
        e: &Errors<V>,
        slope: &Slope<V>,
        [f, g, ddy_d]: [V; 3],
        barrier: &Barrier<V>,
    ) -> (V, V::Mask) {
        let (v, outside) = self.lane_robust_term(e, barrier);
        let u = -slope.lane_value() * e.eta2 - f + ddy_d - v - slope.rate * e.eta1;
        (u / g, outside)
    }
}

crate::lanewise!(Gains {
    c1,
    kappa,
    l_delta,
    phi,
    k1,
    k2,
    l_rate,
    beta
});

crate::lanewise!(SlidingLaw { gains, twisting } same { law, disturbance_term, signed_barrier_term });

crate::lanewise!(Slope { c1, compensation, rate });

crate::lanewise!(Barrier { below, above });

crate::lanewise!(Errors { eta1, eta2, sigma });
