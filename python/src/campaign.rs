//! `quadviz.campaign`: a campaign file or dict run as `quadviz campaign` runs it, on every core
//! with the interpreter released, its rows handed to pyarrow in the results file's schema.

use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;
use quadviz::campaign::{Campaign, MAX_THREADS, Shard, results_schema};
use quadviz::cli::{self, CampaignPlan, Failure};
use toml_edit::DocumentMut;

use crate::ScenarioError;
use crate::arrow::ArrowStream;
use crate::interrupt::interruptible;
use crate::scenario;

/// A finished campaign (or the runs it finished before a stop).
#[pyclass(frozen, name = "CampaignResult", module = "quadviz")]
pub struct CampaignResult {
    summary: String,
    typed: PyOnceLock<Py<PyAny>>,
    table: String,
    schema: SchemaRef,
    batches: Vec<RecordBatch>,
    #[pyo3(get)]
    runs_done: u64,
    /// s.
    #[pyo3(get)]
    wall_time: f64,
}

#[pymethods]
impl CampaignResult {
    /// The rows as a `pyarrow.Table`, the CLI's results file's columns and rows, in run order.
    #[getter]
    fn results<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ArrowStream::table(py, self.schema.clone(), self.batches.clone())
    }

    /// The summary (a ``quadviz.CampaignSummary``; ``.to_dict()`` gives the CLI's
    /// ``--summary`` file), built once.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::typed(py, &self.typed, "CampaignSummary", &self.summary)
    }

    /// The CLI's summary table.
    fn __str__(&self) -> String {
        self.table.clone()
    }

    fn __repr__(&self) -> String {
        format!("CampaignResult(runs_done={})", self.runs_done)
    }
}

/// The campaign at a path, or made from a dict with the file's structure (its `base` relative to
/// the working directory), with the CLI's located messages.
fn load(spec: &Bound<'_, PyAny>) -> PyResult<Campaign> {
    let loaded = match spec.cast::<PyDict>() {
        Ok(dict) => {
            let mut document = DocumentMut::new();
            *document.as_table_mut() = scenario::table(dict, "")?;
            Campaign::parse(&document.to_string(), Path::new("campaign.toml"))
        }
        Err(_) => Campaign::load(&spec.extract::<PathBuf>()?),
    };
    loaded.map_err(|e| ScenarioError::new_err(e.to_string()))
}

/// Run a campaign (its file's path, or a dict with the file's structure).
#[pyfunction]
#[pyo3(signature = (campaign, out = None, summary = None, threads = None, shard = None, keep_worst = 0, save = None, progress = true))]
#[allow(clippy::too_many_arguments)]
pub fn campaign(
    py: Python<'_>,
    campaign: &Bound<'_, PyAny>,
    out: Option<PathBuf>,
    summary: Option<PathBuf>,
    threads: Option<usize>,
    shard: Option<(u64, u64)>,
    keep_worst: usize,
    save: Option<PathBuf>,
    progress: bool,
) -> PyResult<CampaignResult> {
    let campaign = load(campaign)?;
    for warning in &campaign.base.warnings {
        let message = format!(
            "{} (base scenario {}): {warning}",
            campaign.name,
            campaign.base_path.display()
        );
        py.import("warnings")?.call_method1("warn", (message,))?;
    }
    let shard = match shard {
        None => Shard::WHOLE,
        Some((index, count)) if count > 0 && index < count => Shard { index, count },
        Some((index, count)) => {
            return Err(PyValueError::new_err(format!(
                "shard ({index}, {count}) is not valid: (index, count) with 0 ≤ index < count"
            )));
        }
    };
    if let Some(n) = threads.filter(|n| !(1..=MAX_THREADS).contains(n)) {
        return Err(PyValueError::new_err(format!(
            "threads = {n} is not valid: 1 to {MAX_THREADS}, or None for one per core (the runs are CPU-bound: more threads than cores only contend)"
        )));
    }
    let plan = CampaignPlan {
        campaign: campaign.path.clone(),
        out: out.clone(),
        summary,
        keep_worst,
        save,
        shard,
        threads,
        quiet: !progress,
    };
    let report = interruptible(py, |stop| {
        cli::run_campaign(&campaign, &plan, out.as_deref(), stop, true)
    })?
    .map_err(|failure| match failure {
        // The campaign was validated already: what is wrong is an output.
        Failure::BadInput(message) => PyValueError::new_err(message),
        run => PyRuntimeError::new_err(run.to_string()),
    })?;
    let summary = serde_json::to_string(&report.summary)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the summary: {e}")))?;
    Ok(CampaignResult {
        summary,
        typed: PyOnceLock::new(),
        table: report.summary.table(),
        schema: results_schema(&campaign.columns()),
        batches: report.batches,
        runs_done: report.runs_done,
        wall_time: report.wall_time,
    })
}
