//! A file's pages sent to the disk while the file is still being written, so that the sync
//! before it replaces the user's file waits only for the last of them. Synced at the end
//! alone, a 10 MB recording held the run up for about as long again as its simulation took.

use std::fs::File;
use std::io;
use std::os::fd::AsRawFd as _;
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::Duration;

/// How often the pages written since are sent on.
const PERIOD: Duration = Duration::from_millis(5);

/// Sends `file`'s written pages to the disk every [`PERIOD`] until dropped.
pub(super) struct WriteBack {
    stop: Option<Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl WriteBack {
    pub(super) fn start(file: &File) -> io::Result<Self> {
        let file = file.try_clone()?;
        let (stop, stopped) = mpsc::channel::<()>();
        let thread = std::thread::Builder::new().name("write-back".into()).spawn(move || {
            // Ends when the sender is dropped.
            while let Err(RecvTimeoutError::Timeout) = stopped.recv_timeout(PERIOD) {
                // SAFETY: a valid descriptor, owned by this thread. The call only starts the
                // writes; a failure costs the head start, and the final sync reports errors.
                unsafe { libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE) };
            }
        })?;
        Ok(Self {
            stop: Some(stop),
            thread: Some(thread),
        })
    }
}

impl Drop for WriteBack {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(thread) = self.thread.take() {
            // The loop cannot panic; a join error would only mean it had.
            let _ = thread.join();
        }
    }
}
