//! Runs stepped side by side in SIMD lanes, one run per lane (W = 1, 4 or 8 lanes, chosen at run
//! time by the CPU: [`width`]). In each instruction, W runs' states and checks, attitude, sliding
//! laws, plant and RK4 steps, references and fixed corridors, disturbances, exact rotors and
//! summary figures. What stays per run (rotors that lag or are noisy, sensors, the noise drawn
//! from each run's streams, other references, moving corridors, a fault's record) is the scalar
//! path's own code. A run's summary is the one [`crate::simulate`] gives it alone, bit for bit,
//! whatever its lane, its neighbours and the width (tested).
//!
//! The lanes cover SMC and SMC-BLF with every realism option ([`covers`]); any other run is
//! simulated alone.

mod channels;
mod decide;
mod disturbances;
mod group;
mod integrate;
mod observe;
mod rotors;
mod run;
mod sense;
mod vectors;

use pulp::Simd;

use crate::control::{Equations, Law};
use crate::scenario::Scenario;
use crate::summary::Summary;
use group::Group;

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

/// Whether the lanes step `scenario`: every controller SMC or SMC-BLF with the corrected
/// equations and no safety filter, and no `[position]`. Rotors, sensors, model mismatch, the
/// control rate, moving constraints, every reference and disturbance are covered.
pub fn covers(scenario: &Scenario) -> bool {
    scenario.position.is_none()
        && scenario.controllers.iter().all(|spec| {
            spec.safety_filter.is_none()
                && spec
                    .design
                    .sliding()
                    .is_some_and(|s| matches!(s.law, Law::Smc | Law::SmcBlf) && s.equations == Equations::Corrected)
        })
}

/// What runs can share lanes: the same steps, and the same laws in the same order.
fn key(scenario: &Scenario) -> (u64, u64, Vec<(Law, crate::control::DisturbanceTerm)>) {
    let laws = scenario
        .controllers
        .iter()
        .filter_map(|spec| spec.design.sliding().map(|s| (s.law, s.disturbance_term)))
        .collect();
    (scenario.dt.to_bits(), scenario.steps, laws)
}

/// Every scenario's summary, in order: those the lanes cover stepped side by side at [`width`]
/// (consecutive runs that can share lanes), the others alone.
pub fn simulate_all(scenarios: &[&Scenario]) -> Vec<Summary> {
    // The lanes are there: `width` found them.
    simulate_all_at(scenarios, width()).unwrap_or_else(|| scenarios.iter().map(|s| crate::simulate(s)).collect())
}

/// [`simulate_all`] at `lanes` lanes (1, 4 with AVX2, 8 with AVX-512); none if this CPU lacks
/// them.
pub fn simulate_all_at(scenarios: &[&Scenario], lanes: usize) -> Option<Vec<Summary>> {
    let mut summaries: Vec<Option<Summary>> = vec![None; scenarios.len()];
    let mut pending: Vec<usize> = Vec::new();
    let flush = |pending: &mut Vec<usize>, summaries: &mut Vec<Option<Summary>>| -> Option<()> {
        if pending.is_empty() {
            return Some(());
        }
        let group: Vec<&Scenario> = pending.iter().map(|&i| scenarios[i]).collect();
        for (i, summary) in pending.drain(..).zip(step(&group, lanes)?) {
            summaries[i] = Some(summary);
        }
        Some(())
    };
    for (i, scenario) in scenarios.iter().enumerate() {
        if !covers(scenario) {
            summaries[i] = Some(crate::simulate(scenario));
            continue;
        }
        if pending
            .first()
            .is_some_and(|&first| key(scenarios[first]) != key(scenario))
        {
            flush(&mut pending, &mut summaries)?;
        }
        pending.push(i);
        if pending.len() == lanes {
            flush(&mut pending, &mut summaries)?;
        }
    }
    flush(&mut pending, &mut summaries)?;
    summaries.into_iter().collect()
}

/// Step up to `lanes` runs that can share lanes; a group short of `lanes` fills the rest with
/// copies of its last run, stepped and dropped.
fn step(group: &[&Scenario], lanes: usize) -> Option<Vec<Summary>> {
    let run = Group::new(group, lanes);
    let summaries = match lanes {
        1 => Some(Simd::vectorize(pulp::Scalar::new(), run)),
        #[cfg(target_arch = "x86_64")]
        4 => pulp::x86::V3::try_new().map(|simd| Simd::vectorize(simd, run)),
        #[cfg(target_arch = "x86_64")]
        8 => pulp::x86::V4::try_new().map(|simd| Simd::vectorize(simd, run)),
        _ => None,
    }?;
    Some(summaries.into_iter().take(group.len()).collect())
}
