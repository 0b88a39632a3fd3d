//! How a command fails (and so its exit code), and the reads and writes every command shares.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context as _;

use crate::output::{self, Output};

/// Why a plan could not be carried out. Each kind has its exit code.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// The scenario is not valid (exit 2).
    #[error("{0}")]
    BadInput(String),
    /// The run failed (exit 1): the message says why.
    #[error("quadviz: {}", causes(.0))]
    Run(anyhow::Error),
}

/// An error and its causes on one line, each said once: a library error often repeats its
/// source's text in its own ("External: No such file … : No such file …").
fn causes(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let said = cause.to_string();
        if text.contains(said.as_str()) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&said);
    }
    text
}

/// An output that cannot be written is a usage error, found before anything runs.
impl From<output::OutputError> for Failure {
    fn from(e: output::OutputError) -> Self {
        Failure::BadInput(format!("quadviz: {e}"))
    }
}

impl Failure {
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::BadInput(_) => 2,
            Failure::Run(_) => 1,
        }
    }

    /// A stop that ended the wait for a FIFO's reader: the command ends as the signal asked
    /// (128 + its number), not as a failure.
    pub fn is_stop(&self) -> bool {
        let no_reader = |cause: &(dyn std::error::Error + 'static)| {
            cause
                .downcast_ref::<std::io::Error>()
                .and_then(std::io::Error::get_ref)
                .is_some_and(|inner| inner.is::<output::NoReader>())
        };
        matches!(self, Failure::Run(e) if e.chain().any(no_reader))
    }
}

/// `read(path)` (an input: a file, a FIFO, standard input) on a thread of its own, so that a
/// signal stops the wait at once even when the read blocks; none, said on stderr, if it did.
pub fn read_input<T: Send + 'static>(stop: &AtomicBool, path: &Path, read: fn(&Path) -> T) -> Option<T> {
    let (done, result) = crossbeam_channel::bounded(1);
    let owned = path.to_owned();
    // A reader blocked for good is left behind: the process exits without it.
    let spawned = std::thread::Builder::new()
        .name("input".into())
        .spawn(move || done.send(read(&owned)).ok());
    let value = spawned.ok().and_then(|_| {
        loop {
            match result.recv_timeout(Duration::from_millis(20)) {
                Ok(value) => break Some(value),
                Err(crossbeam_channel::RecvTimeoutError::Disconnected) => break None,
                Err(crossbeam_channel::RecvTimeoutError::Timeout) if stop.load(Ordering::SeqCst) => break None,
                Err(crossbeam_channel::RecvTimeoutError::Timeout) => {}
            }
        }
    });
    if value.is_none() {
        eprintln!("quadviz: stopped while reading {}; nothing was run", path.display());
    }
    value
}

/// Write a summary (a run's or a campaign's) as JSON to `output` (a FIFO once it has a reader,
/// or until `stop`).
pub fn write_summary(output: &Output, summary: &impl serde::Serialize, stop: &AtomicBool) -> anyhow::Result<()> {
    let json = serde_json::to_string_pretty(summary).context("encoding the summary")?;
    output
        .write((json + "\n").as_bytes(), stop)
        .with_context(|| format!("writing the summary to {}", output.path().display()))
}
