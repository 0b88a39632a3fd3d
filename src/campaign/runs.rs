//! One run of a campaign: its values, drawn from (campaign seed, run index) only, written into
//! the base scenario, validated and simulated.

use std::ops::Range;
use std::path::Path;

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};
use toml_edit::DocumentMut;

use super::distribution::Distribution;
use super::spec::Campaign;
use crate::runs;
use crate::scenario::Scenario;
use crate::scenario::fields;
use crate::simulate;
use crate::summary::Summary;

/// What one run is: its index, the seed of its scenario's noise, and one value per column.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    pub index: u64,
    pub seed: u64,
    pub values: Vec<f64>,
}

/// A run's result: its summary, or why its scenario was rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub spec: RunSpec,
    pub outcome: Result<Summary, String>,
}

/// Draws of a truncated normal before giving up and taking the nearer bound (a support that far
/// in the tail is a campaign that wants a uniform).
const NORMAL_TRIES: usize = 10_000;

impl Campaign {
    /// The values of run `index`: its grid cell from `index / runs`, its random draws from the
    /// ChaCha stream `index` of the campaign's seed. Nothing else enters, so a run is the same
    /// whatever the thread, the shard or the order it runs in.
    pub fn run_spec(&self, index: u64) -> RunSpec {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index);
        // TOML integers are signed 64-bit.
        let seed = rng.next_u64() >> 1;
        let mut cell = index / self.runs;
        // Grid axes in file order, the last varying fastest.
        let mut grid_positions = Vec::new();
        for variation in self.variations.iter().rev() {
            if let Distribution::Grid(values) = &variation.distribution {
                for _ in &variation.targets {
                    let n = values.len() as u64;
                    grid_positions.push((cell % n) as usize);
                    cell /= n;
                }
            }
        }
        let mut values = Vec::new();
        for variation in &self.variations {
            for _ in &variation.targets {
                values.push(match &variation.distribution {
                    Distribution::Uniform { lo, hi } => rng.random_range(*lo..=*hi),
                    Distribution::LogUniform { lo, hi } => rng.random_range(lo.ln()..=hi.ln()).exp(),
                    Distribution::Normal { mean, std, lo, hi } => truncated_normal(&mut rng, *mean, *std, *lo, *hi),
                    Distribution::Choose(options) => options[rng.random_range(0..options.len())],
                    Distribution::Grid(values) => values[grid_positions.pop().unwrap_or(0)],
                });
            }
        }
        RunSpec { index, seed, values }
    }

    /// The base scenario's document with the run's seed and values written in.
    pub fn scenario_document(&self, spec: &RunSpec) -> DocumentMut {
        let mut document: DocumentMut = self.base_document.clone();
        document.insert("seed", toml_edit::value(spec.seed as i64));
        let targets = self.variations.iter().flat_map(|v| &v.targets);
        for (target, value) in targets.zip(&spec.values) {
            // Each target was set into this same document when the campaign was validated.
            fields::set(&mut document, target, *value)
                .unwrap_or_else(|e| unreachable!("a validated target has a place in the base: {e}"));
        }
        document
    }

    /// The run as an ordinary scenario file's text (what `--keep-worst` writes).
    pub fn scenario_text(&self, spec: &RunSpec) -> String {
        self.scenario_document(spec).to_string()
    }

    /// Validate and simulate run `index`: its document is validated as it is, never written out
    /// as text and parsed again.
    pub fn simulate(&self, index: u64) -> RunResult {
        let spec = self.run_spec(index);
        let outcome = self.scenario(&spec).map(|scenario| simulate(&scenario));
        RunResult { spec, outcome }
    }

    /// Runs `indices`, the runs SIMD lanes cover stepped side by side
    /// ([`quadviz_core::runs`]): each result the one [`Self::simulate`] gives it alone.
    pub fn simulate_many(&self, indices: Range<u64>) -> Vec<RunResult> {
        let runs: Vec<(RunSpec, Result<Scenario, String>)> = indices
            .map(|index| {
                let spec = self.run_spec(index);
                let scenario = self.scenario(&spec);
                (spec, scenario)
            })
            .collect();
        let valid: Vec<&Scenario> = runs.iter().filter_map(|(_, s)| s.as_ref().ok()).collect();
        let mut summaries = runs::simulate_all(&valid).into_iter();
        runs.into_iter()
            .map(|(spec, scenario)| RunResult {
                spec,
                outcome: scenario.and_then(|_| summaries.next().ok_or_else(|| "no summary".to_owned())),
            })
            .collect()
    }

    /// Run `spec`'s scenario, validated, or why it was rejected.
    fn scenario(&self, spec: &RunSpec) -> Result<Scenario, String> {
        let file = format!("{} run {}", self.name, spec.index);
        Scenario::from_document(self.scenario_document(spec), Path::new(&file)).map_err(|e| match e.diagnostic() {
            Some(d) => format!("`{}`: {}", d.field, d.message),
            None => e.to_string(),
        })
    }
}

fn truncated_normal(rng: &mut ChaCha8Rng, mean: f64, std: f64, lo: f64, hi: f64) -> f64 {
    // The campaign checked std > 0 and a finite mean.
    let normal = Normal::new(mean, std).unwrap_or_else(|e| unreachable!("a validated normal: {e}"));
    for _ in 0..NORMAL_TRIES {
        let x = normal.sample(rng);
        if (lo..=hi).contains(&x) {
            return x;
        }
    }
    mean.clamp(lo, hi)
}
