//! Carrying out a [`Plan`]: load the scenario, open the sink, run, report.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::Context as _;
use rerun::RecordingStream;
use rerun::external::re_uri::ProxyUri;

use super::plan::{Complete, Live, Plan, RunPlan, Sinks};
use super::serve::{self, ServedViewer};
use crate::record::blueprint;
use crate::scenario::Scenario;
use crate::session::{self, Recordings, RunOptions, RunReport};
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
            let mut scenario = load(&plan.scenario)?;
            let (scalars, poses) = plan.live_rates;
            let record_settings = &mut scenario.record;
            record_settings.live_scalar_rate = scalars.unwrap_or(record_settings.live_scalar_rate);
            record_settings.live_pose_rate = poses.unwrap_or(record_settings.live_pose_rate);
            let (report, pacing, served) = match record(&scenario, &plan, stop.clone()) {
                Ok(done) => done,
                Err(e) => {
                    remove_incomplete(plan.sinks.complete.as_ref());
                    return Err(Failure::Run(e));
                }
            };
            if !plan.quiet {
                print_summary(&report, pacing, &plan.sinks);
            }
            // The recording is complete: a failure here leaves it in place.
            if let Some(path) = &plan.summary {
                write_summary(path, &report).map_err(Failure::Run)?;
            }
            // A viewer that missed the end: with a complete recording the run still did its job.
            if let Some(failure) = report.live.as_ref().and_then(|live| live.failure.as_ref()) {
                match &plan.sinks.complete {
                    Some(complete) => eprintln!("quadviz: {failure}; {} has every step", complete.describe()),
                    None => return Err(Failure::Run(anyhow::anyhow!("{failure}"))),
                }
            }
            if let Some(served) = served {
                served.serve_until(&stop);
            }
            Ok(())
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

/// Open the sinks, run, and close the recordings; returns the report, the pacing used, and the
/// web viewer if one is served (it keeps serving until dropped).
fn record(
    scenario: &Scenario,
    plan: &RunPlan,
    stop: Arc<AtomicBool>,
) -> anyhow::Result<(RunReport, Pacing, Option<ServedViewer>)> {
    // A live viewer first: whether one opens decides the pacing, which the blueprint shows.
    let watched_pacing = plan.pacing(true);
    let (live, served) = match &plan.sinks.live {
        Some(live) => open_live(scenario, live, watched_pacing)?,
        None => (None, None),
    };
    let pacing = plan.pacing(live.is_some());
    let complete = match &plan.sinks.complete {
        Some(complete) => Some(open_complete(scenario, complete, pacing)?),
        None => None,
    };
    let mut options = RunOptions::new(pacing);
    options.stop = stop;
    options.viewer_timeout = VIEWER_TIMEOUT;
    options.notify = Arc::new(|text| eprintln!("quadviz: {text}"));
    let (report, live) = session::run(scenario, Recordings { complete, live }, &options)?;
    let mut served = served;
    if let Some(rec) = live {
        // Dropping the stream would stop the served viewer's gRPC server.
        match served.as_mut() {
            Some(served) => served.keep(rec),
            None => drop(rec),
        }
    }
    Ok((report, pacing, served))
}

/// The live viewer's stream; none when a viewer was to be spawned but cannot be.
fn open_live(
    scenario: &Scenario,
    live: &Live,
    pacing: Pacing,
) -> anyhow::Result<(Option<RecordingStream>, Option<ServedViewer>)> {
    let paced = matches!(pacing, Pacing::RealTime { .. });
    let builder = rerun::RecordingStreamBuilder::new("quadviz")
        .with_blueprint(blueprint(paced))
        .batcher_config(crate::record::LIVE_BATCHER);
    let (rec, served) = match live {
        Live::Connect(url) => {
            check_viewer_listens(url)?;
            let rec = builder
                .connect_grpc_opts(url.to_string())
                .map_err(|e| anyhow::anyhow!("cannot stream to {url}: {}", anyhow::Error::from(e).root_cause()))?;
            (rec, None)
        }
        Live::Spawn if !has_display() => {
            eprintln!(
                "quadviz: no display, so no viewer can be spawned: running without one. Record headless \
                 with --save FILE.rrd, watch in a browser with --serve, or stream to a viewer with --connect URL."
            );
            return Ok((None, None));
        }
        Live::Spawn => match builder.spawn() {
            Ok(rec) => (rec, None),
            Err(e) => {
                eprintln!(
                    "quadviz: could not start the Rerun viewer ({e}): running without one. Install the viewer \
                     with `pip install rerun-sdk==0.36.3`, or record with --save FILE.rrd."
                );
                return Ok((None, None));
            }
        },
        Live::Serve(serve) => {
            let (rec, served) = serve::open(builder, serve)?;
            (rec, Some(served))
        }
    };
    rec.send_recording_name(scenario.name.clone()).ok();
    Ok((Some(rec), served))
}

/// The stream of the recording that holds every step.
fn open_complete(scenario: &Scenario, complete: &Complete, pacing: Pacing) -> anyhow::Result<RecordingStream> {
    let builder = rerun::RecordingStreamBuilder::new("quadviz")
        .with_blueprint(blueprint(matches!(pacing, Pacing::RealTime { .. })));
    let opened = match complete {
        Complete::File(path) => builder.save(path),
        Complete::Stdout => builder.stdout(),
    };
    let rec = opened.map_err(|e| {
        anyhow::anyhow!(
            "cannot write the recording to {}: {}",
            complete.describe(),
            anyhow::Error::from(e).root_cause()
        )
    })?;
    rec.send_recording_name(scenario.name.clone()).ok();
    Ok(rec)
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
fn remove_incomplete(complete: Option<&Complete>) {
    if let Some(Complete::File(path)) = complete
        && path.is_file()
        && std::fs::remove_file(path).is_ok()
    {
        eprintln!("quadviz: removed the incomplete {}", path.display());
    }
}

fn print_summary(report: &RunReport, pacing: Pacing, sinks: &Sinks) {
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
    if let Some(live) = &report.live {
        text += &format!("\nlive viewer: sent {} frames", live.frames_sent);
        if let Some(first) = live.first_gap {
            let share = live.frames_thinned as f64 / (live.frames_sent + live.frames_thinned).max(1) as f64;
            text += &format!(
                ", not sent {} ({:.1} %) in {} stretch(es) from t = {:.3} s, because it fell behind",
                live.frames_thinned,
                100.0 * share,
                live.gaps,
                first.from
            );
        }
    }
    // With --stdout the recording itself is on standard output.
    if sinks.complete == Some(Complete::Stdout) {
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
