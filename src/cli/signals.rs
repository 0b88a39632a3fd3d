//! What SIGINT and SIGTERM do: the first stops the run at the next step (so the stream is
//! dropped properly and an .rrd gets its footer); a second ends the process at once.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

pub struct Signals {
    /// Set by either signal; the simulation thread polls it.
    pub stop: Arc<AtomicBool>,
    /// The number of the first signal received, 0 if none.
    received: Arc<AtomicUsize>,
}

impl Signals {
    /// Install the handlers; call it first thing, so that a signal at any moment stops the run
    /// cleanly instead of killing it.
    pub fn install() -> std::io::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let received = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM] {
            // Order matters: the shutdown fires only once `stop` was set by an earlier signal.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, stop.clone())?;
            signal_hook::flag::register(sig, stop.clone())?;
            signal_hook::flag::register_usize(sig, received.clone(), sig as usize)?;
        }
        Ok(Self { stop, received })
    }

    /// 0, or 128 + the signal that stopped the run (130 for SIGINT, 143 for SIGTERM).
    pub fn exit_code(&self) -> ExitCode {
        match self.received.load(Ordering::SeqCst) {
            0 => ExitCode::SUCCESS,
            sig => ExitCode::from(128 + sig as u8),
        }
    }
}
