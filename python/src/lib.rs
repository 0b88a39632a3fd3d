//! quadviz for Python (`quadviz._core`): scenarios, runs recorded as the CLI records them, their
//! summary and series, controllers written in Python, campaigns, and the stepping behind the
//! Gymnasium environments. Results reach pyarrow through Arrow's C data interface.

mod arrow;
mod campaign;
mod controller;
mod gym;
mod interrupt;
mod observation;
mod scenario;
mod series;

use std::path::PathBuf;
use std::sync::Mutex;

use arrow_array::RecordBatch;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyList;
use quadviz::cli::{self, Complete, Failure, Live, RunPlan, Serve, ServedViewer, Sinks};

use arrow::ArrowStream;
use controller::{Raised, RaisedSlot};
use interrupt::interruptible;
use observation::Observation;
use scenario::Scenario;
use series::Series;

create_exception!(
    quadviz,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be read or is not valid; the message locates the problem (file, line, field) and says what is valid."
);
create_exception!(
    quadviz,
    ControllerError,
    PyRuntimeError,
    "A Python controller raised an exception, which stopped the run; the exception is the cause."
);

/// A finished run: its summary, its series, and the web viewer it serves, if any.
///
/// Attributes
/// ----------
/// summary : RunSummary
///     The run's figures per controller and channel, typed.
/// samples : int
///     The number of frames (steps + 1 for a run that reached its end).
/// viewer_url : str or None
///     The address of the web viewer this run serves (``viewer=Serve()``), until ``close()``.
#[pyclass(frozen, name = "RunResult", module = "quadviz")]
struct RunResult {
    /// The summary's JSON, and the typed summary built from it at its first reading.
    summary: String,
    typed: PyOnceLock<Py<PyAny>>,
    table: String,
    batch: RecordBatch,
    /// Serves until closed or dropped.
    served: Mutex<Option<ServedViewer>>,
    viewer_url: Option<String>,
}

#[pymethods]
impl RunResult {
    /// The run's summary (a ``quadviz.RunSummary``; ``.to_dict()`` gives the CLI's
    /// ``--summary`` ``metrics``), built once.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        typed(py, &self.typed, "RunSummary", &self.summary)
    }

    /// The run's time series.
    ///
    /// Parameters
    /// ----------
    /// layout : {"wide", "long"}, optional
    ///     ``"wide"`` (the default): one row per frame, ``t`` (s) then a column per controller,
    ///     channel and signal, ``<controller>/<channel>/{y, y_d, eta1, input, lower, upper}`` and
    ///     ``sigma`` where the law has one, handed over without a copy. ``"long"``: one row per
    ///     frame and signal, ``controller``, ``channel``, ``signal`` (dictionary-encoded), ``t``
    ///     and ``value``, to filter and group by.
    ///
    /// Returns
    /// -------
    /// pyarrow.Table
    ///     Values in the channel's unit (rad, or m for altitude; inputs in N·m, or N), NaN once
    ///     a controller has stopped.
    #[pyo3(signature = (layout = "wide"))]
    fn series<'py>(&self, py: Python<'py>, layout: &str) -> PyResult<Bound<'py, PyAny>> {
        let batch = match layout {
            "wide" => self.batch.clone(),
            "long" => {
                series::long(&self.batch).map_err(|e| PyRuntimeError::new_err(format!("the long series: {e}")))?
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "layout={other:?} is not a layout: \"wide\" or \"long\""
                )));
            }
        };
        ArrowStream::table(py, batch.schema(), vec![batch])
    }

    /// The number of frames (steps + 1 for a run that reached its end).
    #[getter]
    fn samples(&self) -> usize {
        self.batch.num_rows()
    }

    /// The address of the web viewer this run serves (`viewer="serve"`), until `close()`.
    #[getter]
    fn viewer_url(&self) -> Option<String> {
        self.viewer_url.clone()
    }

    /// Stop serving the web viewer, if this run serves one.
    fn close(&self) {
        if let Ok(mut served) = self.served.lock() {
            served.take();
        }
    }

    /// The CLI's summary table.
    fn __str__(&self) -> String {
        self.table.clone()
    }

    fn __repr__(&self) -> String {
        format!("RunResult(samples={})", self.batch.num_rows())
    }
}

/// `cell`'s typed summary, built at the first call as `quadviz.summary.<class>.from_json(json)`.
pub(crate) fn typed<'py>(
    py: Python<'py>,
    cell: &PyOnceLock<Py<PyAny>>,
    class: &str,
    json: &str,
) -> PyResult<Bound<'py, PyAny>> {
    cell.get_or_try_init(py, || {
        let built = py
            .import("quadviz.summary")?
            .getattr(class)?
            .call_method1("from_json", (json,))?;
        Ok::<_, PyErr>(built.unbind())
    })
    .map(|summary| summary.bind(py).clone())
}

