//! A run's frames: the [`Simulation`] stepped on a thread of its own, which hands them in blocks
//! to a bounded channel ([`spawn`]), or on the caller's, read where they are ([`inline`]). A
//! full channel blocks the simulation: no frame is ever dropped.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, bounded};

use super::{Frame, Pacer, Pacing, PacingStats, Simulation};

use crate::scenario::Scenario;

/// Consecutive frames, sent together to keep channel traffic low.
type Block = Vec<Frame>;

/// How the simulation ended.
#[derive(Debug, Clone, Copy)]
pub struct StreamOutcome {
    pub pacing: PacingStats,
    /// Stopped before the scenario's end: by the stop flag, or because the stream was dropped.
    pub interrupted: bool,
}

/// The simulation panicked.
#[derive(Debug, Clone, Copy)]
pub struct Panicked;

/// Steps the simulation, on whichever thread calls it.
struct Stepper {
    simulation: Simulation,
    pacer: Pacer,
    stop: Arc<AtomicBool>,
    /// Whether the stop flag ended it.
    stopped: bool,
}

impl Stepper {
    fn new(scenario: &Scenario, pacing: Pacing, stop: Arc<AtomicBool>) -> Self {
        Self {
            simulation: Simulation::new(scenario),
            pacer: Pacer::new(pacing, scenario.dt),
            stop,
            stopped: false,
        }
    }

    /// Fill `block` with the next `len` frames, reusing its frames' memory; true if the run
    /// ended with them.
    fn fill(&mut self, block: &mut Block, len: usize) -> bool {
        for filled in 0..len {
            let release = self.pacer.release(self.simulation.frame().time);
            match block.get_mut(filled) {
                Some(slot) => slot.clone_from(self.simulation.frame()),
                None => block.push(self.simulation.frame().clone()),
            }
            block[filled].release = release;
            if self.ends_here() {
                block.truncate(filled + 1);
                return true;
            }
            self.simulation.advance();
        }
        block.truncate(len);
        false
    }

    /// Step to the next frame (`advance`: false for frame 0, which is already there); true if
    /// the run ends with it. As fast as possible, there is no release to put in the frame.
    fn step_inline(&mut self, advance: bool) -> bool {
        if advance {
            self.simulation.advance();
        }
        let _no_release = self.pacer.release(self.simulation.frame().time);
        self.ends_here()
    }

    /// Whether the run ends with the frame now: its last, or the stop flag set.
    fn ends_here(&mut self) -> bool {
        self.stopped = self.stop.load(Ordering::SeqCst);
        self.simulation.is_done() || self.stopped
    }

    /// `cut_off`: whoever took the frames stopped taking them before the end.
    fn outcome(&self, cut_off: bool) -> StreamOutcome {
        StreamOutcome {
            pacing: self.pacer.stats(),
            interrupted: self.stopped || cut_off,
        }
    }
}

/// Where the frames come from.
enum Producer {
    /// The simulation thread; the block being read, and the way back for blocks read, so that
    /// their memory is reused.
    Thread {
        blocks: Receiver<Block>,
        recycle: Sender<Block>,
        handle: JoinHandle<StreamOutcome>,
        current: Option<Block>,
    },
    /// Stepped in [`FrameStream::next_frames`], a frame at a time, read where it is.
    Inline {
        /// None if it panicked.
        stepper: Option<Box<Stepper>>,
        started: bool,
        ended: bool,
    },
}

/// The frames of a run, in order.
pub struct FrameStream {
    producer: Producer,
}

impl FrameStream {
    /// The next frames; none once the simulation has finished. From a thread, a block at a time
    /// (the block before goes back to it for reuse); stepped here, the simulation's own frame,
    /// uncopied.
    pub fn next_frames(&mut self) -> Option<&[Frame]> {
        match &mut self.producer {
            Producer::Thread {
                blocks,
                recycle,
                current,
                ..
            } => {
                if let Some(block) = current.take() {
                    // The simulation may have ended; a block nobody takes back is simply freed.
                    let _ = recycle.try_send(block);
                }
                *current = blocks.recv().ok();
                current.as_deref()
            }
            Producer::Inline {
                stepper,
                started,
                ended,
            } => {
                if *ended {
                    return None;
                }
                let running = stepper.as_mut()?;
                // As a thread's panic ends its stream, so does one here.
                let last = catch_unwind(AssertUnwindSafe(|| {
                    running.step_inline(std::mem::replace(started, true))
                }));
                match last {
                    Ok(last) => {
                        *ended = last;
                        stepper.as_deref().map(|s| std::slice::from_ref(s.simulation.frame()))
                    }
                    Err(_) => {
                        *ended = true;
                        *stepper = None;
                        None
                    }
                }
            }
        }
    }

    /// Stop taking frames (a thread blocked on a full channel then ends), and say how the
    /// simulation ended.
    pub fn finish(self) -> Result<StreamOutcome, Panicked> {
        match self.producer {
            Producer::Thread { blocks, handle, .. } => {
                drop(blocks);
                handle.join().map_err(|_| Panicked)
            }
            Producer::Inline { stepper, ended, .. } => stepper.map(|s| s.outcome(!ended)).ok_or(Panicked),
        }
    }
}

/// Start the simulation thread. It stops at the scenario's end, when `stop` is set (Ctrl-C), or
/// when the stream is finished. `block_len` frames go in each message; `capacity` messages may
/// wait in the channel.
pub fn spawn(
    scenario: Scenario,
    pacing: Pacing,
    stop: Arc<AtomicBool>,
    block_len: usize,
    capacity: usize,
) -> std::io::Result<FrameStream> {
    let (sender, blocks) = bounded::<Block>(capacity);
    // Every block in flight fits here, so recycling never blocks and never allocates.
    let (recycle, recycled) = bounded::<Block>(capacity + 2);
    let handle = std::thread::Builder::new().name("simulation".into()).spawn(move || {
        let mut stepper = Stepper::new(&scenario, pacing, stop);
        let mut block: Block = Vec::with_capacity(block_len);
        loop {
            let last = stepper.fill(&mut block, block_len);
            let next = recycled.try_recv().unwrap_or_else(|_| Vec::with_capacity(block_len));
            let taken = sender.send(std::mem::replace(&mut block, next)).is_ok();
            if last || !taken {
                return stepper.outcome(!taken);
            }
        }
    })?;
    Ok(FrameStream {
        producer: Producer::Thread {
            blocks,
            recycle,
            handle,
            current: None,
        },
    })
}

/// The simulation stepped on the caller's thread, a frame per [`FrameStream::next_frames`], as
/// fast as possible: for a run that nothing paces, where a thread of its own would only hand
/// every frame across the cores.
pub fn inline(scenario: &Scenario, stop: Arc<AtomicBool>) -> FrameStream {
    let stepper = catch_unwind(AssertUnwindSafe(|| {
        Box::new(Stepper::new(scenario, Pacing::AsFastAsPossible, stop))
    }));
    FrameStream {
        producer: Producer::Inline {
            stepper: stepper.ok(),
            started: false,
            ended: false,
        },
    }
}
