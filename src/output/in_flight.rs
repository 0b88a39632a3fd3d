//! The outputs still being written, for a hard stop (a second signal) to settle before the
//! process exits: temporary files to remove, so that the previous file stays untouched, and
//! results files to finish, so that the runs already done are kept. Process-wide, as signals are.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::Instant;

/// Finishes an output by the deadline, or removes it; says which.
pub type Finisher = Box<dyn FnOnce(Instant) -> String + Send>;

pub(super) enum Entry {
    /// A temporary file that becomes `target` when committed.
    Remove {
        temp: PathBuf,
        target: PathBuf,
    },
    Finish(Finisher),
}

static ENTRIES: Mutex<Vec<(u64, Entry)>> = Mutex::new(Vec::new());
/// What was finished before the hard stop and is worth saying then (a results file's runs).
static DONE: Mutex<Vec<String>> = Mutex::new(Vec::new());
static NEXT: AtomicU64 = AtomicU64::new(0);

/// The registry, locked. A panic elsewhere while holding it leaves a list that is still whole.
pub(super) fn hold() -> MutexGuard<'static, Vec<(u64, Entry)>> {
    ENTRIES.lock().unwrap_or_else(PoisonError::into_inner)
}

/// An output in the registry until dropped.
#[derive(Debug)]
pub struct Registration(u64);

impl Registration {
    fn add(entry: Entry) -> Self {
        let id = NEXT.fetch_add(1, Ordering::Relaxed);
        hold().push((id, entry));
        Self(id)
    }

    /// On a hard stop, remove `temp` (it was to become `target`).
    pub(super) fn remove(temp: PathBuf, target: PathBuf) -> Self {
        Self::add(Entry::Remove { temp, target })
    }

    /// On a hard stop, call `finish`.
    pub fn finish(finish: Finisher) -> Self {
        Self::add(Entry::Finish(finish))
    }
}

impl Registration {
    /// Leave the registry, whose lock the caller holds.
    pub(super) fn leave(self, entries: &mut Vec<(u64, Entry)>) {
        entries.retain(|(id, _)| *id != self.0);
        std::mem::forget(self);
    }
}

impl Drop for Registration {
    fn drop(&mut self) {
        hold().retain(|(id, _)| *id != self.0);
    }
}

/// Say `line` if a hard stop comes later: what an output that was finished holds.
pub fn note_finished(line: String) {
    DONE.lock().unwrap_or_else(PoisonError::into_inner).push(line);
}

/// Settle every output in flight: remove the temporary files now, then let each finisher keep
/// what it can by `deadline`. Returns a line for each, for stderr. Called once, by the hard
/// stop, right before the process exits.
pub fn settle(deadline: Instant) -> Vec<String> {
    let mut lines = Vec::new();
    let finishers: Vec<Finisher> = {
        let mut entries = hold();
        let mut finishers = Vec::new();
        for (_, entry) in entries.drain(..) {
            match entry {
                Entry::Remove { temp, target } => {
                    let _ = std::fs::remove_file(&temp);
                    let previous = if target.exists() {
                        format!("the previous {} is untouched", target.display())
                    } else {
                        "nothing was written there".to_owned()
                    };
                    lines.push(format!(
                        "{}: not finished, so not written; {previous}",
                        target.display()
                    ));
                }
                Entry::Finish(finish) => finishers.push(finish),
            }
        }
        finishers
    };
    let finished: Vec<String> = finishers.into_iter().map(|finish| finish(deadline)).collect();
    lines.extend(std::mem::take(
        &mut *DONE.lock().unwrap_or_else(PoisonError::into_inner),
    ));
    lines.extend(finished.into_iter().filter(|line| !line.is_empty()));
    lines
}
