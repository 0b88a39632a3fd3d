//! A results file read back, batch by batch, to merge shards: its provenance, its varied columns,
//! and its rows, by the columns of [`results`](super::results).

use std::fs::File;
use std::path::{Path, PathBuf};

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::provenance::Provenance;
use super::results::{COLUMNS, Row, VARIED_AT, blank, layout};

/// A results file opened for reading: what it holds, and its rows batch by batch.
pub struct ResultsReader {
    pub provenance: Option<Provenance>,
    /// The names of the varied columns.
    pub columns: Vec<String>,
    batches: parquet::arrow::arrow_reader::ParquetRecordBatchReader,
    path: PathBuf,
}

/// Why `path` cannot be read as results.
fn not_ours(path: &Path, why: &str) -> parquet::errors::ParquetError {
    parquet::errors::ParquetError::General(format!("{}: not a quadviz results file ({why})", path.display()))
}

impl ResultsReader {
    pub fn open(path: &Path) -> parquet::errors::Result<Self> {
        let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path)?)?;
        let names: Vec<String> = builder.schema().fields().iter().map(|f| f.name().clone()).collect();
        let varied = names
            .len()
            .checked_sub(COLUMNS.len())
            .ok_or_else(|| not_ours(path, "too few columns"))?;
        let columns = names[VARIED_AT..VARIED_AT + varied].to_vec();
        if layout(&columns)
            .iter()
            .map(|c| c.name)
            .ne(names.iter().map(String::as_str))
        {
            return Err(not_ours(path, "other columns"));
        }
        let provenance = Provenance::of(builder.metadata().file_metadata(), path)?;
        Ok(Self {
            provenance,
            columns,
            batches: builder.build()?,
            path: path.to_owned(),
        })
    }

    /// The next batch of rows; none at the end.
    pub fn next_rows(&mut self) -> parquet::errors::Result<Option<Vec<Row>>> {
        let Some(batch) = self.batches.next() else {
            return Ok(None);
        };
        let batch = batch?;
        let mut rows = vec![blank(self.columns.len()); batch.num_rows()];
        for (column, array) in layout(&self.columns).iter().zip(batch.columns()) {
            column
                .read(array.as_ref(), &mut rows)
                .map_err(|why| not_ours(&self.path, &why))?;
        }
        Ok(Some(rows))
    }
}

/// Every row of a results file, and the names of its varied columns.
pub fn read(path: &Path) -> parquet::errors::Result<(Vec<String>, Vec<Row>)> {
    let mut reader = ResultsReader::open(path)?;
    let mut rows = Vec::new();
    while let Some(batch) = reader.next_rows()? {
        rows.extend(batch);
    }
    Ok((reader.columns, rows))
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use arrow_array::{ArrayRef, RecordBatch, StringArray};
    use parquet::arrow::ArrowWriter;

    use super::*;
    use crate::campaign::results::{batch, schema};
    use crate::channel::Channel;
    use crate::control::Law;

    /// A one-row results file whose column `name` holds `text`.
    fn file_with(name: &str, text: &str) -> tempfile::NamedTempFile {
        let schema = schema(&[]);
        let mut row = blank(0);
        (row.law, row.channel) = (Law::SmcBlf, Channel::Yaw);
        let good = batch(&schema, &[], &[row]).unwrap();
        let k = schema.index_of(name).unwrap();
        let mut columns = good.columns().to_vec();
        columns[k] = Arc::new(StringArray::from(vec![text])) as ArrayRef;
        let file = tempfile::NamedTempFile::new().unwrap();
        let mut writer = ArrowWriter::try_new(file.reopen().unwrap(), schema.clone(), None).unwrap();
        writer.write(&RecordBatch::try_new(schema, columns).unwrap()).unwrap();
        writer.close().unwrap();
        file
    }

    #[test]
    fn a_channel_or_law_the_row_types_do_not_know_is_an_error_not_a_row() {
        let rows = |file: &tempfile::NamedTempFile| ResultsReader::open(file.path()).unwrap().next_rows();
        let good = rows(&file_with("channel", "yaw")).unwrap().unwrap();
        assert_eq!((good[0].law, good[0].channel), (Law::SmcBlf, Channel::Yaw));
        let error = rows(&file_with("channel", "rol")).unwrap_err().to_string();
        assert!(
            error.contains("not a quadviz results file (its channel \"rol\" is none of roll, pitch, yaw, altitude)"),
            "{error}"
        );
        let error = rows(&file_with("law", "lqr")).unwrap_err().to_string();
        assert!(error.contains("its law \"lqr\": unknown variant `lqr`"), "{error}");
    }

    #[test]
    fn a_figure_with_no_finite_value_is_null_in_the_file_as_in_the_json_and_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let paper = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml")).unwrap();
        std::fs::write(
            dir.path().join("base.toml"),
            paper.replace("duration = 10.0", "duration = 0.1"),
        )
        .unwrap();
        let path = dir.path().join("c.toml");
        let campaign = crate::campaign::Campaign::parse("base = \"base.toml\"\nruns = 1\n", &path).unwrap();
        let mut result = campaign.simulate(0);
        // A run whose figures overflowed, as a diverging one's do.
        let summary = result.outcome.as_mut().unwrap();
        let roll = &mut summary.controllers[0].channels[Channel::Roll];
        (roll.rms_error, roll.chattering, roll.margin) = (f64::INFINITY, f64::NAN, f64::NEG_INFINITY);
        roll.reaching_bound = Some(f64::INFINITY);
        let json = serde_json::to_value(&summary.controllers[0].channels[Channel::Roll]).unwrap();
        let rows = crate::campaign::results::rows(&campaign, &result);
        let schema = schema(&[]);
        let written = batch(&schema, &[], &rows).unwrap();
        for name in [
            "max_abs_output",
            "margin",
            "rms_error",
            "chattering",
            "reaching_time",
            "reaching_bound",
        ] {
            let column = written.column_by_name(name).unwrap();
            assert_eq!(
                column.is_null(0),
                json[name].is_null(),
                "{name}: the file and the JSON agree"
            );
        }
        assert!(written.column_by_name("rms_error").unwrap().is_null(0));
        let file = dir.path().join("r.parquet");
        let mut writer = ArrowWriter::try_new(std::fs::File::create(&file).unwrap(), schema, None).unwrap();
        writer.write(&written).unwrap();
        writer.close().unwrap();
        let (_, read) = read(&file).unwrap();
        // NaN for a null figure (NaN ≠ NaN, so compared as printed).
        assert_eq!(format!("{read:?}"), format!("{rows:?}"));
        assert!(read[0].metrics.as_ref().unwrap().rms_error.is_nan());
        assert_eq!(read[0].metrics.as_ref().unwrap().reaching_bound, None);
    }
}
