//! A live viewer fed from its own thread, so that a viewer that falls behind never stalls the
//! simulation. The run offers it each block of frames; a block that finds the queue full is not
//! sent (the view is thinned), counted, and reported in the viewer's events log once frames get
//! through again. A file is never fed this way: it takes every frame, at whatever cost.

use std::sync::{Arc, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError, bounded};
use rerun::RecordingStream;
use rerun::sink::SinkFlushError;
use serde::Serialize;

use super::{RecordResult, Recorder};
use crate::sim::Frame;

/// Blocks of frames that may wait for the viewer's thread: about a third of a second at the
/// real-time block length (10 frames of 1 ms; unpaced runs send 500-frame blocks). Beyond that,
/// the viewer has fallen behind.
const LIVE_QUEUE_BLOCKS: usize = 32;

/// The batcher of a live viewer's stream: small batches, and only a little may wait inside
/// Rerun (about a second of display-rate data, or a few hundred ms of every step): beyond
/// that the viewer has fallen behind, and the run thins what it is sent instead of letting the
/// view lag further.
pub const LIVE_BATCHER: rerun::log::ChunkBatcherConfig = rerun::log::ChunkBatcherConfig {
    max_bytes_in_flight: 1024 * 1024,
    ..rerun::log::ChunkBatcherConfig::LOW_LATENCY
};

/// How often the viewer's thread sends what it has buffered: low latency for the person watching.
const SEND_PERIOD: Duration = Duration::from_millis(50);

/// A stretch of frames a viewer was not sent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thinned {
    /// Simulated time of the first frame not sent, s.
    pub from: f64,
    /// Simulated time of the last frame not sent, s.
    pub to: f64,
    /// Frames not sent.
    pub frames: u64,
}

impl Thinned {
    /// This stretch followed by a later one.
    pub fn merge(self, later: Thinned) -> Thinned {
        Thinned {
            from: self.from,
            to: later.to,
            frames: self.frames + later.frames,
        }
    }
}

/// What reached a live viewer.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LiveReport {
    /// Frames queued for the viewer (its display rates then pick the samples it logs).
    pub frames_sent: u64,
    /// Frames not queued because the viewer had fallen behind.
    pub frames_thinned: u64,
    /// Separate stretches of frames not queued.
    pub gaps: u64,
    /// The first stretch not queued.
    pub first_gap: Option<Thinned>,
    /// Numbers the viewer's recorder logged (0 if its thread never finished).
    pub values_logged: u64,
    /// Whether the viewer took everything it was sent by the end of the run (within the timeout).
    pub delivered: bool,
    /// Why not, when it did not.
    pub failure: Option<String>,
}

/// Frames for the viewer's thread, after any it was not sent.
struct Delivery {
    thinned: Option<Thinned>,
    /// Frames of the stretch not sent that carry a controller's fault: an event the viewer must
    /// not miss.
    faults: Vec<Frame>,
    frames: Vec<Frame>,
}

/// What the viewer's thread hands back: the stream (still open, so that a served recording
/// stays up), the numbers logged, and how the final flush went.
type Finished = RecordResult<(RecordingStream, u64, Result<(), SinkFlushError>)>;

/// The feed of one live viewer.
pub struct LiveFeed {
    /// None once the viewer's thread has ended (a recording error, collected by `finish`).
    sender: Option<Sender<Delivery>>,
    done: Receiver<Finished>,
    /// When the final flush must be done by; set by `finish`, read by the viewer's thread.
    deadline: Arc<OnceLock<Instant>>,
    _thread: JoinHandle<()>,
    /// Frames not sent since the last delivery, and those of them with a fault.
    pending: Option<Thinned>,
    pending_faults: Vec<Frame>,
    report: LiveReport,
}

impl LiveFeed {
    /// Start the viewer's thread around `recorder`.
    pub fn spawn(recorder: Recorder) -> std::io::Result<Self> {
        let (sender, deliveries) = bounded::<Delivery>(LIVE_QUEUE_BLOCKS);
        let (finished, done) = bounded::<Finished>(1);
        let deadline = Arc::new(OnceLock::new());
        let thread = {
            let deadline = deadline.clone();
            std::thread::Builder::new().name("live viewer".into()).spawn(move || {
                // The run may have stopped waiting for us: nobody to tell then.
                let _ = finished.send(feed(recorder, &deliveries, &deadline));
            })?
        };
        Ok(Self {
            sender: Some(sender),
            done,
            deadline,
            _thread: thread,
            pending: None,
            pending_faults: Vec::new(),
            report: LiveReport::default(),
        })
    }

