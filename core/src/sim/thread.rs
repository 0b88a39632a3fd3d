//! Frames in blocks: the [`Simulation`] stepped on a thread of its own, which hands them to a
//! bounded channel ([`spawn`]), or on the caller's ([`inline`]). A full channel blocks the
//! simulation: no frame is ever dropped.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, bounded};

use super::{Frame, Pacer, Pacing, PacingStats, Simulation};

use crate::scenario::Scenario;

/// Consecutive frames, sent together to keep channel traffic low.
pub type Block = Vec<Frame>;

/// How the simulation ended.
#[derive(Debug, Clone, Copy)]
pub struct ThreadOutcome {
    pub pacing: PacingStats,
    /// Stopped before the scenario's end: by the stop flag, or because the stream was dropped.
    pub interrupted: bool,
}

/// The simulation panicked.
#[derive(Debug, Clone, Copy)]
pub struct Panicked;

/// Steps the simulation into blocks, on whichever thread calls it.
struct Stepper {
    simulation: Simulation,
    pacer: Pacer,
    stop: Arc<AtomicBool>,
    block_len: usize,
    /// Whether the stop flag ended it.
    stopped: bool,
}

impl Stepper {
    fn new(scenario: &Scenario, pacing: Pacing, stop: Arc<AtomicBool>, block_len: usize) -> Self {
        Self {
            simulation: Simulation::new(scenario),
            pacer: Pacer::new(pacing, scenario.dt),
            stop,
            block_len,
            stopped: false,
        }
    }

    /// Fill `block` with the next frames, reusing its frames' memory; true if the run ended
    /// with them.
    fn fill(&mut self, block: &mut Block) -> bool {
        for filled in 0..self.block_len {
            let release = self.pacer.release(self.simulation.frame().time);
            match block.get_mut(filled) {
                Some(slot) => slot.clone_from(self.simulation.frame()),
                None => block.push(self.simulation.frame().clone()),
            }
            block[filled].release = release;
            self.stopped = self.stop.load(Ordering::SeqCst);
            if self.simulation.is_done() || self.stopped {
                block.truncate(filled + 1);
                return true;
            }
            self.simulation.advance();
        }
        block.truncate(self.block_len);
        false
    }

    /// `cut_off`: whoever took the frames stopped taking them before the end.
    fn outcome(&self, cut_off: bool) -> ThreadOutcome {
        ThreadOutcome {
            pacing: self.pacer.stats(),
            interrupted: self.stopped || cut_off,
        }
    }
}

/// Where the blocks come from.
enum Source {
    /// The simulation thread, and the way back for blocks that have been consumed, so their
    /// memory is reused.
    Thread {
        blocks: Receiver<Block>,
        recycle: Sender<Block>,
        handle: JoinHandle<ThreadOutcome>,
    },
    /// Stepped in [`FrameStream::next`]; `spare` is the block handed back.
    Inline {
        stepper: Box<Stepper>,
        spare: Option<Block>,
        ended: bool,
        panicked: bool,
    },
}

/// The frames of a run, block by block.
pub struct FrameStream {
    source: Source,
}

impl Iterator for FrameStream {
    type Item = Block;

    /// The next block; none once the simulation has finished.
    fn next(&mut self) -> Option<Block> {
        match &mut self.source {
            Source::Thread { blocks, .. } => blocks.recv().ok(),
            Source::Inline {
                stepper,
                spare,
                ended,
                panicked,
            } => {
                if *ended {
                    return None;
                }
                let mut block = spare.take().unwrap_or_else(|| Vec::with_capacity(stepper.block_len));
                // As a thread's panic ends its stream, so does one here.
                match catch_unwind(AssertUnwindSafe(|| stepper.fill(&mut block))) {
                    Ok(last) => {
                        *ended = last;
                        Some(block)
                    }
                    Err(_) => {
                        *ended = true;
                        *panicked = true;
                        None
                    }
                }
            }
        }
    }
}

impl FrameStream {
    /// Hand a consumed block back for reuse.
    pub fn recycle(&mut self, block: Block) {
        match &mut self.source {
            // The simulation may have ended; a block nobody takes back is simply freed.
            Source::Thread { recycle, .. } => {
                let _ = recycle.try_send(block);
            }
            Source::Inline { spare, .. } => *spare = Some(block),
        }
    }

    /// Stop taking frames (a thread blocked on a full channel then ends), and say how the
    /// simulation ended.
    pub fn finish(self) -> Result<ThreadOutcome, Panicked> {
        match self.source {
            Source::Thread { blocks, handle, .. } => {
                drop(blocks);
                handle.join().map_err(|_| Panicked)
            }
            Source::Inline {
                stepper,
                ended,
                panicked,
                ..
            } => match panicked {
                true => Err(Panicked),
                false => Ok(stepper.outcome(!ended)),
            },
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
        let mut stepper = Stepper::new(&scenario, pacing, stop, block_len);
        let mut block: Block = Vec::with_capacity(block_len);
        loop {
            let last = stepper.fill(&mut block);
            let next = recycled.try_recv().unwrap_or_else(|_| Vec::with_capacity(block_len));
            let taken = sender.send(std::mem::replace(&mut block, next)).is_ok();
            if last || !taken {
                return stepper.outcome(!taken);
            }
        }
    })?;
    Ok(FrameStream {
        source: Source::Thread {
            blocks,
            recycle,
            handle,
        },
    })
}

/// The simulation stepped on the caller's thread, a block per [`FrameStream::next`]: for a run
/// as fast as possible, where a thread of its own would only add hand-offs between cores.
pub fn inline(scenario: &Scenario, pacing: Pacing, stop: Arc<AtomicBool>, block_len: usize) -> FrameStream {
    FrameStream {
        source: Source::Inline {
            stepper: Box::new(Stepper::new(scenario, pacing, stop, block_len)),
            spare: None,
            ended: false,
            panicked: false,
        },
    }
}
