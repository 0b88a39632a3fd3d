//! The stepping behind `quadviz.gym`: N episodes of a scenario, each with an agent (a controller
//! whose command is the action), stepped one control sample per call, all inside Rust. The
//! action answers the frame the agent observed: each simulation stops before its commands at
//! every sample (`Simulation::awaiting`), so the action flies from that sample on.

use std::sync::{Arc, Mutex};

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadviz_core::channel::PerChannel;
use quadviz_core::control::{ControlFault, Controller, Decision, Level, Observation as CoreObservation};
use quadviz_core::plant::Vehicle;
use quadviz_core::sim::Simulation;

use crate::scenario::Scenario;

mod reward;
mod spaces;

use reward::{Reward, constraints};
use spaces::{CONSTRAINTS, OBSERVATION, observe};

/// A numpy vector, matrix and vector of flags, as the steps return them.
type Vector<'py> = Bound<'py, PyArray1<f64>>;
type Matrix<'py> = Bound<'py, PyArray2<f64>>;
type Flags<'py> = Bound<'py, PyArray1<bool>>;

/// The agent: its command is whatever action was last given.
struct Agent {
    level: Level,
    action: Arc<Mutex<[f64; 4]>>,
}

impl Controller for Agent {
    fn law(&self) -> &str {
        "agent"
    }

    fn command(&mut self, _: &CoreObservation) -> Result<Decision, ControlFault> {
        let action = *self
            .action
            .lock()
            .map_err(|_| ControlFault::Other("the action was poisoned".into()))?;
        Ok(Decision {
            command: (self.level.spec().command)(action),
            signals: PerChannel::default(),
        })
    }
}

struct Episode {
    simulation: Simulation,
    action: Arc<Mutex<[f64; 4]>>,
    /// The agent's index among the scenario's controllers.
    agent: usize,
    /// Once over: whether it was terminated (else truncated, at the scenario's end).
    over: Option<bool>,
}

/// N episodes stepped together (`quadviz.gym` wraps this).
#[pyclass(name = "Lockstep", module = "quadviz")]
pub struct Lockstep {
    level: Level,
    name: String,
    reward: Reward,
    terminate_on_violation: bool,
    /// Whether the scenario's own controllers fly beside the agent.
    with_controllers: bool,
    /// The action box: the action space, and the effort term's scale.
    low: [f64; 4],
    high: [f64; 4],
    /// The base scenario's vehicle.
    vehicle: Vehicle,
    /// Behind a lock because a Python class must be shareable between threads; a step holds it
    /// with the interpreter released, so a second thread never waits for it ([`Lockstep::episodes`]).
    episodes: Mutex<Vec<Option<Episode>>>,
}

impl Lockstep {
    /// The episodes, or an error if another thread is stepping or resetting them. Waiting would
    /// deadlock: that thread, its step done, waits for the interpreter this one would hold.
    fn episodes(&self) -> PyResult<std::sync::MutexGuard<'_, Vec<Option<Episode>>>> {
        use std::sync::TryLockError;
        self.episodes.try_lock().map_err(|error| match error {
            TryLockError::WouldBlock => pyo3::exceptions::PyRuntimeError::new_err(
                "this environment is being stepped or reset by another thread: an environment is for one thread at a time (give each thread its own, or step many at once with QuadvizVectorEnv)",
            ),
            TryLockError::Poisoned(_) => pyo3::exceptions::PyRuntimeError::new_err("an earlier step panicked"),
        })
    }
}

#[pymethods]
impl Lockstep {
    /// `count` episodes whose agent, named `name`, commands at `level`, within the action box
    /// of `scenario`'s vehicle; alone, or beside the scenario's own controllers.
    #[new]
    #[pyo3(signature = (scenario, count, level, name = "agent", reward = None, terminate_on_violation = false, with_controllers = false))]
    fn new(
        scenario: &Bound<'_, Scenario>,
        count: usize,
        level: &str,
        name: &str,
        reward: Option<&Bound<'_, PyDict>>,
        terminate_on_violation: bool,
        with_controllers: bool,
    ) -> PyResult<Self> {
        let Some(level) = Level::named(level) else {
            return Err(PyValueError::new_err(format!(
                "level {level:?} is not valid; valid levels: {}",
                Level::NAMES.map(|l| format!("{l:?}")).join(", ")
            )));
        };
        let inner = &scenario.get().inner;
        let (low, high) = level.action_box(&inner.vehicle, &inner.motors);
        Ok(Self {
            level,
            name: name.to_owned(),
            reward: Reward::from_dict(reward)?,
            terminate_on_violation,
            with_controllers,
            low,
            high,
            vehicle: scenario.get().inner.vehicle,
            episodes: Mutex::new((0..count).map(|_| None).collect()),
        })
    }

