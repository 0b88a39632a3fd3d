//! quadviz for Python (`quadviz._core`): scenarios, runs recorded as the CLI records them, their
//! summary and series, controllers written in Python, campaigns, and the stepping behind the
//! Gymnasium environments. Results reach pyarrow through Arrow's C data interface.

mod arrow;
mod campaign;
mod controller;
mod gym;
mod interrupt;
mod scenario;
mod series;

use std::ffi::OsString;
use std::path::PathBuf;
use std::sync::Mutex;

use arrow_array::RecordBatch;
use clap::Parser as _;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use quadviz::cli::{self, Cli, Failure, Plan, RunPlan, ServedViewer, Sinks};

use arrow::ArrowStream;
use controller::{Observation, Raised, RaisedSlot};
use interrupt::interruptible;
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
#[pyclass(frozen, name = "Result", module = "quadviz")]
struct RunResult {
    summary: String,
    table: String,
    batch: RecordBatch,
    /// Serves until closed or dropped.
    served: Mutex<Option<ServedViewer>>,
    viewer_url: Option<String>,
}

#[pymethods]
impl RunResult {
    /// The run's summary, as the CLI's `--summary` file gives it under `metrics`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.summary,))
    }

    /// A `pyarrow.Table`, one row per frame: `t` (s), then per controller and channel
    /// `<controller>/<channel>/{y, y_d, eta1, input, lower, upper}` and `sigma` where the law has
    /// one. Handed over through Arrow's C data interface, without a copy.
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ArrowStream::table(py, self.batch.schema(), vec![self.batch.clone()])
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
        format!("Result(samples={})", self.batch.num_rows())
    }
}

/// The CLI's arguments for a run of `scenario` with these sinks and pacing (so that their
/// checks and defaults are the CLI's); no sinks when neither `save` nor `viewer` is given.
fn run_plan(
    scenario: &Scenario,
    save: Option<PathBuf>,
    viewer: Option<&str>,
    ports: Option<(u16, u16)>,
    speed: Option<f64>,
) -> PyResult<RunPlan> {
    if ports.is_some() && viewer != Some("serve") {
        return Err(PyValueError::new_err(
            "ports=(web, grpc) are the ports of the served web viewer: give them with viewer=\"serve\", or leave them out",
        ));
    }
    if let Some(speed) = speed.filter(|s| !(s.is_finite() && *s >= 0.0)) {
        return Err(PyValueError::new_err(format!(
            "speed = {speed:?} is not valid: simulated seconds per wall second, > 0 (1.0 is real time), or 0 for as fast as possible"
        )));
    }
    let mut args: Vec<OsString> = vec!["quadviz".into(), scenario.source().into()];
    if let Some(path) = &save {
        args.extend(["--save".into(), path.into()]);
    }
    match viewer {
        None => {}
        Some("spawn") => args.push("--spawn".into()),
        Some("serve") => {
            args.push("--serve".into());
            if let Some((web, grpc)) = ports {
                let ports = [
                    "--web-port".into(),
                    web.to_string(),
                    "--grpc-port".into(),
                    grpc.to_string(),
                ];
                args.extend(ports.map(OsString::from));
            }
        }
        Some(url) if url.contains("://") => args.extend(["--connect".into(), url.into()]),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "viewer {other:?} is not valid: \"spawn\" (a Rerun viewer window), \"serve\" (the web \
                 viewer, at Result.viewer_url) or a viewer's URL (rerun+http://host:9876/proxy)"
            )));
        }
    }
    match speed {
        None => {}
        Some(0.0) => args.push("--fast".into()),
        Some(x) => args.extend(["--speed".into(), x.to_string().into()]),
    }
    let plan = Cli::try_parse_from(args)
        .map_err(|e| PyValueError::new_err(e.render().to_string()))?
        .plan()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let Plan::Run(mut plan) = plan else {
        return Err(PyRuntimeError::new_err("quadviz: these arguments do not make a run"));
    };
    if save.is_none() && viewer.is_none() {
        plan.sinks = Sinks {
            complete: None,
            live: None,
        };
    }
    plan.quiet = true;
    Ok(plan)
}

/// Run `scenario` to its end, with `controllers` (Python objects) beside its own, recorded as
/// the CLI records it.
#[pyfunction]
#[pyo3(signature = (scenario, controllers = None, save = None, viewer = None, ports = None, speed = None))]
fn run(
    py: Python<'_>,
    scenario: &Bound<'_, Scenario>,
    controllers: Option<&Bound<'_, PyList>>,
    save: Option<PathBuf>,
    viewer: Option<&str>,
    ports: Option<(u16, u16)>,
    speed: Option<f64>,
) -> PyResult<RunResult> {
    let plan = run_plan(scenario.get(), save, viewer, ports, speed)?;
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
    m.add_class::<gym::Batch>()?;
    m.add_function(wrap_pyfunction!(campaign::campaign, m)?)?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("LEVELS", controller::LEVELS.to_vec())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    Ok(())
}
