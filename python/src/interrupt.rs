//! Rust work that Ctrl-C can stop: it runs on a worker thread, detached from the interpreter,
//! while the calling thread (Python's main thread, where signals are handled) waits and checks
//! for a KeyboardInterrupt.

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
    if let Some(error) = interrupt {
        return Err(error);
    }
    value.map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("quadviz's worker thread panicked"))
}
