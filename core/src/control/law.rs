//! The second-order sliding law, written once (eqs. 23, 24, 31) and applied to every channel.

use serde::Deserialize;

use crate::reference::ReferenceSample;

/// Which sliding law a controller uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Law {
    /// Conventional finite-time SMC, eq. 24: v = κ sgn σ.
    Smc,
    /// SMC with a barrier Lyapunov function, eq. 31.
    SmcBlf,
}

impl Law {
    pub fn name(self) -> &'static str {
        match self {
            Law::Smc => "smc",
            Law::SmcBlf => "smc-blf",
        }
    }
}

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

/// Gains of one channel's law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Sliding-surface slope c1 of σ = c1 η1 + η2, 1/s.
    pub c1: f64,
    /// Reaching gain κ, channel acceleration units (rad/s² or m/s²) for SMC.
    pub kappa: f64,
    /// Disturbance bound L_δ ≥ |δ|, channel acceleration units.
    pub l_delta: f64,
}

/// Tracking errors of one channel at one instant: η1 = y − y_d, η2 = ẏ − ẏ_d, σ = c1 η1 + η2.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Errors {
    pub eta1: f64,
    pub eta2: f64,
    pub sigma: f64,
}

impl Errors {
    pub fn new(y: f64, y_rate: f64, reference: &ReferenceSample, c1: f64) -> Self {
        let eta1 = y - reference.value;
        let eta2 = y_rate - reference.rate;
        Self {
            eta1,
            eta2,
            sigma: c1 * eta1 + eta2,
        }
    }
}

/// The barrier on the error η1 at one instant: k_a below the reference (η1 ≤ 0) and k_b above
/// it (η1 > 0), channel units. The paper's barrier is the symmetric constant h_b; bounds that
/// move give k_a(t) = y_d − y_lo and k_b(t) = y_hi − y_d.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Barrier {
    /// k_a, for η1 ≤ 0.
    pub below: f64,
    /// k_b, for η1 > 0.
    pub above: f64,
}

impl Barrier {
    /// The same barrier h on both sides.
    pub fn symmetric(h: f64) -> Self {
        Self { below: h, above: h }
    }

    /// k for an error η1: k_b when η1 > 0, k_a otherwise.
    pub fn for_error(&self, eta1: f64) -> f64 {
        if eta1 > 0.0 { self.above } else { self.below }
    }
}

/// The error left the region where the barrier law is defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideBarrier {
    pub eta1: f64,
    pub barrier: f64,
}

/// sgn with sgn(0) = 0 (docs/model.md), unlike `f64::signum`.
pub fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// One channel's sliding law: u = (−c1 η2 − f + ÿ_d − v) / g, which makes σ̇ = −v + δ. The
/// barrier (SMC-BLF only) is given with each sample, as it may move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingLaw {
    pub law: Law,
    pub gains: Gains,
    pub disturbance_term: DisturbanceTerm,
    /// Reproduce the printed eq. 31's signed η1 in the barrier term (docs/model.md, item 4).
    pub signed_barrier_term: bool,
}

impl SlidingLaw {
    /// The robust term v: κ sgn σ for SMC; for SMC-BLF, with k the barrier on η1's side,
    /// L_δ σ (or L_δ sgn σ) + (η1 σ/(k² − η1²) + κ √|2σ| + κ |η1|/√(k² − η1²)) sgn σ.
    pub fn robust_term(&self, e: &Errors, barrier: &Barrier) -> Result<f64, OutsideBarrier> {
        let Gains { kappa, l_delta, .. } = self.gains;
        let s = sgn(e.sigma);
        match self.law {
            Law::Smc => Ok(kappa * s),
            Law::SmcBlf => {
                let k = barrier.for_error(e.eta1);
                let room = k * k - e.eta1 * e.eta1;
                if room <= 0.0 {
                    return Err(OutsideBarrier {
                        eta1: e.eta1,
                        barrier: k,
                    });
                }
                let disturbance = match self.disturbance_term {
                    DisturbanceTerm::Linear => l_delta * e.sigma,
                    DisturbanceTerm::Sign => l_delta * s,
                };
                let eta1 = if self.signed_barrier_term { e.eta1 } else { e.eta1.abs() };
                let switching =
                    e.eta1 * e.sigma / room + kappa * (2.0 * e.sigma).abs().sqrt() + kappa * eta1 / room.sqrt();
                Ok(disturbance + switching * s)
            }
        }
    }

    /// The control input for drift `f`, input gain `g` and reference acceleration `ddy_d`.
    pub fn input(&self, e: &Errors, f: f64, g: f64, ddy_d: f64, barrier: &Barrier) -> Result<f64, OutsideBarrier> {
        Ok((-self.gains.c1 * e.eta2 - f + ddy_d - self.robust_term(e, barrier)?) / g)
    }

    /// The Lyapunov function of the law's proof: σ²/2 for SMC (eq. 26), eq. 33–35 for SMC-BLF.
    /// Infinite outside the barrier.
    pub fn lyapunov(&self, e: &Errors, barrier: &Barrier) -> f64 {
        match self.law {
            Law::Smc => 0.5 * e.sigma * e.sigma,
            Law::SmcBlf => e.sigma.abs() + barrier_potential(e.eta1, barrier),
        }
    }

    /// The theorem's bound on the time to reach σ = 0 from `e0`, s: eq. 30 as docs/model.md states it
    /// for SMC, √2|σ0|/(κ − L_δ); eq. 46 for SMC-BLF, (√2/κ) √(|σ0| + ½ ln(k²/(k² − η10²))).
    pub fn reaching_bound(&self, e0: &Errors, barrier: &Barrier) -> f64 {
        let Gains { kappa, l_delta, .. } = self.gains;
        match self.law {
            Law::Smc => std::f64::consts::SQRT_2 * e0.sigma.abs() / (kappa - l_delta),
            Law::SmcBlf => {
                std::f64::consts::SQRT_2 / kappa * (e0.sigma.abs() + barrier_potential(e0.eta1, barrier)).sqrt()
            }
        }
    }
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
