//! Rust work that Ctrl-C can stop: it runs on a worker thread, detached from the interpreter,
//! while the calling thread (Python's main thread, where signals are handled) waits and checks
//! for a KeyboardInterrupt.
//!
//! SIGTERM, which Python leaves at its default (the process ends at once, leaving a temporary
//! `.partial` file behind), stops the work the same way for as long as it runs, if nothing else
//! handles it; the process then ends as the signal would have ended it, its outputs settled.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread checks for a signal.
const SIGNAL_CHECK: Duration = Duration::from_millis(100);

/// Run `work` with a stop flag, set if Python is interrupted meanwhile; then return its value,
/// or the interrupt (after `work` stopped, keeping what it finished).
pub fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(Arc<AtomicBool>) -> T + Send) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let terminate = Terminate::catch()?;
    let (value, interrupt) = py.detach(|| {
        let waiter = std::thread::current();
        std::thread::scope(|scope| {
            let flag = Arc::clone(&stop);
            let worker = scope.spawn(move || {
                let value = work(flag);
                waiter.unpark();
                value
            });
            let mut interrupt = None;
            while !worker.is_finished() {
                std::thread::park_timeout(SIGNAL_CHECK);
                if terminate.received() {
                    stop.store(true, Ordering::SeqCst);
                }
                if interrupt.is_none()
                    && let Err(error) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::SeqCst);
                    interrupt = Some(error);
                }
            }
            (worker.join(), interrupt)
        })
    });
    terminate.finish();
    if let Some(error) = interrupt {
        return Err(error);
    }
    value.map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("quadviz's worker thread panicked"))
}

/// Run `work`, which writes nothing (a validation), on a thread of its own, and return its
/// value; or, at Ctrl-C, the KeyboardInterrupt at once, leaving the thread to finish alone and
/// its value to be dropped: a long validation (a spline through a million waypoints) has no
/// point at which to stop.
pub fn abandonable<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> T + Send + 'static) -> PyResult<T> {
    let (done, value) = std::sync::mpsc::sync_channel(1);
    std::thread::Builder::new()
        .name("quadviz-validate".into())
        .spawn(move || {
            let _ = done.send(work());
        })
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
    py.detach(move || {
        loop {
            match value.recv_timeout(SIGNAL_CHECK) {
                Ok(value) => return Ok(value),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Python::attach(|py| py.check_signals())?,
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "quadviz's validation thread panicked",
                    ));
                }
            }
        }
    })
}

/// SIGTERM caught while Rust works, where its disposition is the default.
struct Terminate {
    received: Arc<AtomicBool>,
    handler: Option<signal_hook::SigId>,
}

impl Terminate {
    fn catch() -> PyResult<Self> {
        let received = Arc::new(AtomicBool::new(false));
        // SAFETY: sigaction(2) with no new action only reads the current one into `current`.
        let default = unsafe {
            let mut current: libc::sigaction = std::mem::zeroed();
            libc::sigaction(libc::SIGTERM, std::ptr::null(), &mut current) == 0 && current.sa_sigaction == libc::SIG_DFL
        };
        let handler = match default {
            true => Some(signal_hook::flag::register(libc::SIGTERM, Arc::clone(&received))?),
            false => None,
        };
        Ok(Self { received, handler })
    }

    fn received(&self) -> bool {
        self.received.load(Ordering::SeqCst)
    }

    /// Give SIGTERM back its default, and if it came, end the process as it would have.
    fn finish(self) {
        if let Some(handler) = self.handler {
            signal_hook::low_level::unregister(handler);
            if self.received() {
                let _ = signal_hook::low_level::emulate_default_handler(libc::SIGTERM);
            }
        }
    }
}
