//! Carrying out a [`Plan`]: load the scenario, open the sink, run, report.

use std::net::{TcpStream, ToSocketAddrs};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::Context as _;
use rerun::RecordingStream;
use rerun::external::re_uri::ProxyUri;

use super::failure::{Failure, read_input, write_summary};
use super::plan::{Complete, Live, Plan, RunPlan, Sinks};
use super::serve::{self, ServedViewer};
use super::size;
use crate::output::{self, Output, Pending};
use crate::record::{send_layout, stream_builder};
use crate::scenario::Scenario;
use crate::session::{self, Recordings, RunOptions, RunReport};
use crate::sim::{Frame, Pacing};

/// How long a live viewer may take to accept what was sent before the run gives up on it.
const VIEWER_TIMEOUT: Duration = Duration::from_secs(5);

/// Carry out `plan`; `stop` (set by a signal) ends a run early, cleanly.
pub fn execute(plan: Plan, stop: Arc<AtomicBool>) -> Result<(), Failure> {
    match plan {
        Plan::Check { scenario: path } => {
            let Some(scenario) = load(&path, &stop)? else {
                return Ok(());
            };
            let names: Vec<&str> = scenario.controllers.iter().map(|c| c.name.as_str()).collect();
            say!(
                "{}: ok ({} steps of {} s, {} controller(s): {}; a complete recording would take about {})",
                path.display(),
                scenario.steps,
                scenario.dt,
                names.len(),
                names.join(", "),
                size::Bytes(size::estimate(&scenario))
            );
            Ok(())
        }
        Plan::Campaign(plan) => super::campaign::run(plan, stop),
        Plan::Merge(plan) => super::campaign::merge(plan, &stop),
        Plan::Run(plan) => {
            let Some(scenario) = load(&plan.scenario, &stop)? else {
                return Ok(());
            };
            let (_, served) = run_scenario(scenario, &plan, stop.clone(), &mut |_| Ok(()))?;
            if let Some(served) = served {
                served.serve_until(&stop);
            }
            Ok(())
        }
    }
}

/// Run a scenario already loaded (perhaps with controllers added in code) as `quadviz run`
/// runs it: its outputs resolved and checked, recorded into the plan's sinks, its table printed
/// unless quiet, its summary written; `observe` sees every frame (an error from it fails the
/// run, leaving any earlier recording untouched). Returns the report, and the
/// served web viewer if there is one (it serves until dropped).
pub fn run_scenario(
    mut scenario: Scenario,
    plan: &RunPlan,
    stop: Arc<AtomicBool>,
    observe: &mut dyn FnMut(&Frame) -> Result<(), String>,
) -> Result<(RunReport, Option<ServedViewer>), Failure> {
    let outputs = RunOutputs::resolve(plan)?;
    if let Some(complete) = &plan.sinks.complete {
        size::check(&scenario, complete, outputs.recording.as_ref(), plan.large)?;
    }
    let (scalars, poses) = plan.live_rates;
    let record_settings = &mut scenario.record;
    record_settings.live_scalar_rate = scalars.unwrap_or(record_settings.live_scalar_rate);
    record_settings.live_pose_rate = poses.unwrap_or(record_settings.live_pose_rate);
    let (report, pacing, served) =
        record(&scenario, plan, outputs.recording.as_ref(), stop.clone(), observe).map_err(|e| {
            if let Some(recording) = outputs.recording.as_ref().filter(|o| !o.in_place()) {
                eprintln!(
                    "quadviz: {} was not written; what was there before is untouched",
                    recording.path().display()
                );
            }
            Failure::Run(e)
        })?;
    if !plan.quiet {
        print_summary(&report, pacing, &plan.sinks);
    }
    // The recording is complete: a failure here leaves it in place.
    if let Some(output) = &outputs.summary {
        write_summary(output, &report, &stop).map_err(Failure::Run)?;
    }
    // A viewer that missed the end: with a complete recording the run still did its job.
    if let Some(failure) = report.live.as_ref().and_then(|live| live.failure.as_ref()) {
        match &plan.sinks.complete {
            Some(complete) => eprintln!("quadviz: {failure}; {} has every step", complete.describe()),
            None => return Err(Failure::Run(anyhow::anyhow!("{failure}"))),
        }
    }
    Ok((report, served))
}

/// A run's output files, resolved and checked against its input and each other before it runs.
struct RunOutputs {
    recording: Option<Output>,
    summary: Option<Output>,
}

impl RunOutputs {
    fn resolve(plan: &RunPlan) -> Result<Self, Failure> {
        let recording = match &plan.sinks.complete {
            Some(Complete::File(path)) => Some(Output::resolve(path, "the recording (--save)")?),
            _ => None,
        };
        let summary = plan
            .summary
            .as_deref()
            .map(|path| Output::resolve(path, "the summary (--summary)"))
            .transpose()?;
        let stdout = match plan.sinks.complete {
            Some(Complete::Stdout) => output::stdout(),
            _ => None,
        };
        let mut outputs: Vec<(&str, &Output)> = Vec::new();
        outputs.extend(recording.iter().map(|o| ("the recording (--save)", o)));
        outputs.extend(stdout.iter().map(|o| ("the recording (--stdout)", o)));
        outputs.extend(summary.iter().map(|o| ("the summary (--summary)", o)));
        output::check_distinct(&[("the scenario", plan.scenario.as_path())], &outputs)?;
        Ok(Self { recording, summary })
    }
}

