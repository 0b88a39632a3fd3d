//! What a results file holds, written into its Parquet metadata: which campaign, which shard,
//! which runs, and whether it is the whole of them. `merge` reads it to refuse foreign files and
//! incomplete shard sets, and a partial file says so to every later reader.

use std::path::Path;

use parquet::file::metadata::{FileMetaData, KeyValue};
use serde::{Deserialize, Serialize};
use sha2::{Digest as _, Sha256};

use super::spec::Campaign;

/// The metadata key.
const KEY: &str = "quadviz.results";

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// The campaign's name (its file's stem).
    pub campaign: String,
    /// SHA-256 of what decides the campaign's runs (its runs, seed and variations, and its base
    /// scenario's text): the shards of one campaign share it.
    pub identity: String,
    /// Runs in the whole campaign.
    pub total_runs: u64,
    /// Shard `index` of `count` (0 of 1 for a whole campaign, and for a merge).
    pub shard: [u64; 2],
    /// The runs this file is to hold, [first, end).
    pub runs: [u64; 2],
    /// The runs it holds.
    pub runs_done: u64,
    /// Why it does not hold all of them (a stop, missing shards); none when complete.
    pub partial: Option<String>,
    /// The quadviz that wrote it.
    pub written_by: String,
}

impl Provenance {
    /// A file for runs `runs` of `campaign`, shard `shard` = [index, count]; complete until said
    /// otherwise.
    pub fn new(campaign: &Campaign, shard: [u64; 2], runs: std::ops::Range<u64>) -> Self {
        Self {
            campaign: campaign.name.clone(),
            identity: identity(campaign),
            total_runs: campaign.total_runs(),
            shard,
            runs: [runs.start, runs.end],
            runs_done: runs.end - runs.start,
            partial: None,
            written_by: format!("quadviz {}", env!("CARGO_PKG_VERSION")),
        }
    }

    /// The runs it is to hold.
    pub fn expected_runs(&self) -> u64 {
        self.runs[1] - self.runs[0]
    }

    pub(super) fn key_value(&self) -> KeyValue {
        // A plain struct of strings and numbers always encodes.
        let json = serde_json::to_string(self).unwrap_or_else(|e| unreachable!("provenance encodes: {e}"));
        KeyValue::new(KEY.to_owned(), json)
    }

    /// The provenance in a file's metadata; none if it has none (an older quadviz wrote it).
    pub(super) fn of(metadata: &FileMetaData, path: &Path) -> parquet::errors::Result<Option<Self>> {
        let Some(value) = metadata
            .key_value_metadata()
            .and_then(|kvs| kvs.iter().find(|kv| kv.key == KEY))
            .and_then(|kv| kv.value.as_deref())
        else {
            return Ok(None);
        };
        serde_json::from_str(value).map(Some).map_err(|e| {
            parquet::errors::ParquetError::General(format!("{}: its quadviz metadata is damaged ({e})", path.display()))
        })
    }
}

/// What decides a campaign's runs, hashed.
fn identity(campaign: &Campaign) -> String {
    let mut hash = Sha256::new();
    hash.update(format!(
        "quadviz campaign 1\nruns {}\nseed {}\n",
        campaign.runs, campaign.seed
    ));
    for variation in &campaign.variations {
        // Debug of f64 is its shortest round-trip form: the same numbers, the same text.
        hash.update(format!("vary {} {:?}\n", variation.field, variation.distribution));
    }
    hash.update(campaign.base_document.to_string());
    hash.finalize().iter().map(|b| format!("{b:02x}")).collect()
}