    /// The action box: (low, high), 4 each, in the level's units.
    fn action_bounds<'py>(&self, py: Python<'py>) -> (Vector<'py>, Vector<'py>) {
        (
            PyArray1::from_slice(py, &self.low),
            PyArray1::from_slice(py, &self.high),
        )
    }

    /// The base scenario's vehicle, named as the file's `[vehicle]` names it: mass (kg),
    /// gravity (m/s²), arm_length (m), ix, iy, iz, rotor_inertia (kg·m²), thrust_coefficient
    /// (N·s²), drag_coefficient (N·m·s²).
    fn vehicle<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (name, value, _) in self.vehicle.parameters() {
            dict.set_item(name, value)?;
        }
        Ok(dict)
    }

    /// Start episode `index` on `scenario` (the agent added to its controllers), its seed (the
    /// disturbance, motor and sensor noise) `seed` if given: its first observation and constraint
    /// values.
    #[pyo3(signature = (index, scenario, seed = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        scenario: &Bound<'py, Scenario>,
        seed: Option<u64>,
    ) -> PyResult<(Vector<'py>, Vector<'py>)> {
        let count = self.episodes()?.len();
        if index >= count {
            return Err(PyIndexError::new_err(format!(
                "episode {index} is out of range (0..{count})"
            )));
        }
        let mut scenario = scenario.get().inner.clone();
        scenario.seed = seed.unwrap_or(scenario.seed);
        if !self.with_controllers {
            scenario.controllers.clear();
        }
        // Until the first step, the middle of the box.
        let action = Arc::new(Mutex::new(std::array::from_fn(|k| 0.5 * (self.low[k] + self.high[k]))));
        let (level, shared) = (self.level, Arc::clone(&action));
        scenario
            .add_controller(&self.name, move || {
                Box::new(Agent {
                    level,
                    action: Arc::clone(&shared),
                })
            })
            .map_err(PyValueError::new_err)?;
        let agent = scenario.controllers.len() - 1;
        let simulation = Simulation::awaiting(&scenario);
        let mut row = [0.0; OBSERVATION];
        observe(simulation.frame(), agent, &mut row);
        let mut values = [0.0; CONSTRAINTS];
        constraints(simulation.frame(), agent, &mut values);
        self.episodes()?[index] = Some(Episode {
            simulation,
            action,
            agent,
            over: None,
        });
        Ok((PyArray1::from_slice(py, &row), PyArray1::from_slice(py, &values)))
    }

    /// Fly each episode's action (row of `actions`, as given: the rotors' limits apply, as to
    /// any controller) to its next control sample: (observations, rewards, terminated, truncated, constraint values). An episode
    /// that is over stays over, with reward 0, until reset.
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Matrix<'py>, Vector<'py>, Flags<'py>, Flags<'py>, Matrix<'py>)> {
        let actions = actions.as_array();
        let mut episodes = self.episodes()?;
        let count = episodes.len();
        if actions.shape() != [count, 4] {
            return Err(PyValueError::new_err(format!(
                "actions must have shape ({count}, 4), not {:?}",
                actions.shape()
            )));
        }
        if let Some(index) = episodes.iter().position(Option::is_none) {
            return Err(PyIndexError::new_err(format!("episode {index} was not reset")));
        }
        let mut observations = Array2::<f64>::zeros((count, OBSERVATION));
        let mut values = Array2::<f64>::zeros((count, CONSTRAINTS));
        let mut rewards = Array1::<f64>::zeros(count);
        let mut terminated = Array1::from_elem(count, false);
        let mut truncated = Array1::from_elem(count, false);
        let (low, high, weights) = (self.low, self.high, self.reward);
        let terminate_on_violation = self.terminate_on_violation;
        let episodes: &mut Vec<Option<Episode>> = &mut episodes;
        py.detach(|| {
            for (index, slot) in episodes.iter_mut().enumerate() {
                let Some(episode) = slot.as_mut() else { continue };
                let row = observations.row_mut(index).into_slice();
                let constraint_row = values.row_mut(index).into_slice();
                let (Some(row), Some(constraint_row)) = (row, constraint_row) else {
                    continue;
                };
                let agent = episode.agent;
                if let Some(was_terminated) = episode.over {
                    constraints(episode.simulation.frame(), agent, constraint_row);
                    terminated[index] = was_terminated;
                    truncated[index] = !was_terminated;
                } else {
                    let action: [f64; 4] = std::array::from_fn(|k| actions[[index, k]]);
                    if let Ok(mut slot) = episode.action.lock() {
                        *slot = action;
                    }
                    let simulation = &mut episode.simulation;
                    simulation.decide_now();
                    simulation.advance_to_sample(|_| {});
                    let frame = simulation.frame();
                    let scored = weights.score(frame, agent, &action, (&low, &high), constraint_row);
                    let (reward, crashed, violated) = (scored.reward, scored.crashed, scored.violated);
                    rewards[index] = reward;
                    terminated[index] = crashed || (terminate_on_violation && violated);
                    truncated[index] = !terminated[index] && simulation.is_done();
                    if terminated[index] || truncated[index] {
                        episode.over = Some(terminated[index]);
                        // The last frame is complete, as a run's is.
                        simulation.decide_now();
                    }
                }
                observe(episode.simulation.frame(), agent, row);
            }
        });
        Ok((
            observations.into_pyarray(py),
            rewards.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
            values.into_pyarray(py),
        ))
    }

    /// The number of episodes.
    fn __len__(&self) -> PyResult<usize> {
        Ok(self.episodes()?.len())
    }
}