    /// Offer a block of frames: queued for the viewer if there is room, else not sent. Never
    /// waits. True when this block starts a stretch the viewer is not sent.
    pub fn offer(&mut self, block: &[Frame]) -> bool {
        let (Some(sender), Some(first), Some(last)) = (&self.sender, block.first(), block.last()) else {
            return false;
        };
        let frames = block.len() as u64;
        let thinned = Thinned {
            from: first.time,
            to: last.time,
            frames,
        };
        // One producer: a queue with room now still has room for the send below.
        if sender.is_full() {
            self.pending_faults
                .extend(block.iter().filter(|f| !f.faults.is_empty()).cloned());
            return self.thin(thinned);
        }
        let delivery = Delivery {
            thinned: self.pending.take(),
            faults: std::mem::take(&mut self.pending_faults),
            frames: block.to_vec(),
        };
        match sender.try_send(delivery) {
            Ok(()) => {
                self.report.frames_sent += frames;
                false
            }
            Err(TrySendError::Full(delivery)) => {
                (self.pending, self.pending_faults) = (delivery.thinned, delivery.faults);
                self.pending_faults
                    .extend(block.iter().filter(|f| !f.faults.is_empty()).cloned());
                self.thin(thinned)
            }
            Err(TrySendError::Disconnected(_)) => {
                self.sender = None;
                false
            }
        }
    }

    /// What has reached the viewer so far.
    pub fn report(&self) -> &LiveReport {
        &self.report
    }

    fn thin(&mut self, thinned: Thinned) -> bool {
        let starts = self.pending.is_none();
        self.pending = Some(self.pending.map_or(thinned, |earlier| earlier.merge(thinned)));
        self.report.frames_thinned += thinned.frames;
        if starts {
            self.report.gaps += 1;
        }
        if self.report.gaps == 1 {
            self.report.first_gap = self.pending;
        }
        starts
    }

    /// The run has ended: let the viewer's thread send the rest, waiting at most `timeout` for
    /// the viewer to take it. The stream comes back only if the viewer took everything: dropping
    /// one that still holds data waits without end (Rerun's gRPC client flushes on drop), so such
    /// a stream is left to the process's exit.
    pub fn finish(mut self, timeout: Duration) -> (Option<RecordingStream>, LiveReport) {
        let deadline = Instant::now() + timeout;
        let _ = self.deadline.set(deadline);
        if let Some(sender) = &self.sender
            && (self.pending.is_some() || !self.pending_faults.is_empty())
        {
            // The last stretch not sent, and its faults: for the viewer's log too, waiting for
            // room no longer than the viewer has anyway.
            let _ = sender.send_deadline(
                Delivery {
                    thinned: self.pending.take(),
                    faults: std::mem::take(&mut self.pending_faults),
                    frames: Vec::new(),
                },
                deadline,
            );
        }
        drop(self.sender.take());
        let mut report = self.report;
        let failure = match self.done.recv_deadline(deadline + FLUSH_GRACE) {
            Ok(Ok((rec, values, flushed))) => {
                report.values_logged = values;
                match flushed {
                    Ok(()) => {
                        report.delivered = true;
                        return (Some(rec), report);
                    }
                    Err(e) => {
                        std::mem::forget(rec);
                        match e {
                            SinkFlushError::Timeout => format!(
                                "the viewer did not take the recording within {:.0} s of the run's end",
                                timeout.as_secs_f64()
                            ),
                            e => format!("the viewer is gone: {e}"),
                        }
                    }
                }
            }
            Ok(Err(e)) => format!("recording to the viewer failed: {e}"),
            Err(_) => format!(
                "the viewer did not take the recording within {:.0} s of the run's end",
                timeout.as_secs_f64()
            ),
        };
        report.failure = Some(failure);
        (None, report)
    }
}

/// Beyond the viewer's timeout, what the viewer's thread may take to report its own flush.
const FLUSH_GRACE: Duration = Duration::from_millis(500);

/// The viewer's thread: record what arrives, send it at least every [`SEND_PERIOD`], and at the
/// end flush it to the viewer, by the deadline `finish` set.
fn feed(mut recorder: Recorder, deliveries: &Receiver<Delivery>, deadline: &OnceLock<Instant>) -> Finished {
    let mut last_send = Instant::now();
    loop {
        match deliveries.recv_timeout(SEND_PERIOD) {
            Ok(Delivery {
                thinned,
                faults,
                frames,
            }) => {
                recorder.record(&faults)?;
                if let Some(thinned) = thinned {
                    recorder.note_thinned(thinned)?;
                }
                recorder.record(&frames)?;
                if last_send.elapsed() >= SEND_PERIOD {
                    recorder.send()?;
                    last_send = Instant::now();
                }
            }
            Err(RecvTimeoutError::Timeout) => {
                recorder.send()?;
                last_send = Instant::now();
            }
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    let (rec, values) = recorder.finish()?;
    // `finish` sets the deadline before it lets the queue close, which is how we got here.
    let left = deadline
        .get()
        .map_or(Duration::ZERO, |d| d.saturating_duration_since(Instant::now()));
    let flushed = rec.flush_with_timeout(left);
    Ok((rec, values, flushed))
}
