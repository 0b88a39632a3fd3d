//! What SIGINT and SIGTERM do: the first stops the run at the next step, or the campaign at the
//! next runs, so that every output is finished (an .rrd gets its footer) and what ran is kept; a
//! second ends the process at once, once the outputs still being written are settled: a results
//! file is finished with the runs already written, anything else is removed and the previous file
//! left as it was ([`crate::output::settle`]), and stderr says which.
//!
//! A process started with SIGINT ignored keeps ignoring it, as shells, Python and the POSIX
//! utilities do: that is how a shell keeps a terminal's Ctrl-C away from its background jobs
//! (`quadviz … &` in a script, `nohup`-style wrappers, `env --ignore-signal=INT`). Such a run
//! still stops cleanly on SIGTERM.

use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use signal_hook::consts::{SIGINT, SIGTERM};

/// How long a second signal waits for a results file to be finished.
const SETTLE_LIMIT: Duration = Duration::from_secs(5);

pub struct Signals {
    /// Set by the first signal; the simulation thread and the campaign poll it.
    pub stop: Arc<AtomicBool>,
    /// The number of the first signal received, 0 if none.
    received: Arc<AtomicUsize>,
    /// Set by a second signal, whose thread then settles the outputs and ends the process.
    hard: Arc<AtomicBool>,
}

impl Signals {
    /// Install the handlers; call it first thing, so that a signal at any moment stops the run
    /// cleanly instead of killing it.
    pub fn install() -> std::io::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let received = Arc::new(AtomicUsize::new(0));
        let handled: &[libc::c_int] = if ignored_at_start(SIGINT)? {
            &[SIGTERM]
        } else {
            &[SIGINT, SIGTERM]
        };
        let mut incoming = signal_hook::iterator::Signals::new(handled)?;
        let hard = Arc::new(AtomicBool::new(false));
        let (stop_, received_, hard_) = (stop.clone(), received.clone(), hard.clone());
        std::thread::Builder::new().name("signals".into()).spawn(move || {
            for signal in incoming.forever() {
                if received_
                    .compare_exchange(0, signal as usize, Ordering::SeqCst, Ordering::SeqCst)
                    .is_ok()
                {
                    stop_.store(true, Ordering::SeqCst);
                    continue;
                }
                hard_.store(true, Ordering::SeqCst);
                eprintln!("quadviz: a second signal: stopping at once");
                for line in crate::output::settle(Instant::now() + SETTLE_LIMIT) {
                    eprintln!("quadviz: {line}");
                }
                std::process::exit(128 + signal);
            }
        })?;
        Ok(Self { stop, received, hard })
    }

    /// If a second signal is being handled, wait for its thread to end the process: the outcome
    /// of the work it cut short (an error from a writer it finished) is not to be reported.
    pub fn yield_to_hard_stop(&self) {
        if self.hard.load(Ordering::SeqCst) {
            loop {
                std::thread::park();
            }
        }
    }

    /// 0, or 128 + the signal that stopped the run (130 for SIGINT, 143 for SIGTERM).
    pub fn exit_code(&self) -> ExitCode {
        match self.received.load(Ordering::SeqCst) {
            0 => ExitCode::SUCCESS,
            sig => ExitCode::from(128 + sig as u8),
        }
    }
}

/// Whether `signal` was set to be ignored when the process started (inherited through exec).
fn ignored_at_start(signal: libc::c_int) -> std::io::Result<bool> {
    // SAFETY: sigaction(2) with no new action only reads the current one into `current`, a
    // zeroed sigaction that it fills.
    let mut current: libc::sigaction = unsafe { std::mem::zeroed() };
    if unsafe { libc::sigaction(signal, std::ptr::null(), &mut current) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(current.sa_sigaction == libc::SIG_IGN)
}