/// The scenario at `path`, its warnings printed; none if a signal came while it was being read.
fn load(path: &Path, stop: &Arc<AtomicBool>) -> Result<Option<Scenario>, Failure> {
    let Some(loaded) = read_input(stop, path, Scenario::load) else {
        return Ok(None);
    };
    let scenario = loaded.map_err(|e| Failure::BadInput(e.to_string()))?;
    for warning in &scenario.warnings {
        eprintln!("warning: {warning}");
    }
    Ok(Some(scenario))
}

/// Open the sinks, run, and close the recordings; returns the report, the pacing used, and the
/// web viewer if one is served (it keeps serving until dropped).
fn record(
    scenario: &Scenario,
    plan: &RunPlan,
    recording: Option<&Output>,
    stop: Arc<AtomicBool>,
    observe: &mut dyn FnMut(&Frame) -> Result<(), String>,
) -> anyhow::Result<(RunReport, Pacing, Option<ServedViewer>)> {
    // A live viewer first: whether one opens decides the pacing, which the blueprint shows.
    let watched_pacing = plan.pacing(true);
    let (live, served) = match &plan.sinks.live {
        Some(live) => open_live(scenario, live, watched_pacing)?,
        None => (None, None),
    };
    let pacing = plan.pacing(live.is_some());
    // The file is written beside its path and renamed over it once whole (a dropped `pending`
    // removes it): a failed or killed run leaves the previous recording as it was.
    let pending = recording
        .map(|output| {
            let mut pending = output.begin(&stop)?;
            pending.write_back_early()?;
            Ok::<_, std::io::Error>(pending)
        })
        .transpose()
        .with_context(|| {
            let shown = recording.map(|o| o.path().display().to_string()).unwrap_or_default();
            format!("cannot write the recording to {shown}")
        })?;
    let complete = match &plan.sinks.complete {
        Some(complete) => Some(open_complete(scenario, complete, pending.as_ref(), pacing)?),
        None => None,
    };
    let mut options = RunOptions::new(pacing);
    options.stop = stop;
    options.viewer_timeout = VIEWER_TIMEOUT;
    options.notify = Arc::new(|text| eprintln!("quadviz: {text}"));
    if matches!(plan.sinks.complete, Some(Complete::Stdout)) {
        options.reader_gone = Arc::new(stdout_reader_gone);
    }
    let (report, live) =
        session::run_observed(scenario, Recordings { complete, live }, &options, observe).map_err(|e| {
            match (&e, &plan.sinks.complete) {
                (session::RunError::Write(_), Some(Complete::Stdout)) if stdout_is_pipe() => {
                    anyhow::anyhow!("the reader closed the pipe: the recording on standard output stops there")
                }
                _ => anyhow::Error::from(e),
            }
        })?;
    if let Some(pending) = pending {
        let shown = recording.map(|o| o.path().display().to_string()).unwrap_or_default();
        pending
            .commit()
            .with_context(|| format!("finishing the recording {shown}"))?;
    }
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
    let builder = stream_builder().batcher_config(crate::record::LIVE_BATCHER);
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
    send_layout(&rec, scenario, paced)?;
    rec.send_recording_name(scenario.name.clone()).ok();
    Ok((Some(rec), served))
}

/// The stream of the recording that holds every step: to `pending` for a file.
fn open_complete(
    scenario: &Scenario,
    complete: &Complete,
    pending: Option<&Pending>,
    pacing: Pacing,
) -> anyhow::Result<RecordingStream> {
    let paced = matches!(pacing, Pacing::RealTime { .. });
    let builder = stream_builder();
    let opened = match (complete, pending) {
        (Complete::File(_), Some(pending)) => builder.save(pending.path()),
        (Complete::File(path), None) => builder.save(path),
        (Complete::Stdout, _) => builder.stdout(),
    };
    let rec = opened.map_err(|e| {
        anyhow::anyhow!(
            "cannot write the recording to {}: {}",
            complete.describe(),
            anyhow::Error::from(e).root_cause()
        )
    })?;
    send_layout(&rec, scenario, paced)?;
    rec.send_recording_name(scenario.name.clone()).ok();
    Ok(rec)
}

/// Whether standard output is a pipe (whose reader may go away).
/// Whether standard output is a pipe whose reader closed it (poll says so, as an error on it).
fn stdout_reader_gone() -> bool {
    let mut fd = libc::pollfd {
        fd: libc::STDOUT_FILENO,
        events: libc::POLLOUT,
        revents: 0,
    };
    // SAFETY: one valid pollfd, no wait.
    let ready = unsafe { libc::poll(&raw mut fd, 1, 0) };
    ready == 1 && fd.revents & libc::POLLERR != 0
}

fn stdout_is_pipe() -> bool {
    use std::os::unix::fs::FileTypeExt as _;
    std::fs::metadata("/dev/stdout").is_ok_and(|m| m.file_type().is_fifo())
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
        say!("{text}");
    }
}
