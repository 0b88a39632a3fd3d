//! The second-order sliding law, written once (eqs. 23, 24, 31) and applied to every channel.

use serde::Deserialize;

use super::{Corridor, Law};
use crate::lanes::Real;
use crate::reference::ReferenceSample;

/// How the SMC-BLF law dominates the disturbance (docs/model.md, item 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceTerm {
    /// −L_δ σ, as printed in eq. 31: ultimate boundedness, smooth input. The default.
    #[default]
    Linear,
    /// −L_δ sgn σ: dominates |δ| ≤ L_δ everywhere, so the proof of Theorem 2 goes through.
    Sign,
}

/// Gains of one channel's sliding law: the paper's c1, κ, L_δ, and the parameters of the laws
/// that extend it (each law reads the ones it needs). `V`: one run's `f64`, or W runs' lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<V = f64> {
    /// Sliding-surface slope c1 of σ = c1 η1 + η2, 1/s.
    pub c1: V,
    /// Reaching gain κ, channel acceleration units (rad/s² or m/s²) for SMC.
    pub kappa: V,
    /// Disturbance bound L_δ ≥ |δ|, channel acceleration units.
    pub l_delta: V,
    /// smc-sat's boundary-layer width φ on σ, channel rate units (rad/s or m/s).
    pub phi: V,
    /// super-twisting's k1 on |σ|^½ sgn σ, (channel rate units)^½/s.
    pub k1: V,
    /// super-twisting's k2 on sgn σ in ẇ, channel acceleration units per s (rad/s³ or m/s³).
    pub k2: V,
    /// super-twisting's bound L ≥ |δ̇| on the disturbance's rate, rad/s³ or m/s³.
    pub l_rate: V,
    /// smc-blf-rate's floor β > 0 under k̄², 1/s²: k̄ ≥ √β keeps k̄ smooth (its rate divides by it).
    pub beta: V,
}

impl Gains {
    /// φ, rad/s or m/s: with κ = 5 and L_δ = 1, |σ| ends within 0.02 and |η1| within 0.01.
    pub const DEFAULT_PHI: f64 = 0.1;
    /// L, rad/s³ or m/s³: the paper's δ = sin t has |δ̇| ≤ 1.
    pub const DEFAULT_L_RATE: f64 = 1.0;
    /// k2 = 4 L: above L with room for sampling (Levant 1998: k2 > L).
    pub const DEFAULT_K2: f64 = 4.0;
    /// k1 = 3: k1² = 9 ≥ 4 L (k2 + L)/(k2 − L) = 20/3 (Levant 1998).
    pub const DEFAULT_K1: f64 = 3.0;
    /// β = 1 1/s²: where the barrier is still k̄ = 1 1/s, half the paper's c1 = 2 (a modestly
    /// steeper surface), and k̄ ≥ 1 keeps k̄̇, which divides by it, well conditioned.
    pub const DEFAULT_BETA: f64 = 1.0;

    /// The paper's three gains, with the other laws' parameters at their defaults.
    pub const fn paper(c1: f64, kappa: f64, l_delta: f64) -> Self {
        Self {
            c1,
            kappa,
            l_delta,
            phi: Self::DEFAULT_PHI,
            k1: Self::DEFAULT_K1,
            k2: Self::DEFAULT_K2,
            l_rate: Self::DEFAULT_L_RATE,
            beta: Self::DEFAULT_BETA,
        }
    }
}

/// Tracking errors of one channel at one instant: η1 = y − y_d, η2 = ẏ − ẏ_d, σ = λ η1 + η2
/// with the surface's slope λ (c1, or c1 + k̄ for smc-blf-rate).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Errors<V = f64> {
    pub eta1: V,
    pub eta2: V,
    pub sigma: V,
}

impl Errors {
    /// The errors on the surface of slope `slope` (1/s): [`Slope::value`].
    pub fn new(y: f64, y_rate: f64, reference: &ReferenceSample, slope: f64) -> Self {
        Self::lanes([y, y_rate], [reference.value, reference.rate], slope)
    }
}

/// A sliding surface σ = (c1 + k̄) η1 + η2. k̄ = 0 but for smc-blf-rate, whose
/// k̄ = √((k̇_a/k_a)² + (k̇_b/k_b)² + β) follows the barrier, so that on σ = 0
/// d/dt(η1/k) = −(c1 + k̄ + k̇/k)(η1/k) with c1 + k̄ + k̇/k ≥ c1 on both sides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// 1/s.
    pub c1: f64,
    /// smc-blf-rate's β, 1/s²; none for a surface of constant slope c1.
    pub beta: Option<f64>,
}

/// A surface's slope at one instant: c1 + k̄, 1/s, and its rate k̄̇, 1/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slope<V = f64> {
    /// 1/s.
    pub c1: V,
    /// k̄, 1/s.
    pub compensation: V,
    /// k̄̇, 1/s².
    pub rate: V,
}

impl Slope {
    /// c1 + k̄, 1/s (exactly c1 for a constant surface).
    pub fn value(&self) -> f64 {
        self.lane_value()
    }
}

impl Surface {
    /// The slope where the barrier is `corridor`'s. k̄ uses both sides' k̇/k, so it does not switch
    /// with the sign of η1; k̄̇ = Σ (k̇/k)(k̈/k − (k̇/k)²)/k̄ from the barrier's analytic derivatives.
    pub fn slope(&self, corridor: &Corridor) -> Slope {
        let Some(beta) = self.beta else {
            return Slope {
                c1: self.c1,
                compensation: 0.0,
                rate: 0.0,
            };
        };
        let (k, rate, acceleration) = (corridor.barrier, corridor.rate.barrier, corridor.acceleration.barrier);
        Slope::following(self.c1, beta, &[k, rate, acceleration])
    }
}

