//! Runs end to end: the simulation thread feeding its consumers (the recorder, the summary) until
//! the scenario ends or a stop is requested; or, with nothing to record, the simulation driven
//! directly. Used by the binary, the benchmarks and the tests.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use rerun::RecordingStream;
use serde::Serialize;

use crate::record::Recorder;
use crate::scenario::Scenario;
use crate::sim::{self, Pacing, PacingStats, Simulation};
use crate::summary::{Summary, SummaryBuilder};

/// How a run is driven.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub pacing: Pacing,
    /// Set from outside (a signal handler) to stop the run early, cleanly.
    pub stop: Arc<AtomicBool>,
    /// Rows per series buffered before the recorder sends a block.
    pub flush_rows: usize,
    /// Ask the sink every 250 ms whether it still writes (files: a full disk shows there). Off
    /// for live viewers, whose flush waits on the network.
    pub check_sink: bool,
}

impl RunOptions {
    pub fn new(pacing: Pacing) -> Self {
        Self {
            pacing,
            stop: Arc::new(AtomicBool::new(false)),
            flush_rows: crate::record::DEFAULT_FLUSH_ROWS,
            check_sink: true,
        }
    }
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
    /// Numbers written to the recording (scalars, pose components, trail coordinates).
    pub values_logged: u64,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("could not start the simulation thread: {0}")]
    Thread(#[from] std::io::Error),
    #[error("the simulation thread panicked")]
    Panicked,
    #[error("recording failed: {0}")]
    Record(#[from] rerun::RecordingStreamError),
    #[error("writing the recording failed ({0}): is the disk full, or the file gone?")]
    Write(String),
}

/// How often a run checks that its recording is still being written.
const SINK_CHECK_PERIOD: Duration = Duration::from_millis(250);

/// Simulate `scenario`, recording into `rec` if given, and return the report. The stream is
/// handed back so the caller decides when it is dropped (which finalises an `.rrd`).
pub fn run(
    scenario: &Scenario,
    rec: Option<RecordingStream>,
    options: &RunOptions,
) -> Result<(RunReport, Option<RecordingStream>), RunError> {
    let started = Instant::now();
    let live = matches!(options.pacing, Pacing::RealTime { .. });
    // Live viewers want small blocks (low latency); files want large ones (low overhead).
    let block_len = if live { 10 } else { 500 };
    let (stream, handle) = sim::spawn(scenario.clone(), options.pacing, options.stop.clone(), block_len, 64)?;
    let mut recorder = rec
        .map(|rec| Recorder::new(rec, scenario, options.flush_rows))
        .transpose()?;
    let mut summary = SummaryBuilder::new(scenario);
    let mut frames = 0u64;
    let (mut last_send, mut last_check) = (Instant::now(), Instant::now());
    let mut failure = None;
    while let Some(block) = stream.next() {
        frames += block.len() as u64;
        for frame in &block {
            summary.observe(frame);
        }
        let Some(recorder) = recorder.as_mut() else {
            stream.recycle(block);
            continue;
        };
        let mut result = recorder.record(&block).map_err(RunError::from);
        if result.is_ok() && live && last_send.elapsed() > Duration::from_millis(50) {
            last_send = Instant::now();
            result = recorder.send().map_err(RunError::from);
        }
        // A sink that fails (disk full) stops writing silently: ask it, so the run stops within
        // a fraction of a second instead of simulating for nothing.
        if result.is_ok() && options.check_sink && last_check.elapsed() > SINK_CHECK_PERIOD {
            last_check = Instant::now();
            result = recorder.check_sink().map_err(|e| RunError::Write(e.to_string()));
        }
        stream.recycle(block);
        if let Err(e) = result {
            failure = Some(e);
            break;
        }
    }
    drop(stream);
    let outcome = handle.join().map_err(|_| RunError::Panicked)?;
    if let Some(e) = failure {
        return Err(e);
    }
    let (rec, values_logged) = match recorder.map(Recorder::finish).transpose()? {
        Some((rec, values)) => (Some(rec), values),
        None => (None, 0),
    };
    let report = RunReport {
        summary: summary.finish(outcome.interrupted),
        pacing: outcome.pacing,
        wall_time: started.elapsed().as_secs_f64(),
        frames,
        values_logged,
    };
    Ok((report, rec))
}

/// Simulate `scenario` to its end on this thread, unpaced and unrecorded, and summarise it.
pub fn run_headless(scenario: &Scenario) -> Summary {
    let mut summary = SummaryBuilder::new(scenario);
    Simulation::new(scenario).run_to_end(|frame| summary.observe(frame));
    summary.finish(false)
}
