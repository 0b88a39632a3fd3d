//! `law = "smc-blf"`: SMC with a barrier Lyapunov function (eq. 31), which keeps |η1| inside the
//! barrier k for |δ| ≤ L_δ.

use super::{Assumes, C1, C1_POSITIVE, GainSpec, KAPPA_POSITIVE, L_DELTA, L_DELTA_BOUND, LawKind, LawSpec};
use super::{SIGMA, Sliding, build_sliding};
use crate::channel::PerChannel;
use crate::control::{Barrier, DisturbanceTerm, Errors, Gains, Signal, SlidingLaw};
use crate::lanes::Real;

pub struct SmcBlf;

impl LawKind for SmcBlf {
    const SPEC: LawSpec = LawSpec {
        name: "smc-blf",
        summary: "v = L_δ σ (or L_δ sgn σ) + (η1 σ/(k² − η1²) + κ √|2σ| + κ |η1|/√(k² − η1²)) sgn σ (eq. 31): |η1| < k; σ reaches 0 within (√2/κ) √V0 (eq. 46)",
        gains: &[C1, KAPPA, L_DELTA],
        conditions: &[C1_POSITIVE, L_DELTA_BOUND, KAPPA_POSITIVE],
        signals: &[SIGMA, LYAPUNOV],
        assumes: Assumes::Bound,
        sliding: Some(Sliding {
            barrier: true,
            follows_barrier: false,
            closing_limit: true,
            integral: false,
        }),
        build: build_sliding,
    };

    #[inline(always)]
    fn robust_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, barrier: &Barrier<V>) -> (V, V::Mask) {
        barrier_term(law, e, barrier)
    }

    fn lyapunov(e: &Errors, barrier: &Barrier) -> f64 {
        lyapunov(e, barrier)
    }

    fn reaching_bound(gains: &Gains, e0: &Errors, barrier: &Barrier) -> Option<f64> {
        reaching_bound(gains, e0, barrier)
    }
}

/// κ as eq. 31 reads it: κ √(2|σ|) is an acceleration.
pub(super) const KAPPA: GainSpec = GainSpec {
    name: "kappa",
    unit: "(rad/s)^½/s or (m/s)^½/s",
    default: None,
    meaning: "the reaching gain κ",
    slot: |g| &mut g.sliding.kappa,
};

/// V = |σ| + ½ ln(k²/(k² − η1²)) has σ's units: its barrier term is a number, and eq. 46's
/// T ≤ (√2/κ) √V0 is in seconds with this law's κ only if V is in rad/s.
pub(super) const LYAPUNOV: Signal = Signal {
    name: "lyapunov",
    symbol: "V",
    units: PerChannel::new(["rad/s", "rad/s", "rad/s", "m/s"]),
};

/// Eq. 31's robust term with k the barrier on η1's side, on the law's own surface:
/// L_δ σ (or L_δ sgn σ) + (η1 σ/(k² − η1²) + κ √|2σ| + κ |η1|/√(k² − η1²)) sgn σ, and the lanes
/// whose error is outside the barrier (their v is meaningless).
#[inline(always)]
pub(super) fn barrier_term<V: Real>(law: &SlidingLaw<V>, e: &Errors<V>, barrier: &Barrier<V>) -> (V, V::Mask) {
    let Gains { kappa, l_delta, .. } = law.gains;
    let s = e.sigma.sgn();
    let zero = s.splat(0.0);
    let k = barrier.lane_for_error(e.eta1);
    let room = k * k - e.eta1 * e.eta1;
    let outside = room.less_or_equal(zero);
    let disturbance = match law.disturbance_term {
        DisturbanceTerm::Linear => l_delta * e.sigma,
        DisturbanceTerm::Sign => l_delta * s,
    };
    let eta1 = if law.signed_barrier_term { e.eta1 } else { e.eta1.abs() };
    let barrier_term = e.eta1 * e.sigma / room;
    let reaching = kappa * (e.sigma * 2.0).abs().sqrt();
    let error_term = kappa * eta1 / room.sqrt();
    (disturbance + (barrier_term + reaching + error_term) * s, outside)
}

/// Eqs. 33–35: V = |σ| + ½ ln(k²/(k² − η1²)), infinite outside the barrier.
pub(super) fn lyapunov(e: &Errors, barrier: &Barrier) -> f64 {
    e.sigma.abs() + barrier_potential(e.eta1, barrier)
}

/// Eq. 46: (√2/κ) √(|σ0| + ½ ln(k²/(k² − η10²))), s.
pub(super) fn reaching_bound(gains: &Gains, e0: &Errors, barrier: &Barrier) -> Option<f64> {
    Some(std::f64::consts::SQRT_2 / gains.kappa * (e0.sigma.abs() + barrier_potential(e0.eta1, barrier)).sqrt())
}

/// ½ ln(k² / (k² − η1²)), eq. 35, with k the barrier on η1's side; infinite outside it.
fn barrier_potential(eta1: f64, barrier: &Barrier) -> f64 {
    let k = barrier.for_error(eta1);
    let k2 = k * k;
    let room = k2 - eta1 * eta1;
    if room <= 0.0 {
        f64::INFINITY
    } else {
        0.5 * (k2 / room).ln()
    }
}
