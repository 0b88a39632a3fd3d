//! The simulation thread: steps the [`Simulation`] and hands frames, in blocks, to a bounded
//! channel. A full channel blocks the simulation: no frame is ever dropped.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use crossbeam_channel::{Receiver, bounded};

use super::{Frame, Pacer, Pacing, PacingStats, Simulation};
use crate::metrics::Metrics;
use crate::scenario::Scenario;

/// Consecutive frames, sent together to keep channel traffic low.
pub type Block = Vec<Frame>;

/// What the simulation thread returns when it ends.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub metrics: Metrics,
    pub pacing: PacingStats,
}

/// Start the simulation thread. It stops at the scenario's end, when `stop` is set (Ctrl-C), or
/// when the receiver is dropped. `block_len` frames go in each message; `capacity` messages may
/// wait in the channel.
pub fn spawn(
    scenario: Scenario,
    pacing: Pacing,
    stop: Arc<AtomicBool>,
    block_len: usize,
    capacity: usize,
) -> std::io::Result<(Receiver<Block>, JoinHandle<RunOutcome>)> {
    let (sender, receiver) = bounded::<Block>(capacity);
    let handle = std::thread::Builder::new().name("simulation".into()).spawn(move || {
        let mut simulation = Simulation::new(&scenario);
        let mut pacer = Pacer::new(pacing, scenario.dt);
        let mut block = Vec::with_capacity(block_len);
        let mut receiver_alive = true;
        loop {
            let release = pacer.release(simulation.frame().time);
            block.push(Frame {
                release,
                ..simulation.frame().clone()
            });
            let interrupted = stop.load(Ordering::SeqCst);
            let last = simulation.is_done() || interrupted;
            if block.len() >= block_len || last {
                let full = std::mem::replace(&mut block, Vec::with_capacity(block_len));
                receiver_alive = sender.send(full).is_ok();
            }
            if last || !receiver_alive {
                let mut metrics = simulation.metrics().clone();
                metrics.interrupted = interrupted || !receiver_alive;
                metrics.finish();
                return RunOutcome {
                    metrics,
                    pacing: pacer.stats(),
                };
            }
            simulation.advance();
        }
    })?;
    Ok((receiver, handle))
}
