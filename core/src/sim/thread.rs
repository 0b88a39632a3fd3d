//! The simulation thread: steps the [`Simulation`] and hands frames, in blocks, to a bounded
//! channel. A full channel blocks the simulation: no frame is ever dropped.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, Sender, bounded};

use super::{Frame, Pacer, Pacing, PacingStats, Simulation};

use crate::scenario::Scenario;

/// Consecutive frames, sent together to keep channel traffic low.
pub type Block = Vec<Frame>;

/// How the simulation thread ended.
#[derive(Debug, Clone, Copy)]
pub struct ThreadOutcome {
    pub pacing: PacingStats,
    /// Stopped before the scenario's end: by the stop flag, or because the stream was dropped.
    pub interrupted: bool,
}

/// The receiving end of the simulation thread: blocks of frames, and the way back for blocks
/// that have been consumed, so their memory is reused.
pub struct FrameStream {
    blocks: Receiver<Block>,
    recycle: Sender<Block>,
}

impl FrameStream {
    /// The next block; none once the simulation thread has finished.
    pub fn next(&self) -> Option<Block> {
        self.blocks.recv().ok()
    }

    /// Hand a consumed block back for reuse.
    pub fn recycle(&self, block: Block) {
        // The simulation may have ended; a block nobody takes back is simply freed.
        let _ = self.recycle.try_send(block);
    }
}

/// Start the simulation thread. It stops at the scenario's end, when `stop` is set (Ctrl-C), or
/// when the stream is dropped. `block_len` frames go in each message; `capacity` messages may
/// wait in the channel.
pub fn spawn(
    scenario: Scenario,
    pacing: Pacing,
    stop: Arc<AtomicBool>,
    block_len: usize,
    capacity: usize,
) -> std::io::Result<(FrameStream, JoinHandle<ThreadOutcome>)> {
    let (sender, blocks) = bounded::<Block>(capacity);
    // Every block in flight fits here, so recycling never blocks and never allocates.
    let (recycle, recycled) = bounded::<Block>(capacity + 2);
    let handle = std::thread::Builder::new().name("simulation".into()).spawn(move || {
        let mut simulation = Simulation::new(&scenario);
        let mut pacer = Pacer::new(pacing, scenario.dt);
        let mut block: Block = Vec::with_capacity(block_len);
        let mut filled = 0;
        loop {
            let release = pacer.release(simulation.frame().time);
            match block.get_mut(filled) {
                Some(slot) => slot.clone_from(simulation.frame()),
                None => block.push(simulation.frame().clone()),
            }
            block[filled].release = release;
            filled += 1;
            let stopped = stop.load(Ordering::SeqCst);
            let last = simulation.is_done() || stopped;
            let mut receiver_alive = true;
            if filled >= block_len || last {
                block.truncate(filled);
                let next = recycled.try_recv().unwrap_or_else(|_| Vec::with_capacity(block_len));
                receiver_alive = sender.send(std::mem::replace(&mut block, next)).is_ok();
                filled = 0;
            }
            if last || !receiver_alive {
                return ThreadOutcome {
                    pacing: pacer.stats(),
                    interrupted: stopped || !receiver_alive,
                };
            }
            simulation.advance();
        }
    })?;
    Ok((FrameStream { blocks, recycle }, handle))
}
