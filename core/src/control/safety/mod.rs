//! A control barrier function (CBF) safety filter that sits between any controller and its
//! rotors: at each control sample, the least change to the nominal command that keeps every
//! channel's output inside its bounds, for any |δ| ≤ L_δ and within the rotors' limits, solved as
//! a small QP by Clarabel (docs/safety-filter.md derives it).
//!
//! Each channel is ÿ = f + g u + δ, so each bound gives h of relative degree 2: h_hi = y_hi − y
//! and h_lo = y − y_lo. The high-order CBF ψ1 = ḣ + α1 h, ψ̇1 + α2 ψ1 ≥ 0 is, for the worst δ,
//! linear in the channel's acceleration a = g u:
//!   upper: a ≤ ÿ_hi − f − L_δ + (α1 + α2)(ẏ_hi − ẏ) + α1 α2 (y_hi − y),
//!   lower: a ≥ ÿ_lo − f + L_δ − (α1 + α2)(ẏ − ẏ_lo) − α1 α2 (y − y_lo).
//! The rotors couple the channels: Ω² = M⁻¹ u must stay within [Ω_min², Ω_max²], which is why
//! the QP is over all four inputs at once.

mod qp;

use super::{Corridor, Observation};
use crate::channel::{Channel, PerChannel};
use crate::motors::Motors;
use crate::plant::{Inputs, Vehicle};
use crate::reference::ReferenceSample;

/// A high-order CBF filter's parameters: `safety_filter = { kind = "cbf", … }` on a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cbf {
    /// α1 of ψ1 = ḣ + α1 h, 1/s: the filter guarantees y stays inside if ψ1(0) ≥ 0, i.e.
    /// α1 ≥ −ḣ(0)/h(0) on every side (the scenario check enforces it).
    pub alpha1: f64,
    /// α2 of ψ̇1 + α2 ψ1 ≥ 0, 1/s: larger lets the nominal command act nearer the bound.
    pub alpha2: f64,
    /// Per channel, the bound L_δ ≥ |δ| the filter is robust to, channel acceleration units.
    pub l_delta: PerChannel<f64>,
}

impl Cbf {
    /// α1 = 20 1/s: the paper's initial state is 0.1 from the bound and closing at up to 1.5 per
    /// s on roll, pitch and altitude (1.3 rad/s on yaw), so ψ1(0) ≥ 0 needs α1 ≥ 15.
    pub const DEFAULT_ALPHA1: f64 = 20.0;
    /// α2 = 100 1/s: at t = 0 on the paper's state the filter then asks for no more than the
    /// rotors give at hover thrust (docs/safety-filter.md works it out).
    pub const DEFAULT_ALPHA2: f64 = 100.0;

    /// ψ1 = ḣ + α1 h of `h` and its rate `h_rate`.
    pub fn psi1(&self, h: f64, h_rate: f64) -> f64 {
        h_rate + self.alpha1 * h
    }
}

/// Where the filter keeps a channel's output, as (lower, upper) with their rates and
/// accelerations: the bounds, or for a controller that needs its error inside the barrier
/// ([`super::Controller::needs_barrier`]) the barrier around the reference, y_d − k_a and
/// y_d + k_b, which the scenario checks keep inside the bounds.
pub fn band(reference: &ReferenceSample, corridor: &Corridor, barrier: bool) -> [ReferenceSample; 2] {
    let edge = |value: f64, rate: f64, acceleration: f64| ReferenceSample {
        value,
        rate,
        acceleration,
    };
    let (r, v, a) = (&corridor.rate, corridor.barrier, &corridor.acceleration);
    if barrier {
        [
            edge(
                reference.value - v.below,
                reference.rate - r.barrier.below,
                reference.acceleration - a.barrier.below,
            ),
            edge(
                reference.value + v.above,
                reference.rate + r.barrier.above,
                reference.acceleration + a.barrier.above,
            ),
        ]
    } else {
        [
            edge(corridor.lower, r.lower, a.lower),
            edge(corridor.upper, r.upper, a.upper),
        ]
    }
}

