//! Carrying out a [`Plan`]: load the scenario, open the sink, run, report.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::Context as _;
use rerun::RecordingStream;
use rerun::external::re_uri::ProxyUri;
use rerun::sink::SinkFlushError;

use super::plan::{Plan, RunPlan, Sink};
use crate::record::blueprint;
use crate::scenario::Scenario;
use crate::session::{self, RunOptions, RunReport};
use crate::sim::Pacing;

/// Why a plan could not be carried out. Each kind has its exit code.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// The scenario is not valid (exit 2).
    #[error("{0}")]
    BadInput(String),
    /// The run failed (exit 1): the message says why.
    #[error("quadviz: {0:#}")]
    Run(anyhow::Error),
}

impl Failure {
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::BadInput(_) => 2,
            Failure::Run(_) => 1,
        }
    }
}

/// How long a live viewer may take to accept what was sent before the run gives up on it.
const VIEWER_TIMEOUT: Duration = Duration::from_secs(5);

/// Carry out `plan`; `stop` (set by a signal) ends a run early, cleanly.
pub fn execute(plan: Plan, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    match plan {
        Plan::Check { scenario: path } => {
            let scenario = load(&path)?;
            let names: Vec<&str> = scenario.controllers.iter().map(|c| c.name.as_str()).collect();
            println!(
                "{}: ok ({} steps of {} s, {} controller(s): {})",
                path.display(),
                scenario.steps,
                scenario.dt,
                names.len(),
                names.join(", ")
            );
            Ok(())
        }
        Plan::Campaign(plan) => super::campaign::run(plan, stop),
        Plan::Merge(plan) => super::campaign::merge(plan),
        Plan::Run(plan) => {
            let scenario = load(&plan.scenario)?;
            let (report, pacing) = match record(&scenario, &plan, stop) {
                Ok(done) => done,
                Err(e) => {
                    remove_incomplete(&plan.sink);
                    return Err(Failure::Run(e));
                }
            };
            if !plan.quiet {
                print_summary(&report, pacing, &plan.sink);
            }
            // The recording is complete: a failure here leaves it in place.
            match &plan.summary {
                Some(path) => write_summary(path, &report).map_err(Failure::Run),
                None => Ok(()),
            }
        }
    }
}

/// The scenario at `path`, its warnings printed.
fn load(path: &Path) -> Result<Scenario, Failure> {
    let scenario = Scenario::load(path).map_err(|e| Failure::BadInput(e.to_string()))?;
    for warning in &scenario.warnings {
        eprintln!("warning: {warning}");
    }
    Ok(scenario)
}

/// Open the sink, run, and close the recording; returns the report and the pacing used.
fn record(scenario: &Scenario, plan: &RunPlan, stop: Arc<AtomicBool>) -> anyhow::Result<(RunReport, Pacing)> {
    let rec = open_sink(scenario, plan)?;
    let pacing = plan.pacing(rec.is_some());
    let mut options = RunOptions::new(pacing);
    options.stop = stop;
    options.check_sink = !plan.sink.is_live();
    let (report, rec) = session::run(scenario, rec, &options)?;
    if let Some(rec) = rec {
        match rec.flush_with_timeout(VIEWER_TIMEOUT) {
            Err(SinkFlushError::Timeout) if plan.sink.is_live() => {
                anyhow::bail!(
                    "the viewer did not take the recording within {} s",
                    VIEWER_TIMEOUT.as_secs()
                )
            }
            result => result.map_err(|e| anyhow::anyhow!("writing the recording failed: {e}"))?,
        }
        drop(rec); // writes the .rrd footer
    }
    Ok((report, pacing))
}

/// The recording stream for the plan's sink; none when a viewer was to be spawned but cannot be.
fn open_sink(scenario: &Scenario, plan: &RunPlan) -> anyhow::Result<Option<RecordingStream>> {
    if let Sink::Connect(url) = &plan.sink {
        check_viewer_listens(url)?;
    }
    if plan.sink == Sink::Spawn && !has_display() {
        eprintln!(
            "quadviz: no display, so no viewer can be spawned: running without a recording. \
             Record headless with --save FILE.rrd, or stream to a viewer with --connect URL."
        );
        return Ok(None);
    }
    let paced = matches!(plan.pacing(true), Pacing::RealTime { .. });
    let builder = rerun::RecordingStreamBuilder::new("quadviz").with_blueprint(blueprint(paced));
    let opened = match &plan.sink {
        Sink::File(path) => builder.save(path),
        Sink::Stdout => builder.stdout(),
        Sink::Connect(url) => builder.connect_grpc_opts(url.to_string()),
        Sink::Spawn => builder.spawn(),
    };
    let rec = match opened {
        Ok(rec) => rec,
        Err(e) if plan.sink == Sink::Spawn => {
            eprintln!(
                "quadviz: could not start the Rerun viewer ({e}): running without a recording. \
                 Install the viewer with `pip install rerun-sdk==0.36.3`, or record with --save FILE.rrd."
            );
            return Ok(None);
        }
        Err(e) => {
            let e = anyhow::Error::from(e);
            anyhow::bail!(
                "cannot write the recording to {}: {}",
                plan.sink.describe(),
                e.root_cause()
            );
        }
    };
    rec.send_recording_name(scenario.name.clone()).ok();
    Ok(Some(rec))
}

/// True where a viewer window can open.
fn has_display() -> bool {
    cfg!(not(target_os = "linux"))
        || std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// Fail fast, with a clear message, when nothing listens at a `--connect` URL: the gRPC sink
/// would otherwise buffer the whole run for a viewer that never comes.
fn check_viewer_listens(url: &ProxyUri) -> anyhow::Result<()> {
    let address = format!("{}:{}", url.origin.host, url.origin.port);
    let reachable = address
        .to_socket_addrs()
        .ok()
        .and_then(|mut addrs| addrs.find_map(|a| TcpStream::connect_timeout(&a, Duration::from_secs(1)).ok()));
    anyhow::ensure!(
        reachable.is_some(),
        "no Rerun viewer is listening at {url}: start one (`rerun`), or record headless with --save FILE.rrd"
    );
    Ok(())
}

/// After a failed run, an .rrd without its footer is of no use: remove it.
fn remove_incomplete(sink: &Sink) {
    if let Sink::File(path) = sink
        && path.is_file()
        && std::fs::remove_file(path).is_ok()
    {
        eprintln!("quadviz: removed the incomplete {}", path.display());
    }
}

fn print_summary(report: &RunReport, pacing: Pacing, sink: &Sink) {
    let mut text = format!(
        "{}{} frames in {:.3} s wall",
        report.summary.table(),
        report.frames,
        report.wall_time
    );
    if let Pacing::RealTime { .. } = pacing {
        let p = &report.pacing;
        text += &format!(
            "; real-time pacing: {} missed deadlines in {} steps, step-period error p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs",
            p.missed_deadlines,
            p.steps,
            p.p50_period_error * 1e6,
            p.p99_period_error * 1e6,
            p.max_period_error * 1e6
        );
    }
    // With --stdout the recording itself is on standard output.
    if *sink == Sink::Stdout {
        eprintln!("{text}");
    } else {
        println!("{text}");
    }
}

/// Write a summary (a run's or a campaign's) as JSON to `path`.
pub(super) fn write_summary(path: &Path, summary: &impl serde::Serialize) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(summary).context("encoding the summary")?;
    std::fs::write(path, json + "\n").with_context(|| format!("writing the summary to {}", path.display()))
}
