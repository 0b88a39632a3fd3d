//! Runs end to end: the simulation thread feeding its consumers (the recorder, the summary) until
//! the scenario ends or a stop is requested; or, with nothing to record, the simulation driven
//! directly. Used by the binary, the benchmarks and the tests.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use rerun::RecordingStream;
use serde::Serialize;

use crate::record::{Density, LiveFeed, LiveReport, Recorder};
use crate::scenario::Scenario;
use crate::sim::{self, FrameStream, Pacing, PacingStats};
use crate::summary::{Summary, SummaryBuilder};

/// How a run is driven.
#[derive(Clone)]
pub struct RunOptions {
    pub pacing: Pacing,
    /// Set from outside (a signal handler) to stop the run early, cleanly.
    pub stop: Arc<AtomicBool>,
    /// Rows per series buffered before a recorder sends a block.
    pub flush_rows: usize,
    /// How long a live viewer may take, once the run has ended, to take what it was sent.
    pub viewer_timeout: Duration,
    /// Told at once of what the person running it should know during the run (a viewer falling
    /// behind); the report has the totals.
    pub notify: Arc<dyn Fn(&str) + Send + Sync>,
    /// Whether the complete recording's reader has gone (the pipe it is written to was closed):
    /// its last flush then fails at once, where Rerun's writer would wait for it forever.
    pub reader_gone: Arc<dyn Fn() -> bool + Send + Sync>,
}

impl std::fmt::Debug for RunOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("pacing", &self.pacing)
            .field("flush_rows", &self.flush_rows)
            .field("viewer_timeout", &self.viewer_timeout)
            .finish_non_exhaustive()
    }
}

impl RunOptions {
    pub fn new(pacing: Pacing) -> Self {
        Self {
            pacing,
            stop: Arc::new(AtomicBool::new(false)),
            flush_rows: crate::record::DEFAULT_FLUSH_ROWS,
            viewer_timeout: Duration::from_secs(5),
            notify: Arc::new(|_| {}),
            reader_gone: Arc::new(|| false),
        }
    }
}

/// Where a run is recorded: a complete recording (a file or a pipe: every frame, however long it
/// takes) and a live viewer (display rates, thinned rather than ever stalling the run); either,
/// both or neither.
pub struct Recordings {
    pub complete: Option<RecordingStream>,
    pub live: Option<RecordingStream>,
}

