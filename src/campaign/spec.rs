//! The campaign file (TOML): a base scenario, how many runs, a seed, and what varies. Validated
//! like a scenario: every problem located at its file, line, column and field.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml_edit::ImDocument;

use super::fields::{FieldSet, Target};
use crate::scenario::{Exactly, FieldPath, Locator, Problem, Scenario, ScenarioError, check_finite, read_capped};

/// How one field varies. In a campaign file: one `[[vary]]` entry with `field` and exactly one
/// of these keys.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Uniform on [lo, hi].
    Uniform { lo: f64, hi: f64 },
    /// Log-uniform on [lo, hi], 0 < lo.
    LogUniform { lo: f64, hi: f64 },
    /// Normal (mean, std), truncated to [lo, hi] by redrawing.
    Normal { mean: f64, std: f64, lo: f64, hi: f64 },
    /// One of these values, each equally likely.
    Choose(Vec<f64>),
    /// Every one of these values: the campaign runs the cartesian product of its grids.
    Grid(Vec<f64>),
}

impl Distribution {
    /// The values that bound what it can give: what a campaign checks against the field's range.
    pub fn support(&self) -> Vec<f64> {
        match self {
            Distribution::Uniform { lo, hi }
            | Distribution::LogUniform { lo, hi }
            | Distribution::Normal { lo, hi, .. } => vec![*lo, *hi],
            Distribution::Choose(values) | Distribution::Grid(values) => values.clone(),
        }
    }
}

/// One varied field, `*` expanded: each target gets its own draw (or grid axis).
#[derive(Debug, Clone, PartialEq)]
pub struct Variation {
    /// The field as written, e.g. `channels.*.disturbance.phase`.
    pub field: String,
    pub targets: Vec<Target>,
    pub distribution: Distribution,
}

/// A validated campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Named after the file's stem.
    pub name: String,
    /// The campaign file.
    pub path: PathBuf,
    /// The base scenario's file, and its document (parsed once; every run is a copy with its
    /// values written in, validated without being written out as text).
    pub base_path: PathBuf,
    pub base_document: toml_edit::DocumentMut,
    /// The base scenario, validated.
    pub base: Scenario,
    /// Runs per cell of the grid.
    pub runs: u64,
    pub seed: u64,
    pub variations: Vec<Variation>,
}

impl Campaign {
    /// Every run: `runs` per cell of the grids' cartesian product (validated to fit).
    pub fn total_runs(&self) -> u64 {
        self.runs * self.cells()
    }

    /// Cells of the grids' cartesian product (1 without grids; validated to fit).
    pub fn cells(&self) -> u64 {
        count_cells(&self.variations).unwrap_or(u64::MAX)
    }

    /// The names of the varied columns, one per target, in file order.
    pub fn columns(&self) -> Vec<String> {
        self.variations
            .iter()
            .flat_map(|v| v.targets.iter().map(|t| t.column.clone()))
            .collect()
    }
}