/// The run plan for `scenario` with these sinks and pacing: a complete recording at `save`, a
/// live viewer spawned, served on `serve`'s (web, gRPC) ports or reached at `connect`'s URL. An
/// argument that is not valid is a ValueError naming it.
fn run_plan(
    scenario: &Scenario,
    save: Option<PathBuf>,
    spawn: bool,
    serve: Option<(u16, u16)>,
    connect: Option<&str>,
    speed: Option<f64>,
) -> PyResult<RunPlan> {
    let live = match (spawn, serve, connect) {
        (false, None, None) => None,
        (true, None, None) => Some(Live::Spawn),
        (false, Some((web, grpc)), None) => Some(Live::Serve(Serve::local(web, grpc))),
        (false, None, Some(url)) => {
            Some(Live::connect(url).map_err(|e| PyValueError::new_err(format!("viewer=Connect(url={url:?}): {e}")))?)
        }
        _ => return Err(PyValueError::new_err("viewer=: give one viewer")),
    };
    let sinks = Sinks {
        complete: save.map(Complete::File),
        live,
    };
    RunPlan::library(scenario.source(), sinks, speed)
        .map_err(|e| PyValueError::new_err(format!("speed = {} is not valid: {e}", speed.unwrap_or_default())))
}

/// Run `scenario` to its end, with `controllers` (Python objects) beside its own, recorded as
/// the CLI records it.
#[pyfunction]
#[pyo3(signature = (scenario, controllers = None, save = None, spawn = false, serve = None, connect = None, speed = None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    scenario: &Bound<'_, Scenario>,
    controllers: Option<&Bound<'_, PyList>>,
    save: Option<PathBuf>,
    spawn: bool,
    serve: Option<(u16, u16)>,
    connect: Option<&str>,
    speed: Option<f64>,
) -> PyResult<RunResult> {
    let plan = run_plan(scenario.get(), save, spawn, serve, connect, speed)?;
    let mut scenario = scenario.get().inner.clone();
    let failure = RaisedSlot::default();
    for object in controllers.into_iter().flat_map(|list| list.iter()) {
        controller::add(&mut scenario, &object, &failure)?;
    }
    let mut series = Series::new(&scenario);
    // On a worker thread, detached: a Python controller attaches for each of its calls.
    let outcome = interruptible(py, |stop| {
        cli::run_scenario(scenario, &plan, stop, &mut |frame| {
            series.observe(frame);
            // A controller's exception fails the run (no recording replaces an earlier one).
            match failure.lock().map(|raised| raised.is_some()) {
                Ok(false) => Ok(()),
                _ => Err("a Python controller raised an exception".to_owned()),
            }
        })
    })?;
    if let Some(error) = controller_error(py, &failure)? {
        return Err(error);
    }
    let (report, served) = outcome.map_err(|failure| match failure {
        // The scenario was validated already: what is wrong is an argument (an output that would
        // replace the scenario, a recording too large).
        Failure::BadInput(message) => PyValueError::new_err(message),
        run => PyRuntimeError::new_err(run.to_string()),
    })?;
    let summary = serde_json::to_string(&report.summary)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the summary: {e}")))?;
    let batch = series
        .into_batch()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot build the series: {e}")))?;
    Ok(RunResult {
        summary,
        typed: PyOnceLock::new(),
        table: report.summary.table(),
        viewer_url: served.as_ref().map(|s| s.url.clone()),
        served: Mutex::new(served),
        batch,
    })
}

/// The exception a Python controller raised in the run, as a ControllerError with its traceback.
fn controller_error(py: Python<'_>, failure: &RaisedSlot) -> PyResult<Option<PyErr>> {
    let taken = failure.lock().map(|mut slot| slot.take()).unwrap_or(None);
    let Some(Raised {
        controller,
        time,
        error,
    }) = taken
    else {
        return Ok(None);
    };
    let traceback: Vec<String> = py
        .import("traceback")?
        .call_method1(
            "format_exception",
            (error.get_type(py), error.value(py), error.traceback(py)),
        )?
        .extract()?;
    let err = ControllerError::new_err(format!(
        "controller {controller:?} raised an exception at t = {time} s, which stopped the run:\n{}",
        traceback.concat()
    ));
    err.set_cause(py, Some(error));
    Ok(Some(err))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scenario>()?;
    m.add_class::<RunResult>()?;
    m.add_class::<Observation>()?;
    m.add_class::<ArrowStream>()?;
    m.add_class::<campaign::CampaignResult>()?;
    m.add_class::<gym::Lockstep>()?;
    m.add_function(wrap_pyfunction!(campaign::campaign, m)?)?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("LEVELS", quadviz_core::control::Level::NAMES.to_vec())?;
    m.add("LAWS", quadviz_core::control::Law::NAMES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_WEB_PORT", cli::DEFAULT_WEB_PORT)?;
    m.add("DEFAULT_GRPC_PORT", cli::DEFAULT_GRPC_PORT)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    Ok(())
}