impl<V: Real> Slope<V> {
    /// smc-blf-rate's slope in each lane, for c1 (1/s), β (1/s²) and the barrier `[k, k̇, k̈]`.
    #[inline(always)]
    pub fn following(c1: V, beta: V, [k, rate, acceleration]: &[Barrier<V>; 3]) -> Self {
        let (qa, qb) = (rate.below / k.below, rate.above / k.above);
        let compensation = (qa * qa + qb * qb + beta).sqrt();
        let change = qa * (acceleration.below / k.below - qa * qa) + qb * (acceleration.above / k.above - qb * qb);
        Slope {
            c1,
            compensation,
            rate: change / compensation,
        }
    }
}

/// The barrier on the error η1 at one instant: k_a below the reference (η1 ≤ 0) and k_b above
/// it (η1 > 0), channel units. The paper's barrier is the symmetric constant h_b; bounds that
/// move give k_a(t) = y_d − y_lo and k_b(t) = y_hi − y_d.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Barrier<V = f64> {
    /// k_a, for η1 ≤ 0.
    pub below: V,
    /// k_b, for η1 > 0.
    pub above: V,
}

impl Barrier {
    /// The same barrier h on both sides.
    pub fn symmetric(h: f64) -> Self {
        Self { below: h, above: h }
    }

    /// k for an error η1: k_b when η1 > 0, k_a otherwise.
    pub fn for_error(&self, eta1: f64) -> f64 {
        self.lane_for_error(eta1)
    }
}

/// The error left the region where the barrier law is defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideBarrier {
    pub eta1: f64,
    pub barrier: f64,
}

impl OutsideBarrier {
    /// The error `eta1` outside `barrier` (its side's k).
    pub fn at(eta1: f64, barrier: &Barrier) -> Self {
        Self {
            eta1,
            barrier: barrier.for_error(eta1),
        }
    }
}

/// `value`, or the barrier `e` left where `outside`.
fn inside(value: f64, outside: bool, e: &Errors, barrier: &Barrier) -> Result<f64, OutsideBarrier> {
    if outside {
        Err(OutsideBarrier::at(e.eta1, barrier))
    } else {
        Ok(value)
    }
}

/// sgn with sgn(0) = 0 (docs/model.md), unlike `f64::signum`.
pub fn sgn(v: f64) -> f64 {
    Real::sgn(v)
}

/// sat(x): x clamped to [−1, 1].
pub fn sat(x: f64) -> f64 {
    Real::sat(x)
}

/// One channel's sliding law: u = (−λ η2 − λ̇ η1 − f + ÿ_d − v) / g with the surface's slope
/// λ = c1 + k̄ (λ̇ = k̄̇; both c1 and 0 but for smc-blf-rate), which makes σ̇ = −v + δ. The barrier
/// (the barrier laws only) is given with each sample, as it may move; so is super-twisting's
/// integral term w, which the controller keeps as state.
/// `V`: one run's `f64`, or W runs' lanes ([`super::lanes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingLaw<V = f64> {
    pub law: Law,
    pub gains: Gains<V>,
    pub disturbance_term: DisturbanceTerm,
    /// Reproduce the printed eq. 31's signed η1 in the barrier term (docs/model.md, item 4).
    pub signed_barrier_term: bool,
    /// Super-twisting's w at this sample, channel acceleration units (unused by the others).
    pub twisting: V,
}

impl SlidingLaw {
    /// `law` with `gains` as a scenario file's controller has it by default: the linear
    /// disturbance term, the corrected equations, super-twisting's w = 0.
    pub fn new(law: Law, gains: Gains) -> Self {
        Self {
            law,
            gains,
            disturbance_term: DisturbanceTerm::Linear,
            signed_barrier_term: false,
            twisting: 0.0,
        }
    }

    /// The robust term v, as the law's file writes it (`control/laws/`): κ sgn σ for SMC, eq. 31's
    /// for SMC-BLF, and so on.
    pub fn robust_term(&self, e: &Errors, barrier: &Barrier) -> Result<f64, OutsideBarrier> {
        let (v, outside) = self.lane_robust_term(e, barrier);
        inside(v, outside, e, barrier)
    }

    /// The surface this law slides on.
    pub fn surface(&self) -> Surface {
        Surface {
            c1: self.gains.c1,
            beta: self.law.follows_barrier().then_some(self.gains.beta),
        }
    }

    /// The control input for errors `e` on the surface of slope `slope` (this law's, at this
    /// sample), drift `f`, input gain `g` and reference acceleration `ddy_d`.
    pub fn input(
        &self,
        e: &Errors,
        slope: &Slope,
        f: f64,
        g: f64,
        ddy_d: f64,
        barrier: &Barrier,
    ) -> Result<f64, OutsideBarrier> {
        let (u, outside) = self.lane_input(e, slope, [f, g, ddy_d], barrier);
        inside(u, outside, e, barrier)
    }

    /// The Lyapunov function of the law's proof (σ²/2 but for the barrier laws, whose V is
    /// infinite outside the barrier; σ²/2 for `pid`, which has no proof of this kind).
    pub fn lyapunov(&self, e: &Errors, barrier: &Barrier) -> f64 {
        self.law.lyapunov(e, barrier)
    }

    /// The law's theorem's bound on the time to reach σ = 0 from `e0`, s, if it states one (each
    /// law's file says which).
    pub fn reaching_bound(&self, e0: &Errors, barrier: &Barrier) -> Option<f64> {
        self.law.reaching_bound(&self.gains, e0, barrier)
    }
}