/// Why a campaign could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// The campaign file, or its base scenario, is not valid (exit 2).
    #[error("{0}")]
    Invalid(ScenarioError),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCampaign {
    base: String,
    runs: u64,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    vary: Vec<RawVary>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVary {
    field: String,
    uniform: Option<Exactly<f64, 2>>,
    log_uniform: Option<Exactly<f64, 2>>,
    normal: Option<RawNormal>,
    choose: Option<Vec<f64>>,
    grid: Option<RawGrid>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNormal {
    mean: f64,
    std: f64,
    lo: f64,
    hi: f64,
}

/// A grid: its values, or `{ from, to, count }` evenly spaced (linspace).
#[derive(Deserialize)]
#[serde(untagged)]
enum RawGrid {
    Values(Vec<f64>),
    Linspace { from: f64, to: f64, count: usize },
}

/// The most runs one campaign may have.
const MAX_RUNS: u64 = 100_000_000;

impl Campaign {
    /// Read and validate a campaign file, and its base scenario.
    pub fn load(path: &Path) -> Result<Campaign, CampaignError> {
        let read_error = |reason: String| {
            CampaignError::Invalid(ScenarioError::Read {
                path: path.to_owned(),
                reason,
            })
        };
        let bytes = read_capped(path).map_err(read_error)?;
        let text = String::from_utf8(bytes)
            .map_err(|_| read_error("not UTF-8 text: a campaign is a TOML text file".into()))?;
        Campaign::parse(&text, path)
    }

    /// Validate campaign text; `path` names it and anchors the base scenario's relative path.
    pub fn parse(text: &str, path: &Path) -> Result<Campaign, CampaignError> {
        let invalid = CampaignError::Invalid;
        let mut locator = Locator {
            file: path,
            text,
            document: None,
        };
        let document = ImDocument::parse(text.to_owned()).map_err(|e| invalid(locator.syntax(&e)))?;
        locator.document = Some(&document);
        let root = document.as_table();
        let scenario_keys: Vec<&str> = ["duration", "channels", "controllers"]
            .into_iter()
            .filter(|key| root.contains_key(key))
            .collect();
        if let (false, Some(first)) = (root.contains_key("base"), scenario_keys.first()) {
            let keys = scenario_keys
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(invalid(locator.field(
                &FieldPath::default().key(first),
                format!(
                    "{0} is a scenario file (it has {keys}), not a campaign: run it with `quadviz {0}`, or give `quadviz campaign` a campaign file (see campaigns/reference.toml)",
                    path.display()
                ),
            )));
        }
        check_finite(&locator, document.as_item(), &mut FieldPath::default()).map_err(invalid)?;
        let raw: RawCampaign =
            toml_edit::de::from_document(document.clone()).map_err(|e| invalid(locator.serde(&e)))?;
        let root = FieldPath::default();
        let fail = |path: FieldPath, message: String| invalid(locator.field(&path, message).of_kind(Problem::Range));
        if raw.runs == 0 || raw.runs > MAX_RUNS {
            return Err(fail(
                root.clone().key("runs"),
                format!("runs must be in [1, {MAX_RUNS}], got {}", raw.runs),
            ));
        }
        let base_path = path.parent().unwrap_or(Path::new("")).join(&raw.base);
        let base_text = read_capped(&base_path)
            .and_then(|bytes| String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_owned()))
            .map_err(|e| {
                fail(
                    root.clone().key("base"),
                    format!(
                        "cannot read the base scenario {}: {e} (the path is relative to the campaign file)",
                        base_path.display()
                    ),
                )
            })?;
        let (base, base_document) = Scenario::parse_document(&base_text, &base_path).map_err(invalid)?;
        let fields = FieldSet::new(&base_document, &base);
        let mut variations = Vec::with_capacity(raw.vary.len());
        for (i, vary) in raw.vary.iter().enumerate() {
            let at = |key: &str| root.clone().key("vary").index(i).key(key);
            let distribution = distribution(vary).map_err(|(key, message)| fail(at(key), message))?;
            let targets = fields
                .targets(&vary.field)
                .map_err(|message| invalid(locator.field(&at("field"), message).of_kind(Problem::Format)))?;
            if variations
                .iter()
                .any(|v: &Variation| v.targets.iter().any(|t| targets.contains(t)))
            {
                return Err(fail(at("field"), format!("{} is varied twice", vary.field)));
            }
            // Every value the distribution can give must be valid for the field on its own
            // (sampled values that clash with others are rejected runs, counted, not errors).
            for target in &targets {
                for value in distribution.support() {
                    if let Err(e) = fields.check(target, value) {
                        let path = at(match &distribution {
                            Distribution::Grid(_) => "grid",
                            Distribution::Choose(_) => "choose",
                            Distribution::Uniform { .. } => "uniform",
                            Distribution::LogUniform { .. } => "log_uniform",
                            Distribution::Normal { .. } => "normal",
                        });
                        return Err(invalid(locator.field(&path, e).of_kind(Problem::Range)));
                    }
                }
            }
            variations.push(Variation {
                field: vary.field.clone(),
                targets,
                distribution,
            });
        }
        let campaign = Campaign {
            name: path
                .file_stem()
                .map_or("campaign".into(), |s| s.to_string_lossy().into_owned()),
            path: path.to_owned(),
            base_path,
            base_document,
            base,
            runs: raw.runs,
            seed: raw.seed,
            variations,
        };
        if campaign.total_runs() > MAX_RUNS {
            return Err(fail(
                root.key("runs"),
                format!(
                    "runs × grid cells = {} × {} is more than {MAX_RUNS}",
                    campaign.runs,
                    campaign.cells()
                ),
            ));
        }
        Ok(campaign)
    }
}

/// Cells of the grids' cartesian product; none if it does not fit in 64 bits.
fn count_cells(variations: &[Variation]) -> Option<u64> {
    variations.iter().try_fold(1u64, |cells, v| match &v.distribution {
        Distribution::Grid(values) => (values.len() as u64)
            .checked_pow(u32::try_from(v.targets.len()).ok()?)
            .and_then(|n| cells.checked_mul(n)),
        _ => Some(cells),
    })
}

/// The one distribution of a `[[vary]]` entry, checked; or the key at fault and why.
fn distribution(vary: &RawVary) -> Result<Distribution, (&'static str, String)> {
    let given: Vec<&str> = [
        ("uniform", vary.uniform.is_some()),
        ("log_uniform", vary.log_uniform.is_some()),
        ("normal", vary.normal.is_some()),
        ("choose", vary.choose.is_some()),
        ("grid", vary.grid.is_some()),
    ]
    .into_iter()
    .filter_map(|(k, on)| on.then_some(k))
    .collect();
    if given.len() != 1 {
        return Err((
            "field",
            format!(
                "a [[vary]] entry needs exactly one of uniform, log_uniform, normal, choose, grid; got {}",
                if given.is_empty() {
                    "none".to_owned()
                } else {
                    given.join(", ")
                }
            ),
        ));
    }
    let interval = |key: &'static str, [lo, hi]: [f64; 2]| {
        if lo < hi {
            Ok((lo, hi))
        } else {
            Err((key, format!("{key} = [lo, hi] needs lo < hi, got [{lo}, {hi}]")))
        }
    };
    Ok(if let Some(Exactly(range)) = vary.uniform {
        let (lo, hi) = interval("uniform", range)?;
        Distribution::Uniform { lo, hi }
    } else if let Some(Exactly(range)) = vary.log_uniform {
        let (lo, hi) = interval("log_uniform", range)?;
        if lo <= 0.0 {
            return Err(("log_uniform", format!("log_uniform needs 0 < lo, got lo = {lo}")));
        }
        Distribution::LogUniform { lo, hi }
    } else if let Some(n) = &vary.normal {
        let (lo, hi) = interval("normal", [n.lo, n.hi])?;
        if n.std <= 0.0 {
            return Err(("normal", format!("normal needs std > 0, got {}", n.std)));
        }
        if !(lo..=hi).contains(&n.mean) {
            return Err((
                "normal",
                format!("normal's mean {} must lie in [lo, hi] = [{lo}, {hi}]", n.mean),
            ));
        }
        Distribution::Normal {
            mean: n.mean,
            std: n.std,
            lo,
            hi,
        }
    } else if let Some(values) = &vary.choose {
        if values.is_empty() {
            return Err(("choose", "choose needs at least one value".into()));
        }
        Distribution::Choose(values.clone())
    } else {
        let values = match vary.grid.as_ref() {
            Some(RawGrid::Values(values)) => values.clone(),
            Some(RawGrid::Linspace { count, .. }) if *count as u64 > MAX_RUNS => {
                return Err((
                    "grid",
                    format!("a grid of {count} values is more than the {MAX_RUNS} runs a campaign may have"),
                ));
            }
            Some(RawGrid::Linspace { from, to, count }) => match count {
                0 => return Err(("grid", "a grid needs count ≥ 1".into())),
                // One value cannot span from..to: it would silently run `from` only.
                1 if from != to => {
                    return Err((
                        "grid",
                        format!(
                            "grid = {{ from = {from}, to = {to}, count = 1 }} would run only from = {from}: give count ≥ 2 to span from to to, or a list of values such as grid = [{from}]"
                        ),
                    ));
                }
                1 => vec![*from],
                n => (0..*n)
                    .map(|k| from + (to - from) * k as f64 / (*n - 1) as f64)
                    .collect(),
            },
            None => unreachable!("exactly one distribution key was given, and it is grid"),
        };
        if values.is_empty() {
            return Err(("grid", "a grid needs at least one value".into()));
        }
        Distribution::Grid(values)
    })
}