/// A slack's cost per unit of violated barrier condition: large enough that no slack is used
/// while the conditions can all be met (an exact penalty), channel acceleration units⁻¹.
const SLACK_COST: f64 = 1e6;
/// A slack above this (channel acceleration units) means the conditions could not all be met.
const INFEASIBLE_SLACK: f64 = 1e-6;

/// What the filter did at one sample, and its running totals: what the recording and the summary
/// show of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Filtering {
    /// The controller's own command this sample.
    pub nominal: Inputs,
    /// h_lo = y − y_lo and h_hi = y_hi − y per channel, as the filter saw y, channel units (with
    /// y_lo, y_hi the barrier's edges for a controller that needs its barrier: see [`band`]).
    pub barrier_functions: PerChannel<[f64; 2]>,
    /// No input met every barrier condition this sample.
    pub infeasible: bool,
    pub totals: FilterTotals,
}

/// A filter's counts over a run so far.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilterTotals {
    /// Control samples filtered.
    pub samples: u64,
    /// Samples at which the command differs from the nominal one.
    pub changed: u64,
    /// Samples at which no input met every barrier condition: the least-violating input of the
    /// relaxed QP was applied.
    pub infeasible: u64,
    /// Per channel, Σ |u − u_nom| over the changed samples, input units (N·m, or N for U1).
    pub change: PerChannel<f64>,
}

/// A CBF filter flying with one controller.
#[derive(Debug, Clone)]
pub struct SafetyFilter {
    cbf: Cbf,
    /// Keep y inside the barrier rather than the bounds (see [`band`]).
    barrier: bool,
    /// Ω_min² and Ω_max², rad²/s² (none: no upper limit).
    rotor_range: (f64, Option<f64>),
    totals: FilterTotals,
    /// The QP's buffers and the solver kept for them, made at the first sample that solves.
    qp: qp::Qp,
}

impl SafetyFilter {
    /// A filter for a vehicle with rotors `motors`; `barrier`: its controller needs the error
    /// inside the barrier.
    pub fn new(cbf: Cbf, motors: &Motors, barrier: bool) -> Self {
        Self {
            cbf,
            barrier,
            rotor_range: (motors.min_speed.powi(2), motors.max_speed.map(|w| w * w)),
            totals: FilterTotals::default(),
            qp: qp::Qp::default(),
        }
    }

    /// The filter's counts over the run so far.
    pub fn totals(&self) -> FilterTotals {
        self.totals
    }

    /// The command to fly instead of `nominal`, and what the filter did.
    pub fn filter(&mut self, o: &Observation, nominal: Inputs) -> (Inputs, Filtering) {
        let bands = PerChannel::from_fn(|c| band(&o.references[c], &o.corridors[c], self.barrier));
        let problem = Problem::new(&self.cbf, self.rotor_range, o, &bands, &nominal);
        let (command, infeasible) = match &problem {
            Some(p) if p.admits(&p.nominal) => (nominal, false),
            Some(p) => match self.qp.solve(p) {
                Some((accelerations, violation)) => (p.inputs(&accelerations), violation > INFEASIBLE_SLACK),
                None => (nominal, true),
            },
            // A vanishing input gain: no input moves that channel, so nothing can be filtered.
            None => (nominal, true),
        };
        let totals = &mut self.totals;
        totals.samples += 1;
        totals.infeasible += u64::from(infeasible);
        if command != nominal {
            totals.changed += 1;
            for channel in Channel::ALL {
                totals.change[channel] += (command.channel(channel) - nominal.channel(channel)).abs();
            }
        }
        let barrier_functions = PerChannel::from_fn(|c| {
            let (y, [lower, upper]) = (o.state.output(c), &bands[c]);
            [y - lower.value, upper.value - y]
        });
        let filtering = Filtering {
            nominal,
            barrier_functions,
            infeasible,
            totals: *totals,
        };
        (command, filtering)
    }
}

