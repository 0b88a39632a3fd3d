//! `quadviz.Scenario`: a validated scenario file.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use quadviz_core::scenario::Scenario as CoreScenario;

use crate::ScenarioError;

/// A validated scenario (the CLI's checks, with its located messages).
#[pyclass(frozen, name = "Scenario", module = "quadviz")]
pub struct Scenario {
    pub inner: CoreScenario,
}

fn invalid(error: quadviz_core::scenario::ScenarioError) -> PyErr {
    ScenarioError::new_err(error.to_string())
}

#[pymethods]
impl Scenario {
    /// Read and validate the scenario file at `path`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        CoreScenario::load(&path).map(|inner| Self { inner }).map_err(invalid)
    }

    /// Validate scenario text; `name` stands for its file in messages and gives the default name.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario.toml"))]
    fn parse(text: &str, name: &str) -> PyResult<Self> {
        CoreScenario::parse(text, Path::new(name))
            .map(|inner| Self { inner })
            .map_err(invalid)
    }

    /// The scenario's name (its file's stem unless it gives one).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Simulated time, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }

    /// Integration step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// Number of steps (a run has steps + 1 samples).
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps
    }

    /// The names of the scenario's controllers, in order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.inner.controllers.iter().map(|c| c.name.clone()).collect()
    }

    /// Things that are valid but probably not meant.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, duration={}, dt={}, controllers={:?})",
            self.inner.name,
            self.inner.duration,
            self.inner.dt,
            self.controllers()
        )
    }
}
