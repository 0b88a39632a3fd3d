//! The campaign file (TOML): a base scenario, how many runs, a seed, and what varies. Validated
//! like a scenario: every problem located at its file, line, column and field.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::IgnoredAny;
use toml_edit::{ImDocument, Item};

use super::distribution::{self, Distribution};
use crate::scenario::fields::{FieldSet, Target};
use crate::scenario::{FieldPath, Locator, Problem, Scenario, ScenarioError, check_finite, read_capped};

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

/// A `[[vary]]` entry as serde checks it: its field, and no keys but the distributions' (whose
/// values [`distribution::read`] reads from the document itself, to check them item by item).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // the distribution keys are here for deny_unknown_fields only
struct RawVary {
    field: String,
    uniform: Option<IgnoredAny>,
    log_uniform: Option<IgnoredAny>,
    normal: Option<IgnoredAny>,
    choose: Option<IgnoredAny>,
    grid: Option<IgnoredAny>,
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
            let entry_at = root.clone().key("vary").index(i);
            let at = |key: &str| entry_at.clone().key(key);
            // serde read this entry as a table.
            let entry = document
                .get("vary")
                .and_then(|v| v.get(i))
                .and_then(Item::as_table_like)
                .ok_or_else(|| fail(entry_at.clone(), "a [[vary]] entry is a table".into()))?;
            let distribution = distribution::read(entry, &entry_at, MAX_RUNS).map_err(|r| {
                let error = match r.key_offset {
                    Some(offset) => locator.at(offset, r.at.to_string(), r.message),
                    None => locator.field(&r.at, r.message),
                };
                invalid(error.of_kind(r.kind))
            })?;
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
                        let path = at(distribution.key());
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
