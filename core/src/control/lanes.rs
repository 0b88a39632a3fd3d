//! The sliding law over lanes: its errors and input for W runs at once, each lane its own gains,
//! state, reference and barrier (`V` is `pulp::Simd::f64s`). A lane that leaves its barrier is
//! marked in a mask rather than returned as an error, and the others go on. The law of one run
//! ([`SlidingLaw::input`], [`Errors::new`], [`sgn`](super::sgn)) is the one-lane case, so that
//! its numbers are a lane's.

use pulp::Simd;

use super::{Barrier, DisturbanceTerm, Errors, Gains, Law, SlidingLaw, Slope};

/// sgn with sgn(0) = 0 (and sgn(NaN) = 0), in each lane.
#[inline(always)]
pub fn sgn<S: Simd>(simd: S, v: S::f64s) -> S::f64s {
    let zero = simd.splat_f64s(0.0);
    let negative = simd.select_f64s(simd.less_than_f64s(v, zero), simd.splat_f64s(-1.0), zero);
    simd.select_f64s(simd.greater_than_f64s(v, zero), simd.splat_f64s(1.0), negative)
}

/// x clamped to [−1, 1] in each lane (NaN stays NaN, as with `f64::clamp`).
#[inline(always)]
pub fn sat<S: Simd>(simd: S, x: S::f64s) -> S::f64s {
    let (low, high) = (simd.splat_f64s(-1.0), simd.splat_f64s(1.0));
    let below = simd.select_f64s(simd.less_than_f64s(x, low), low, x);
    simd.select_f64s(simd.greater_than_f64s(x, high), high, below)
}

impl<V: Copy> Errors<V> {
    /// η1 = y − y_d, η2 = ẏ − ẏ_d and σ = λ η1 + η2 for `[y, ẏ]`, `[y_d, ẏ_d]` and slope λ (1/s).
    #[inline(always)]
    pub fn lanes<S: Simd<f64s = V>>(simd: S, [y, y_rate]: [V; 2], [value, rate]: [V; 2], slope: V) -> Self {
        let eta1 = simd.sub_f64s(y, value);
        let eta2 = simd.sub_f64s(y_rate, rate);
        Self {
            eta1,
            eta2,
            sigma: simd.add_f64s(simd.mul_f64s(slope, eta1), eta2),
        }
    }
}

impl<V: Copy> Slope<V> {
    /// c1 + k̄ in each lane, 1/s.
    #[inline(always)]
    pub fn lane_value<S: Simd<f64s = V>>(&self, simd: S) -> V {
        simd.add_f64s(self.c1, self.compensation)
    }
}

impl<V: Copy> Barrier<V> {
    /// k for an error η1 in each lane: k_b where η1 > 0, k_a otherwise.
    #[inline(always)]
    pub fn lane_for_error<S: Simd<f64s = V>>(&self, simd: S, eta1: V) -> V {
        simd.select_f64s(
            simd.greater_than_f64s(eta1, simd.splat_f64s(0.0)),
            self.above,
            self.below,
        )
    }
}

impl<V: Copy> SlidingLaw<V> {
    /// The robust term v in each lane ([`SlidingLaw::robust_term`]), and the lanes whose error is
    /// outside the barrier (the barrier laws only; their v there is meaningless).
    #[inline(always)]
    pub fn lane_robust_term<S: Simd<f64s = V>>(&self, simd: S, e: &Errors<V>, barrier: &Barrier<V>) -> (V, S::m64s) {
        let Gains {
            kappa,
            l_delta,
            phi,
            k1,
            ..
        } = self.gains;
        let s = sgn(simd, e.sigma);
        let zero = simd.splat_f64s(0.0);
        // No lane outside: a mask false in every lane (0 < 0).
        let none = simd.less_than_f64s(zero, zero);
        match self.law {
            Law::Smc => (simd.mul_f64s(kappa, s), none),
            Law::SmcSat => (simd.mul_f64s(kappa, sat(simd, simd.div_f64s(e.sigma, phi))), none),
            Law::SuperTwisting => {
                let root = simd.sqrt_f64s(simd.abs_f64s(e.sigma));
                (
                    simd.sub_f64s(simd.mul_f64s(simd.mul_f64s(k1, root), s), self.twisting),
                    none,
                )
            }
            Law::Pid => (zero, none),
            Law::SmcBlf | Law::SmcBlfRate => {
                let k = barrier.lane_for_error(simd, e.eta1);
                let room = simd.sub_f64s(simd.mul_f64s(k, k), simd.mul_f64s(e.eta1, e.eta1));
                let outside = simd.less_than_or_equal_f64s(room, zero);
                let disturbance = match self.disturbance_term {
                    DisturbanceTerm::Linear => simd.mul_f64s(l_delta, e.sigma),
                    DisturbanceTerm::Sign => simd.mul_f64s(l_delta, s),
                };
                let eta1 = if self.signed_barrier_term {
                    e.eta1
                } else {
                    simd.abs_f64s(e.eta1)
                };
                let barrier_term = simd.div_f64s(simd.mul_f64s(e.eta1, e.sigma), room);
                let reaching = simd.mul_f64s(
                    kappa,
                    simd.sqrt_f64s(simd.abs_f64s(simd.mul_f64s(simd.splat_f64s(2.0), e.sigma))),
                );
                let error_term = simd.div_f64s(simd.mul_f64s(kappa, eta1), simd.sqrt_f64s(room));
                let switching = simd.add_f64s(simd.add_f64s(barrier_term, reaching), error_term);
                (simd.add_f64s(disturbance, simd.mul_f64s(switching, s)), outside)
            }
        }
    }

    /// u = (−λ η2 − f + ÿ_d − v − λ̇ η1) / g in each lane ([`SlidingLaw::input`]) for
    /// `[f, g, ÿ_d]`, and the lanes outside the barrier.
    #[inline(always)]
    pub fn lane_input<S: Simd<f64s = V>>(
        &self,
        simd: S,
        e: &Errors<V>,
        slope: &Slope<V>,
        [f, g, ddy_d]: [V; 3],
        barrier: &Barrier<V>,
    ) -> (V, S::m64s) {
        let (v, outside) = self.lane_robust_term(simd, e, barrier);
        let value = slope.lane_value(simd);
        let mut u = simd.mul_f64s(simd.neg_f64s(value), e.eta2);
        u = simd.add_f64s(simd.sub_f64s(u, f), ddy_d);
        u = simd.sub_f64s(simd.sub_f64s(u, v), simd.mul_f64s(slope.rate, e.eta1));
        (simd.div_f64s(u, g), outside)
    }
}