/// What a run produced.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    #[serde(rename = "metrics")]
    pub summary: Summary,
    pub pacing: PacingStats,
    /// Wall-clock time of the whole run, s.
    pub wall_time: f64,
    /// Frames simulated (one per step, covering every controller).
    pub frames: u64,
    /// Numbers written to the complete recording (scalars, pose components, trail coordinates).
    pub values_logged: u64,
    /// What reached the live viewer, if there was one.
    pub live: Option<LiveReport>,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("could not start a thread: {0}")]
    Thread(#[from] std::io::Error),
    #[error("the simulation thread panicked")]
    Panicked,
    #[error("recording failed: {0}")]
    Record(#[from] rerun::RecordingStreamError),
    #[error("writing the recording failed ({0}): is the disk full, or the file gone?")]
    Write(String),
    /// What the run fed stopped it.
    #[error("{0}")]
    Observer(String),
}

/// How often a run checks that its complete recording is still being written.
const SINK_CHECK_PERIOD: Duration = Duration::from_millis(250);

/// Where a run's frames come from.
/// - Real time: a thread of its own, in small blocks (low latency), with room for 0.64 s of
///   them, so that a slow moment here never holds the simulation back.
/// - As fast as possible with a live viewer: a thread of its own too, in large blocks, two in
///   flight, so that the simulation refills the blocks handed back (warm memory).
/// - Otherwise, as fast as possible: stepped on this thread, each frame read where it is. A
///   thread of its own only handed every frame across the cores and competed for them with the
///   recording's writer (the record of paper.toml took 4-5 ms longer).
fn frames_of(scenario: &Scenario, recordings: &Recordings, options: &RunOptions) -> std::io::Result<FrameStream> {
    let stop = options.stop.clone();
    Ok(match options.pacing {
        Pacing::AsFastAsPossible if recordings.live.is_none() => sim::inline(scenario, stop),
        Pacing::AsFastAsPossible => sim::spawn(scenario.clone(), options.pacing, stop, 500, 2)?,
        Pacing::RealTime { .. } => sim::spawn(scenario.clone(), options.pacing, stop, 10, 64)?,
    })
}

/// Simulate `scenario` into `recordings`, and return the report. The complete recording is
/// finished (an `.rrd` gets its footer) before the run returns. The live stream is handed back,
/// if its viewer took everything, so that the caller decides when it is dropped (which stops a
/// served viewer); the report says what the viewer missed, and why.
pub fn run(
    scenario: &Scenario,
    recordings: Recordings,
    options: &RunOptions,
) -> Result<(RunReport, Option<RecordingStream>), RunError> {
    run_observed(scenario, recordings, options, &mut |_| Ok(()))
}

/// [`run`], handing every frame to `observe` as well (on this thread, in order). An error from
/// `observe` fails the run: it stops, and its complete recording is not finished.
pub fn run_observed(
    scenario: &Scenario,
    recordings: Recordings,
    options: &RunOptions,
    observe: &mut dyn FnMut(&sim::Frame) -> Result<(), String>,
) -> Result<(RunReport, Option<RecordingStream>), RunError> {
    let started = Instant::now();
    let mut stream = frames_of(scenario, &recordings, options)?;
    let mut complete = recordings
        .complete
        .map(|rec| Recorder::new(rec, scenario, Density::Complete, options.flush_rows))
        .transpose()?;
    let mut live = match recordings.live {
        Some(rec) => {
            let recorder = Recorder::new(rec, scenario, Density::Live, options.flush_rows)?;
            Some(LiveFeed::spawn(recorder)?)
        }
        None => None,
    };
    let mut summary = SummaryBuilder::new(scenario);
    let mut frames = 0u64;
    let mut last_check = Instant::now();
    let mut failure = None;
    while let Some(block) = stream.next_frames() {
        frames += block.len() as u64;
        for frame in block {
            summary.observe(frame);
            if let Err(reason) = observe(frame) {
                failure = Some(RunError::Observer(reason));
                break;
            }
        }
        if failure.is_some() {
            break;
        }
        if let Some(feed) = live.as_mut()
            && feed.offer(block)
            && feed.report().gaps == 1
        {
            (options.notify)(&format!(
                "the viewer is falling behind (at t = {:.3} s): thinning what it is sent, so that the \
                 simulation keeps its pace; the summary and any --save file are not thinned",
                block.first().map_or(0.0, |f| f.time)
            ));
        }
        if let Some(recorder) = complete.as_mut() {
            let mut result = recorder.record(block).map_err(RunError::from);
            // A sink that fails (disk full) stops writing silently: ask it, so the run stops
            // within a fraction of a second instead of simulating for nothing.
            if result.is_ok() && last_check.elapsed() > SINK_CHECK_PERIOD {
                last_check = Instant::now();
                result = recorder.check_sink().map_err(|e| RunError::Write(e.to_string()));
            }
            if let Err(e) = result {
                failure = Some(e);
            }
        }
        if failure.is_some() {
            break;
        }
    }
    let outcome = stream.finish().map_err(|sim::Panicked| RunError::Panicked)?;
    if let Some(e) = failure {
        return Err(e);
    }
    // The complete recording first: its file is whole (footer written) before any wait for a
    // live viewer, so that a second Ctrl-C during that wait cannot cost it.
    let values_logged = match complete {
        Some(recorder) => {
            let (rec, values) = recorder.finish()?;
            flush_whole(rec, &*options.reader_gone)?;
            values
        }
        None => 0,
    };
    let (live, live_report) = match live {
        Some(feed) => {
            let (rec, report) = feed.finish(options.viewer_timeout);
            (rec, Some(report))
        }
        None => (None, None),
    };
    let report = RunReport {
        summary: summary.finish(outcome.interrupted),
        pacing: outcome.pacing,
        wall_time: started.elapsed().as_secs_f64(),
        frames,
        values_logged,
        live: live_report,
    };
    Ok((report, live))
}

/// How often the last flush of a complete recording asks whether its reader has gone.
const READER_CHECK_PERIOD: Duration = Duration::from_millis(100);

/// Flush `rec` to its sink, then drop it (which writes the footer), failing as soon as
/// `reader_gone` says the pipe it is written to was closed. Rerun's writer stops at a closed pipe,
/// and a flush queued behind it, and the stream's drop, would wait for it forever: such a stream
/// is left to the end of the process.
fn flush_whole(rec: RecordingStream, reader_gone: &dyn Fn() -> bool) -> Result<(), RunError> {
    loop {
        match rec.flush_with_timeout(READER_CHECK_PERIOD) {
            Ok(()) => {
                drop(rec);
                return Ok(());
            }
            Err(rerun::sink::SinkFlushError::Timeout) if !reader_gone() => {}
            Err(rerun::sink::SinkFlushError::Timeout) => {
                std::mem::forget(rec);
                return Err(RunError::Write("the recording's reader closed its pipe".into()));
            }
            Err(e) => return Err(RunError::Write(e.to_string())),
        }
    }
}
