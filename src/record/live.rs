//! A live viewer fed from its own thread, so that a viewer that falls behind never stalls the
//! simulation. The run offers it each block of frames; a block that finds the queue full is not
//! sent (the view is thinned), counted, and reported in the viewer's events log once frames get
//! through again. A file is never fed this way: it takes every frame, at whatever cost.

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError, bounded};
use rerun::RecordingStream;
use serde::Serialize;

use super::{RecordResult, Recorder};
use crate::sim::Frame;

/// Blocks of frames that may wait for the viewer's thread: about a third of a second at the
/// real-time block length (10 frames of 1 ms). Beyond that, the viewer has fallen behind.
pub const LIVE_QUEUE_BLOCKS: usize = 32;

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
    /// Frames sent to the viewer (before its display rates pick the samples it logs).
    pub frames_sent: u64,
    /// Frames not sent because the viewer had fallen behind.
    pub frames_thinned: u64,
    /// Separate stretches of frames not sent.
    pub gaps: u64,
    /// The first stretch not sent.
    pub first_gap: Option<Thinned>,
    /// Numbers logged to the viewer.
    pub values_logged: u64,
    /// Whether the viewer took everything it was sent by the end of the run (within the timeout).
    pub delivered: bool,
}

/// Frames for the viewer's thread, after any it was not sent.
struct Delivery {
    thinned: Option<Thinned>,
    frames: Vec<Frame>,
}

/// What the viewer's thread hands back: the stream (still open, so that a served recording
/// stays up), the numbers logged, and whether the final flush went through in time.
type Finished = RecordResult<(RecordingStream, u64, bool)>;

/// The feed of one live viewer.
pub struct LiveFeed {
    /// None once the viewer's thread has ended (a recording error, collected by `finish`).
    sender: Option<Sender<Delivery>>,
    done: Receiver<Finished>,
    _thread: JoinHandle<()>,
    /// Frames not sent since the last delivery.
    pending: Option<Thinned>,
    report: LiveReport,
}

impl LiveFeed {
    /// Start the viewer's thread around `recorder`. `timeout` bounds how long the final flush
    /// may wait for the viewer.
    pub fn spawn(recorder: Recorder, timeout: Duration) -> std::io::Result<Self> {
        let (sender, deliveries) = bounded::<Delivery>(LIVE_QUEUE_BLOCKS);
        let (finished, done) = bounded::<Finished>(1);
        let thread = std::thread::Builder::new().name("live viewer".into()).spawn(move || {
            // The run may have stopped waiting for us: nobody to tell then.
            let _ = finished.send(feed(recorder, &deliveries, timeout));
        })?;
        Ok(Self {
            sender: Some(sender),
            done,
            _thread: thread,
            pending: None,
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
            return self.thin(thinned);
        }
        let delivery = Delivery {
            thinned: self.pending.take(),
            frames: block.to_vec(),
        };
        match sender.try_send(delivery) {
            Ok(()) => {
                self.report.frames_sent += frames;
                false
            }
            Err(TrySendError::Full(delivery)) => {
                self.pending = delivery.thinned;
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
    /// the viewer to take it. The stream comes back unless the viewer's thread is still stuck
    /// sending to a viewer that does not read.
    pub fn finish(mut self, timeout: Duration) -> RecordResult<(Option<RecordingStream>, LiveReport)> {
        let deadline = Instant::now() + timeout;
        if let (Some(sender), Some(thinned)) = (&self.sender, self.pending.take()) {
            // Frames at the very end that were not sent: say so in the viewer's log too, if
            // there is room (a full queue means the viewer is not reading anyway).
            let _ = sender.try_send(Delivery {
                thinned: Some(thinned),
                frames: Vec::new(),
            });
        }
        drop(self.sender.take());
        let mut report = self.report;
        match self.done.recv_deadline(deadline + FLUSH_GRACE) {
            Ok(finished) => {
                let (rec, values, delivered) = finished?;
                report.values_logged = values;
                report.delivered = delivered;
                Ok((Some(rec), report))
            }
            Err(_) => Ok((None, report)),
        }
    }
}

/// Beyond the viewer's timeout, what the viewer's thread may take to report its own flush.
const FLUSH_GRACE: Duration = Duration::from_millis(500);

/// The viewer's thread: record what arrives, send it at least every [`SEND_PERIOD`], and at the
/// end flush it to the viewer, waiting at most `timeout`.
fn feed(mut recorder: Recorder, deliveries: &Receiver<Delivery>, timeout: Duration) -> Finished {
    let mut last_send = Instant::now();
    loop {
        match deliveries.recv_timeout(SEND_PERIOD) {
            Ok(Delivery { thinned, frames }) => {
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
    let delivered = rec.flush_with_timeout(timeout).is_ok();
    Ok((rec, values, delivered))
}
