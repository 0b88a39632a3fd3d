//! Campaigns: Monte Carlo runs and parameter sweeps of one base scenario, on every core and
//! across the shards of a cluster job, into a Parquet results file and a summary.
//!
//! A campaign file (`spec`) names the fields that vary (`fields`) and how (`distribution`); each
//! run's values come from (campaign seed, run index) only (`runs`), so that the rows (`results`)
//! and the summary (`stats`, computed from the rows alone) are the same whatever the thread
//! count, the shard count or the order in which the runs go (`execute`). Each results file says
//! which campaign and which shard it holds (`provenance`), so that `merge` takes only a whole set
//! of shards (read back by `reader`); a hard stop finishes the file with the runs already done
//! (`writer`).

mod distribution;
mod execute;
mod merge;
mod picture;
mod picture_axes;
mod provenance;
mod reader;
mod reservoir;
mod results;
mod runs;
mod shard;
mod spec;
mod stats;
mod worst;
mod writer;

pub use distribution::Distribution;
pub use execute::{CampaignOptions, CampaignReport, MAX_THREADS, execute};
pub use merge::merge;
pub use provenance::Provenance;
pub use reader::{ResultsReader, read as read_results};
pub use results::{Metrics, Row, schema as results_schema};
pub use runs::{RunResult, RunSpec};
pub use shard::Shard;
pub use spec::{Campaign, CampaignError, Variation};
pub use stats::{CampaignSummary, ChannelStats, ControllerStats, StatsBuilder, wilson};
pub use worst::{check_folder as check_worst_folder, folder_for as worst_folder};
