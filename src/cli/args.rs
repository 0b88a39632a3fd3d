//! The arguments, as clap parses them. Ranges are checked here by value parsers; what they mean
//! together is resolved by [`super::plan`].

use std::net::Ipv4Addr;
use std::path::PathBuf;
use std::str::FromStr;

use clap::{Parser, Subcommand};

use rerun::external::re_uri::ProxyUri;

#[derive(Debug, Parser)]
#[command(
    name = "quadviz",
    version,
    about = "Fly quadrotors under sliding-mode and PID control laws, a CBF safety filter or your own controller, side by side, \
and record them to Rerun",
    long_about = long_about(),
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub run: RunArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate a scenario file without running it.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
    },
    /// Run a campaign: Monte Carlo runs and sweeps of a scenario, on every core, into Parquet.
    Campaign(Box<CampaignArgs>),
}

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct CampaignArgs {
    #[command(subcommand)]
    pub merge: Option<CampaignCommand>,

    /// Campaign file (TOML). Every field is documented in campaigns/reference.toml.
    #[arg(required = true)]
    pub campaign: Option<PathBuf>,

    /// The results file. Default: next to the campaign file, named after it
    /// (NAME.parquet, or NAME.shard-I-of-N.parquet for a shard).
    #[arg(long, value_name = "FILE.parquet")]
    pub out: Option<PathBuf>,

    /// Also write the campaign summary as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,

    /// Also record the campaign to Rerun as a picture: per controller, the histogram of the margin
    /// and the margin against each varied field.
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,

    /// Write the N runs with the least margin of each controller as scenario files
    /// (worst-CONTROLLER-K.toml) into a folder of their own beside the results, RESULTS.worst/,
    /// replacing the set an earlier run wrote there.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub keep_worst: usize,

    /// Run shard I of N (0-based) and write its own results. Default: from Slurm's
    /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, or Kubernetes' JOB_COMPLETION_INDEX
    /// with --shards N, else the whole campaign.
    #[arg(long, value_name = "I/N", value_parser = parse_shard, conflicts_with = "shards")]
    pub shard: Option<(u64, u64)>,

    /// The number of shards, for a shard index from JOB_COMPLETION_INDEX (Kubernetes Indexed
    /// Jobs do not pass the count).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub shards: Option<u64>,

    /// Worker threads. Default: one per core.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=crate::campaign::MAX_THREADS as u64))]
    pub threads: Option<u64>,

    /// Print only warnings and errors, not the summary table or progress.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Debug, Subcommand)]
pub enum CampaignCommand {
    /// Merge the results of a campaign's shards into one file and summary, the same as one
    /// process would have made.
    Merge {
        /// Shard results: files, or directories whose *.parquet files are all taken.
        #[arg(required = true)]
        shards: Vec<PathBuf>,

        /// The merged results file.
        #[arg(long, value_name = "FILE.parquet")]
        out: PathBuf,

        /// Also write the summary as JSON to this file.
        #[arg(long, value_name = "FILE.json")]
        summary: Option<PathBuf>,

        /// Merge an incomplete set of shards (some missing, or stopped early). Without it such a
        /// set is refused; with it the results file, the summary and the table say "partial" and
        /// which shards are missing.
        #[arg(long)]
        partial: bool,

        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Every field is documented in scenarios/reference.toml.
    #[arg(required = true)]
    pub scenario: Option<PathBuf>,

    #[command(flatten)]
    pub sink: SinkArgs,

    /// Pace the run in real time (the default when a viewer watches live: --spawn, --connect).
    #[arg(long, conflicts_with_all = ["speed", "fast"])]
    pub realtime: bool,

    /// Pace the run at X simulated seconds per wall second, 0.001 to 1000 (e.g. 0.25 for slow motion).
    #[arg(long, value_name = "X", conflicts_with = "fast", value_parser = parse_speed)]
    pub speed: Option<f64>,

    /// Run as fast as possible (the default when saving with --save or --stdout).
    #[arg(long)]
    pub fast: bool,

    /// Also write the summary table's numbers as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,

    /// Print only warnings and errors, not the summary table.
    #[arg(long, short)]
    pub quiet: bool,

    /// Write a complete recording (--save, --stdout) even when it is estimated above 16 GiB.
    #[arg(long)]
    pub allow_large: bool,

    /// Rate at which a live viewer is sent every plot series, Hz (default: the scenario's
    /// [record] live_scalar_rate, 200 Hz). A file always gets its own rate.
    #[arg(long, value_name = "HZ", value_parser = parse_rate)]
    pub live_scalar_rate: Option<f64>,

    /// Rate at which a live viewer is sent the 3D poses, Hz (default: the scenario's
    /// [record] live_pose_rate, 60 Hz).
    #[arg(long, value_name = "HZ", value_parser = parse_rate)]
    pub live_pose_rate: Option<f64>,
}

/// Where the recording goes. These are the flags of Rerun's own `RerunArgs`, with the same
/// names and defaults, held here so that quadviz knows which sinks it is writing to: the
/// pacing, the health checks and the error messages depend on it. Unlike `RerunArgs`, a file
/// (--save or --stdout) may be combined with one live viewer (--serve, else --connect, else
/// --spawn): the viewer gets display rates, the file every step.
#[derive(Debug, clap::Args)]
pub struct SinkArgs {
    /// Start a new Rerun Viewer process and feed it data in real time (the default sink).
    #[arg(long)]
    pub spawn: bool,

    /// Save the recording to an .rrd file, with every step: as fast as possible alone, in real
    /// time together with a live viewer.
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,

    /// Write the recording to standard output, to be piped into a Rerun Viewer (`| rerun -`).
    #[arg(long, short = 'o')]
    pub stdout: bool,

    /// Send the recording to a running Rerun Viewer, at a URL of the form
    /// rerun+http://HOST:PORT/proxy (default rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", value_parser = parse_viewer_url)]
    #[allow(clippy::option_option)] // absent, given bare (the default URL), or given a URL
    pub connect: Option<Option<ProxyUri>>,

    /// Serve the Rerun web viewer over HTTP and the recording over gRPC, for a browser on this
    /// or another machine (the URL and an SSH tunnel are printed); after the run, keep serving
    /// until Ctrl-C.
    #[arg(long)]
    pub serve: bool,

    /// The IPv4 address --serve listens on: this machine only by default (reach it through an
    /// SSH tunnel); 0.0.0.0 for every network it is on.
    #[arg(long, value_name = "IP", default_value_t = Ipv4Addr::LOCALHOST, requires = "serve")]
    pub bind: Ipv4Addr,

    /// The HTTP port of the web viewer, with --serve.
    #[arg(long, value_name = "PORT", default_value_t = DEFAULT_WEB_PORT, requires = "serve")]
    pub web_port: u16,

    /// The gRPC port of the recording, with --serve.
    #[arg(long, value_name = "PORT", default_value_t = DEFAULT_GRPC_PORT, requires = "serve")]
    pub grpc_port: u16,

    /// How much of the recording --serve keeps for browsers that join late, e.g. 2GB or 25%
    /// (of the memory); beyond it the oldest data is dropped.
    #[arg(long, value_name = "LIMIT", default_value = DEFAULT_MEMORY_LIMIT, value_parser = parse_memory_limit, requires = "serve")]
    pub server_memory_limit: String,
}

/// `--serve`'s HTTP port for the web viewer, by default.
pub const DEFAULT_WEB_PORT: u16 = 9090;
/// `--serve`'s gRPC port for the recording, by default: Rerun's own.
pub const DEFAULT_GRPC_PORT: u16 = rerun::DEFAULT_SERVER_PORT;
/// How much of the recording `--serve` keeps for late browsers, by default.
pub const DEFAULT_MEMORY_LIMIT: &str = "25%";

/// The range of `--speed`, simulated seconds per wall second.
const SPEED_RANGE: std::ops::RangeInclusive<f64> = 1e-3..=1e3;

/// `speed`, simulated seconds per wall second, if it is in [`SPEED_RANGE`].
pub(super) fn check_speed(speed: f64) -> Result<f64, String> {
    if SPEED_RANGE.contains(&speed) {
        Ok(speed)
    } else {
        Err(format!(
            "simulated seconds per wall second must be in [{}, {}], got {speed}",
            SPEED_RANGE.start(),
            SPEED_RANGE.end()
        ))
    }
}

fn parse_speed(text: &str) -> Result<f64, String> {
    let speed: f64 = text.parse().map_err(|_| format!("'{text}' is not a number"))?;
    check_speed(speed)
}

/// `I/N` with I < N.
fn parse_shard(text: &str) -> Result<(u64, u64), String> {
    let (index, count) = text
        .split_once('/')
        .ok_or_else(|| format!("'{text}' is not I/N, e.g. 0/4"))?;
    let (index, count): (u64, u64) = (
        index
            .trim()
            .parse()
            .map_err(|_| format!("'{index}' is not a shard index"))?,
        count
            .trim()
            .parse()
            .map_err(|_| format!("'{count}' is not a shard count"))?,
    );
    if count == 0 || index >= count {
        return Err(format!("shard {index}/{count}: the index must be in 0..{count}"));
    }
    Ok((index, count))
}

/// A logging rate, Hz: finite and > 0.
fn parse_rate(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(rate) if rate.is_finite() && rate > 0.0 => Ok(rate),
        _ => Err(format!("'{text}' is not a rate in Hz (a number > 0)")),
    }
}

fn parse_memory_limit(text: &str) -> Result<String, String> {
    rerun::MemoryLimit::parse(text)
        .map(|_| text.to_owned())
        .map_err(|e| format!("{e} (expected e.g. 2GB or 25%)"))
}

fn parse_viewer_url(text: &str) -> Result<ProxyUri, String> {
    ProxyUri::from_str(text).map_err(|e| format!("{e} (expected rerun+http://HOST:PORT/proxy)"))
}

/// The long help, naming the laws of the registry (docs/laws.md).
fn long_about() -> String {
    format!(
        "Simulate quadrotors side by side at 1 kHz, each on its own copy of the 12-state plant: \
under {} control laws ({}), any of them behind a \
CBF safety filter, or a controller of your own through the library; on fixed or moving output \
constraints, or flying a trajectory. Poses, constraint bands, the controllers' signals (σ, V, …), \
inputs and rotor speeds stream to Rerun, live or to a file; `quadviz campaign` runs Monte Carlo \
campaigns of a scenario into Parquet.\n\n\
Examples:\n  quadviz scenarios/paper.toml --save paper.rrd   # headless: record to a file\n  \
quadviz scenarios/paper.toml                     # live, in a spawned Rerun viewer\n  \
quadviz scenarios/paper.toml --serve             # live, in a browser (on this or another machine)\n  \
quadviz scenarios/paper.toml --spawn --save paper.rrd   # watch live, and keep every step\n  \
quadviz check scenarios/paper.toml               # validate only\n\n\
Exit codes: 0 success, 1 run failure, 2 invalid scenario or arguments, 130/143 stopped by SIGINT/SIGTERM \
(the recording of what ran is kept and valid).",
        crate::control::Law::ALL.len(),
        crate::control::Law::NAMES.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_is_checked_against_its_range() {
        assert_eq!(parse_speed("0.25"), Ok(0.25));
        assert_eq!(parse_speed("1000"), Ok(1000.0));
        assert!(parse_speed("0").unwrap_err().contains("[0.001, 1000]"));
        assert!(parse_speed("2000").is_err());
        assert!(parse_speed("fast").unwrap_err().contains("not a number"));
        assert!(parse_speed("NaN").is_err());
    }

    #[test]
    fn viewer_urls_are_parsed_by_rerun() {
        let uri = parse_viewer_url("rerun+http://example.org:1234/proxy").unwrap();
        assert_eq!(
            (uri.origin.host.to_string(), uri.origin.port),
            ("example.org".into(), 1234)
        );
        assert!(parse_viewer_url("http://example.org").is_err());
    }
}
