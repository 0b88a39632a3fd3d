//! A campaign's runs stepped side by side in SIMD lanes, one run per lane (W = 1, 4 or 8 lanes,
//! chosen at run time by the CPU: [`width`]), by the one stepper every run goes through
//! (`sim::step`), and summarised in lanes where their figures are (`observe.rs`). A run's summary
//! is the one [`crate::simulate`] gives it alone, bit for bit, whatever its lane, its neighbours
//! and the width (tested).

mod observe;

use pulp::{Simd, WithSimd};

use crate::control::{DisturbanceTerm, Equations, Law};
use crate::lanes::MAX;
use crate::scenario::Scenario;
use crate::sim::step::{BuiltIn, Run, Stepper};
use crate::summary::{Summary, SummaryBuilder};
use observe::Kept;

/// The widest lanes this CPU has, found at run time, which [`simulate_all`] steps at: 8 with
/// AVX-512, 4 with AVX2, else 1. The widest are the fastest here (docs/performance.md, bench 8),
/// and every width gives the same bits.
pub fn width() -> usize {
    match pulp::Arch::new() {
        #[cfg(target_arch = "x86_64")]
        pulp::Arch::V4(_) => 8,
        #[cfg(target_arch = "x86_64")]
        pulp::Arch::V3(_) => 4,
        _ => 1,
    }
}

/// Whether every controller of `scenario` flies a built-in law, in lanes; any other (a user's,
/// Python's) is called per lane, inside the same stepper.
pub fn laws_in_lanes(scenario: &Scenario) -> bool {
    scenario.controllers.iter().all(|spec| BuiltIn::of(spec).is_some())
}

/// A controller's law in lanes, as runs that share lanes must have it alike: the law, its
/// disturbance term, its equations, and whether a safety filter filters it.
type LaneLawKey = (Law, DisturbanceTerm, Equations, bool);

/// What runs can share lanes: the same steps and number of controllers, and controller by
/// controller the same built-in law in lanes (or none).
fn key(scenario: &Scenario) -> (u64, u64, Vec<Option<LaneLawKey>>) {
    let laws = (scenario.controllers.iter())
        .map(|spec| {
            let filtered = spec.safety_filter.is_some();
            BuiltIn::of(spec).map(|law| {
                let (law, term, equations) = law.kind();
                (law, term, equations, filtered)
            })
        })
        .collect();
    (scenario.dt.to_bits(), scenario.steps, laws)
}

/// Every scenario's summary, in order, stepped side by side at [`width`] (consecutive runs that
/// can share lanes, `key`).
pub fn simulate_all(scenarios: &[&Scenario]) -> Vec<Summary> {
    // The lanes are there: `width` found them.
    simulate_all_at(scenarios, width()).unwrap_or_else(|| scenarios.iter().map(|s| crate::simulate(s)).collect())
}

/// [`simulate_all`] at `lanes` lanes (1, 4 with AVX2, 8 with AVX-512); none if this CPU lacks
/// them.
pub fn simulate_all_at(scenarios: &[&Scenario], lanes: usize) -> Option<Vec<Summary>> {
    if lanes > MAX {
        return None;
    }
    let mut summaries = Vec::with_capacity(scenarios.len());
    let mut pending: Vec<&Scenario> = Vec::new();
    for scenario in scenarios {
        if pending.first().is_some_and(|first| key(first) != key(scenario)) {
            summaries.extend(step(&pending, lanes)?);
            pending.clear();
        }
        pending.push(scenario);
        if pending.len() == lanes {
            summaries.extend(step(&pending, lanes)?);
            pending.clear();
        }
    }
    if !pending.is_empty() {
        summaries.extend(step(&pending, lanes)?);
    }
    Some(summaries)
}

/// Step up to `lanes` runs that can share lanes; a group short of `lanes` fills the rest with
/// copies of its last run, stepped and dropped.
fn step(group: &[&Scenario], lanes: usize) -> Option<Vec<Summary>> {
    let runs = Group {
        scenarios: (0..lanes).map(|lane| group[lane.min(group.len() - 1)]).collect(),
    };
    let summaries = match lanes {
        1 => Some(Simd::vectorize(pulp::Scalar::new(), runs)),
        #[cfg(target_arch = "x86_64")]
        4 => pulp::x86::V3::try_new().map(|simd| Simd::vectorize(simd, runs)),
        #[cfg(target_arch = "x86_64")]
        8 => pulp::x86::V4::try_new().map(|simd| Simd::vectorize(simd, runs)),
        _ => None,
    }?;
    Some(summaries.into_iter().take(group.len()).collect())
}

/// Runs that share lanes ([`key`]), one per lane.
struct Group<'a> {
    scenarios: Vec<&'a Scenario>,
}

impl WithSimd for Group<'_> {
    type Output = Vec<Summary>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Vec<Summary> {
        let runs = self.scenarios.iter().map(|s| Run::new(s)).collect();
        let mut summaries: Vec<SummaryBuilder> = self.scenarios.iter().map(|s| SummaryBuilder::new(s)).collect();
        let mut stepper = Stepper::new(simd, runs, false);
        let mut kept = Kept::new(&stepper, &summaries);
        stepper.sense();
        stepper.decide();
        loop {
            kept.observe(&mut stepper, &mut summaries);
            for run in stepper.runs.iter_mut().filter(|run| !run.done) {
                run.done = run.is_done();
            }
            if stepper.runs.iter().all(|run| run.done) {
                break;
            }
            stepper.integrate();
            stepper.sense();
            stepper.decide();
        }
        kept.into_summaries(&stepper, summaries)
    }
}
