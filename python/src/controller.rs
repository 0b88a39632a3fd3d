//! A Python object flown as a quadviz controller: its `command(obs)` is called at every control
//! sample, attached to the interpreter for the call only.

use std::sync::{Arc, Mutex};

use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use quadviz_core::channel::PerChannel;
use quadviz_core::control::{Command, ControlFault, Controller, Decision, Level, Observation as CoreObservation};

use crate::observation::Observation;
use quadviz_core::scenario::Scenario;

/// The first exception a Python controller raised in a run.
pub struct Raised {
    pub controller: String,
    /// s.
    pub time: f64,
    pub error: PyErr,
}

/// Where a run's Python controllers leave the first exception raised.
pub type RaisedSlot = Arc<Mutex<Option<Raised>>>;

/// Add `object` to `scenario` as a controller, after checking its `name`, `level` and `command`.
pub fn add(scenario: &mut Scenario, object: &Bound<'_, PyAny>, failure: &RaisedSlot) -> PyResult<String> {
    let name: String = object
        .getattr("name")
        .map_err(|_| PyTypeError::new_err("a Python controller needs a `name` attribute (str)"))?
        .extract()?;
    let level: String = object
        .getattr("level")
        .map_err(|_| PyTypeError::new_err(format!("controller {name:?}: needs a `level` attribute (str)")))?
        .extract()?;
    let Some(level) = Level::named(&level) else {
        return Err(PyValueError::new_err(format!(
            "controller {name:?}: level {level:?} is not supported; valid levels: {}",
            Level::NAMES.map(|l| format!("{l:?}")).join(", ")
        )));
    };
    let callable = object.getattr("command").map(|c| c.is_callable()).unwrap_or(false);
    if !callable {
        return Err(PyTypeError::new_err(format!(
            "controller {name:?}: needs a method `command(self, obs)` returning 4 numbers ({})",
            level.spec().numbers
        )));
    }
    let shared = Arc::new(object.clone().unbind());
    let failure = Arc::clone(failure);
    let controller_name = name.clone();
    scenario
        .add_controller(&name, move || {
            Box::new(PythonController {
                name: controller_name.clone(),
                level,
                object: Arc::clone(&shared),
                failure: Arc::clone(&failure),
            })
        })
        .map_err(PyValueError::new_err)?;
    Ok(name)
}

/// The Rust side of a Python controller.
struct PythonController {
    name: String,
    level: Level,
    object: Arc<Py<PyAny>>,
    failure: RaisedSlot,
}

impl PythonController {
    fn call(&self, py: Python<'_>, observation: Observation) -> PyResult<Command> {
        let answer = self.object.bind(py).call_method1("command", (observation,))?;
        if let Some(kind) = not_a_number(&answer)? {
            return Err(PyTypeError::new_err(format!(
                "controller {:?}: command() must return 4 numbers ({}), not {kind}",
                self.name,
                self.level.spec().numbers
            )));
        }
        let wrench: PyArrayLike1<'_, f64, AllowTypeChange> = answer.extract().map_err(|e: PyErr| {
            let message = format!(
                "controller {:?}: command() must return 4 numbers ({}): {e}",
                self.name,
                self.level.spec().numbers
            );
            let error = PyTypeError::new_err(message);
            error.set_cause(py, Some(e));
            error
        })?;
        let values = wrench.as_array();
        if values.len() != 4 {
            return Err(PyValueError::new_err(format!(
                "controller {:?}: command() returned {} numbers, not 4 ({})",
                self.name,
                values.len(),
                self.level.spec().numbers
            )));
        }
        Ok((self.level.spec().command)([
            values[0], values[1], values[2], values[3],
        ]))
    }
}

/// What in a controller's answer is not a number, if anything: numpy would turn the text '6.3'
/// and the flags True and False into floats, and fly them.
fn not_a_number(answer: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyTuple};
    let kind_of = |item: &Bound<'_, PyAny>| -> PyResult<Option<String>> {
        if item.is_instance_of::<PyBool>() {
            return Ok(Some(format!("a bool ({item})")));
        }
        if item.is_instance_of::<PyFloat>() || item.is_instance_of::<PyInt>() {
            return Ok(None);
        }
        // A numpy array or scalar: its dtype says (integers and floats, not bools or text).
        match item
            .getattr("dtype")
            .and_then(|d| d.getattr("kind"))
            .and_then(|k| k.extract::<String>())
        {
            Ok(kind) if matches!(kind.as_str(), "i" | "u" | "f") => Ok(None),
            Ok(_) => Ok(Some(format!("an array of {}", item.getattr("dtype")?))),
            Err(_) => Ok(Some(format!("{} {}", item.get_type().name()?, item.repr()?))),
        }
    };
    if answer.is_instance_of::<PyList>() || answer.is_instance_of::<PyTuple>() {
        for item in answer.try_iter()? {
            if let Some(kind) = kind_of(&item?)? {
                return Ok(Some(kind));
            }
        }
        return Ok(None);
    }
    kind_of(answer)
}

impl Controller for PythonController {
    fn law(&self) -> &str {
        "python"
    }

    fn command(&mut self, o: &CoreObservation) -> Result<Decision, ControlFault> {
        keep_thread_state();
        Python::attach(|py| match self.call(py, Observation::new(o)) {
            Ok(command) => Ok(Decision {
                command,
                signals: PerChannel::default(),
            }),
            Err(error) => {
                let cause = format!("Python exception: {error}");
                if let Ok(mut slot) = self.failure.lock()
                    && slot.is_none()
                {
                    *slot = Some(Raised {
                        controller: self.name.clone(),
                        time: o.time,
                        error,
                    });
                }
                Err(ControlFault::Other(cause))
            }
        })
    }
}

/// A Python thread state kept on a thread Python did not create (the simulation thread), between
/// a controller's calls: without it each call would create and destroy one, which cost some
/// 8 µs against ~1.5 µs for the call itself (python/bench/call_cost.py). Released when the thread
/// ends, which is before its run returns (the run joins it).
struct KeptThreadState {
    gil: pyo3::ffi::PyGILState_STATE,
    saved: *mut pyo3::ffi::PyThreadState,
}

impl Drop for KeptThreadState {
    fn drop(&mut self) {
        // SAFETY: on the thread that made the state (a thread-local), the GIL not held here (it
        // was given up in `keep_thread_state`, and every `Python::attach` since has returned):
        // take it back with the saved state, then undo the Ensure, which destroys the state.
        unsafe {
            pyo3::ffi::PyEval_RestoreThread(self.saved);
            pyo3::ffi::PyGILState_Release(self.gil);
        }
    }
}

thread_local! {
    static KEPT: std::cell::RefCell<Option<KeptThreadState>> = const { std::cell::RefCell::new(None) };
}

/// Give this thread a Python thread state that outlives each call, if Python did not create it.
/// Called outside `Python::attach`, with the GIL not held.
fn keep_thread_state() {
    KEPT.with(|kept| {
        let mut kept = kept.borrow_mut();
        // SAFETY: the interpreter is running (a controller is called only from a run that Python
        // started); a thread without a state gets one from Ensure, which takes the GIL, and
        // SaveThread gives the GIL back, keeping the state for the next `Python::attach`.
        unsafe {
            if kept.is_none() && pyo3::ffi::PyGILState_GetThisThreadState().is_null() {
                let gil = pyo3::ffi::PyGILState_Ensure();
                let saved = pyo3::ffi::PyEval_SaveThread();
                *kept = Some(KeptThreadState { gil, saved });
            }
        }
    });
}