/// One sample's QP over the channel accelerations a = g u (so that every channel's conditions
/// are bounds, and all four weigh alike), with a slack on each barrier condition.
struct Problem {
    /// Per channel, g of a = g u.
    input_gains: [f64; 4],
    nominal: [f64; 4],
    /// Per channel, a ≤ upper[c] and a ≥ lower[c] for the barriers.
    upper: [f64; 4],
    lower: [f64; 4],
    /// Ω_k² = Σ_c rotors[k][c] a_c.
    rotors: [[f64; 4]; 4],
    rotor_range: (f64, Option<f64>),
}

/// Column c of M⁻¹ of `model`, scaled by 1/g_c (`input_gains`): the rotors' Ω² per unit of
/// channel acceleration, as rows Ω_k² = Σ_c rotors[k][c] a_c.
fn rotor_rows(model: &Vehicle, input_gains: &[f64; 4]) -> [[f64; 4]; 4] {
    let mut rotors = [[0.0; 4]; 4];
    for (j, c) in Channel::ALL.into_iter().enumerate() {
        let mut unit = Inputs::zeros();
        unit.set_channel(c, 1.0 / input_gains[j]);
        let column = model.rotor_speeds_squared(&unit);
        for (row, value) in rotors.iter_mut().zip(column) {
            row[j] = value;
        }
    }
    rotors
}

impl Problem {
    /// None if a channel's input gain vanishes (or is not finite).
    fn new(
        cbf: &Cbf,
        rotor_range: (f64, Option<f64>),
        o: &Observation,
        bands: &PerChannel<[ReferenceSample; 2]>,
        nominal: &Inputs,
    ) -> Option<Self> {
        let input_gains = Channel::ALL.map(|c| o.coefficients.input_gain(c, o.attitude));
        if input_gains.iter().any(|g| *g == 0.0 || !g.is_finite()) {
            return None;
        }
        let (a1, a2) = (cbf.alpha1, cbf.alpha2);
        let mut upper = [0.0; 4];
        let mut lower = [0.0; 4];
        for (k, c) in Channel::ALL.into_iter().enumerate() {
            let (y, rate, [lo, hi]) = (o.state.output(c), o.state.rate(c), &bands[c]);
            let f = o.coefficients.drift(c, o.state, o.omega_r);
            let l = cbf.l_delta[c];
            let (h_hi, h_hi_rate) = (hi.value - y, hi.rate - rate);
            let (h_lo, h_lo_rate) = (y - lo.value, rate - lo.rate);
            upper[k] = hi.acceleration - f - l + (a1 + a2) * h_hi_rate + a1 * a2 * h_hi;
            lower[k] = lo.acceleration - f + l - (a1 + a2) * h_lo_rate - a1 * a2 * h_lo;
        }
        Some(Self {
            input_gains,
            nominal: std::array::from_fn(|j| input_gains[j] * nominal.channel(Channel::ALL[j])),
            upper,
            lower,
            rotors: rotor_rows(o.model, &input_gains),
            rotor_range,
        })
    }

    fn squared(&self, a: &[f64; 4]) -> [f64; 4] {
        self.rotors.map(|row| (0..4).map(|j| row[j] * a[j]).sum())
    }

    /// Whether accelerations `a` meet every barrier condition and the rotors' limits.
    fn admits(&self, a: &[f64; 4]) -> bool {
        let (min, max) = self.rotor_range;
        let barriers = (0..4).all(|j| a[j] <= self.upper[j] && a[j] >= self.lower[j]);
        barriers
            && self
                .squared(a)
                .iter()
                .all(|&s| s >= min && max.is_none_or(|max| s <= max))
    }

    /// The inputs that give accelerations `a`.
    fn inputs(&self, a: &[f64; 4]) -> Inputs {
        let mut u = Inputs::zeros();
        for (j, c) in Channel::ALL.into_iter().enumerate() {
            u.set_channel(c, a[j] / self.input_gains[j]);
        }
        u
    }
}
