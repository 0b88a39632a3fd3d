//! Campaigns: Monte Carlo runs and parameter sweeps of one base scenario, on every core and
//! across the shards of a cluster job, into a Parquet results file and a summary.
//!
//! A campaign file (`spec`) names the fields that vary (`fields`); each run's values come from
//! (campaign seed, run index) only (`runs`), so that the rows (`results`) and the summary
//! (`stats`, computed from the rows alone) are the same whatever the thread count, the shard
//! count or the order in which the runs go (`execute`).

mod execute;
mod fields;
mod picture;
mod results;
mod runs;
mod spec;
mod stats;

pub use execute::{CampaignOptions, CampaignReport, Shard, execute, merge};
pub use results::{Metrics, Row, read as read_results};
pub use runs::{RunResult, RunSpec};
pub use spec::{Campaign, CampaignError, Distribution, Variation};
pub use stats::{CampaignSummary, ChannelStats, ControllerStats, StatsBuilder, wilson};
