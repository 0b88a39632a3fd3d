//! Rows streamed to the results file. The file is written beside its path and takes it only when
//! finished, with its provenance, so that a file of that name is always whole; a hard stop
//! finishes it with the runs already written, or, failing that within its time, leaves the
//! previous file untouched. A stopped campaign never replaces a complete result: its partial
//! file goes beside it, as `NAME.partial.parquet` ([`beside`]).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use super::provenance::Provenance;
use super::reader::ResultsReader;
use super::results::{Row, batch, schema};
use crate::output::{Output, Pending, Registration, note_finished};

/// Rows per row group: large enough that the footer stays small up to 10⁸ runs, small enough
/// that the rows buffered for the next group take a few MB.
const ROW_GROUP_ROWS: usize = 65_536;

pub struct ResultsWriter {
    open: Arc<Open>,
    schema: SchemaRef,
    /// The varied columns.
    columns: Vec<String>,
    /// Until closed, a hard stop finishes the file through this.
    registration: Option<Registration>,
}

/// What the writer and a hard stop share.
struct Open {
    output: Output,
    /// Both none once finished, by whichever came first.
    file: Mutex<Writing>,
    provenance: Provenance,
    runs_written: AtomicU64,
    /// The temporary file (none in place), for a hard stop that cannot wait to remove.
    temp: Option<std::path::PathBuf>,
}

impl ResultsWriter {
    /// A FIFO is opened once it has a reader, or fails once `stop` is set.
    pub fn create(
        output: &Output,
        columns: &[String],
        provenance: Provenance,
        stop: &AtomicBool,
    ) -> anyhow::Result<Self> {
        let schema = schema(columns);
        let properties = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .build();
        let mut pending = output.begin_unregistered(stop)?;
        let file = pending.file().try_clone()?;
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(properties))?;
        let temp = (!output.in_place()).then(|| pending.path().to_owned());
        let open = Arc::new(Open {
            temp,
            output: output.clone(),
            file: Mutex::new(Some((writer, pending))),
            provenance,
            runs_written: AtomicU64::new(0),
        });
        let shared = open.clone();
        let registration = Registration::finish(Box::new(move |deadline| shared.settle(deadline)));
        Ok(Self {
            open,
            schema,
            columns: columns.to_vec(),
            registration: Some(registration),
        })
    }

    /// Write the rows of `runs` whole runs.
    pub fn write(&mut self, rows: &[Row], runs: u64) -> anyhow::Result<()> {
        let batch = batch(&self.schema, &self.columns, rows)?;
        self.write_batch(&batch, runs)
    }

    /// Write the rows of `runs` whole runs, already in a batch of [`results::schema`].
    pub fn write_batch(&mut self, batch: &RecordBatch, runs: u64) -> anyhow::Result<()> {
        let mut file = self.open.lock();
        let (writer, _) = file
            .as_mut()
            .ok_or_else(|| anyhow::anyhow!("the results file was already finished"))?;
        writer.write(batch)?;
        self.open.runs_written.fetch_add(runs, Ordering::SeqCst);
        Ok(())
    }

    /// Finish the file: `partial` says why it does not hold every run it was to hold (none when
    /// it does). Returns where it went: its path, or [`beside`] it.
    pub fn close(mut self, partial: Option<String>) -> anyhow::Result<PathBuf> {
        // Still registered while it finishes: a hard stop meanwhile waits for the finish (it
        // holds the writer) and then says what the file holds.
        let finished = self.open.finish(partial);
        drop(self.registration.take());
        finished
    }
}

type Writing = Option<(ArrowWriter<File>, Pending)>;

/// Where a stopped campaign's results go instead of `target`: `NAME.partial.parquet` beside it
/// when `target` holds a complete quadviz result, which a partial one must not replace; none
/// (the target itself) otherwise.
pub(crate) fn beside(target: &Path) -> Option<PathBuf> {
    let complete = ResultsReader::open(target)
        .ok()
        .and_then(|reader| reader.provenance)
        .is_some_and(|provenance| provenance.partial.is_none());
    let stem = target.file_stem()?.to_string_lossy();
    complete.then(|| target.with_file_name(format!("{stem}.partial.parquet")))
}

impl Open {
    fn lock(&self) -> std::sync::MutexGuard<'_, Writing> {
        self.file.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn finish(&self, partial: Option<String>) -> anyhow::Result<PathBuf> {
        self.finish_in(&mut self.lock(), partial)
    }

    /// Finish the file held in `file` (a guard of `self.file`), if nobody has yet; where it went.
    fn finish_in(&self, file: &mut Writing, partial: Option<String>) -> anyhow::Result<PathBuf> {
        let Some((mut writer, pending)) = file.take() else {
            return Ok(self.output.path().to_owned());
        };
        let mut provenance = self.provenance.clone();
        provenance.runs_done = self.runs_written.load(Ordering::SeqCst);
        provenance.partial.clone_from(&partial);
        writer.append_key_value_metadata(provenance.key_value());
        writer.close()?;
        let (path, kept) = match partial.is_some().then(|| beside(pending.target())).flatten() {
            Some(target) => {
                pending.commit_as(&target)?;
                let given = self
                    .output
                    .path()
                    .with_file_name(target.file_name().unwrap_or_default());
                let kept = format!("; {} is a complete result, kept", self.output.path().display());
                (given, kept)
            }
            None => {
                pending.commit()?;
                (self.output.path().to_owned(), String::new())
            }
        };
        note_finished(format!(
            "{}: finished, with {} of {} runs{}{kept}",
            path.display(),
            provenance.runs_done,
            provenance.expected_runs(),
            partial.map_or(String::new(), |why| format!(", marked partial ({why})"))
        ));
        Ok(path)
    }

    /// A hard stop: finish with the runs written so far, if the writer is free by `deadline`.
    fn settle(&self, deadline: Instant) -> String {
        let path = self.output.path().display();
        loop {
            match self.file.try_lock() {
                Ok(mut file) => {
                    if file.is_none() {
                        // Finished already: its line is among those noted.
                        return String::new();
                    }
                    let done = self.runs_written.load(Ordering::SeqCst);
                    let expected = self.provenance.expected_runs();
                    let why = format!("stopped at once by a second signal after {done} of {expected} runs");
                    return match self.finish_in(&mut file, Some(why)) {
                        Ok(written) => format!(
                            "{}: the results file is valid; no summary was written",
                            written.display()
                        ),
                        Err(e) => format!("{path}: could not be finished ({e:#}), so it was not written"),
                    };
                }
                Err(_) if Instant::now() >= deadline => {
                    if let Some(temp) = &self.temp {
                        let _ = std::fs::remove_file(temp);
                    }
                    return format!(
                        "{path}: still being written when the time to finish it ran out, so it was not written{}",
                        if self.output.in_place() {
                            ""
                        } else {
                            "; what was there before is untouched"
                        }
                    );
                }
                Err(_) => std::thread::sleep(Duration::from_millis(5)),
            }
        }
    }
}
