//! quadviz's simulation core for Python (`quadviz._core`): scenarios, runs and their summary and
//! series, and controllers written in Python. It depends on `quadviz-core` only, not on the
//! recorder.

mod controller;
mod scenario;
mod series;

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use quadviz_core::sim::Simulation;
use quadviz_core::summary::SummaryBuilder;

use controller::{Failure, FailureSlot, Observation};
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

/// A finished run: its summary and its series.
#[pyclass(frozen, name = "Result", module = "quadviz")]
struct RunResult {
    summary: String,
    series: Series,
}

#[pymethods]
impl RunResult {
    /// The run's summary, as the CLI's `--summary` file gives it under `metrics`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.summary,))
    }

    /// One numpy float64 array per key, one row per sample.
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.series.to_dict(py)
    }

    /// The number of samples (steps + 1 for a run that reached its end).
    #[getter]
    fn samples(&self) -> usize {
        self.series.len()
    }

    fn __repr__(&self) -> String {
        format!("Result(samples={})", self.series.len())
    }
}

/// Run `scenario` to its end, with `controllers` (Python objects) beside its own.
#[pyfunction]
#[pyo3(signature = (scenario, controllers = None))]
fn run(py: Python<'_>, scenario: &Bound<'_, Scenario>, controllers: Option<&Bound<'_, PyList>>) -> PyResult<RunResult> {
    let mut scenario = scenario.get().inner.clone();
    let failure = FailureSlot::default();
    for object in controllers.into_iter().flat_map(|list| list.iter()) {
        controller::add(&mut scenario, &object, &failure)?;
    }
    // Detached while Rust runs: a Python controller attaches for each of its calls.
    let (summary, series) = py.detach(|| {
        let mut summary = SummaryBuilder::new(&scenario);
        let mut series = Series::new(&scenario);
        Simulation::new(&scenario).run_to_end(|frame| {
            summary.observe(frame);
            series.observe(frame);
        });
        (summary.finish(false), series)
    });
    let taken = failure.lock().map(|mut slot| slot.take()).unwrap_or(None);
    if let Some(Failure {
        controller,
        time,
        error,
    }) = taken
    {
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
        return Err(err);
    }
    let summary = serde_json::to_string(&summary)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the summary: {e}")))?;
    Ok(RunResult { summary, series })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scenario>()?;
    m.add_class::<RunResult>()?;
    m.add_class::<Observation>()?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("LEVELS", controller::LEVELS.to_vec())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    Ok(())
}
