//! `quadviz.Scenario`: a validated scenario, with the document it was read from, so that
//! `with_values` can set fields by their dotted paths as a campaign does.

use std::path::{Path, PathBuf};

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use quadviz_core::scenario::Scenario as CoreScenario;
use quadviz_core::scenario::fields::{self, FieldSet};
use toml_edit::{Array, ArrayOfTables, DocumentMut, InlineTable, Item, Table, Value};

use crate::ScenarioError;
use crate::interrupt::abandonable;

/// A validated scenario (the CLI's checks, with its located messages).
#[pyclass(frozen, name = "Scenario", module = "quadviz")]
pub struct Scenario {
    pub inner: CoreScenario,
    /// What it was validated from, and the file that names it in messages.
    document: DocumentMut,
    file: PathBuf,
    /// The file it was loaded from, or that its name stands for (parsed or made from a dict,
    /// perhaps from that file's text), made absolute when it was read: no output may replace
    /// it, even after the working directory changes.
    source: PathBuf,
}

/// `path` against the working directory now, as every later check must read it.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_owned())
}

fn invalid(error: quadviz_core::scenario::ScenarioError) -> PyErr {
    ScenarioError::new_err(error.to_string())
}

/// An error in a document made in Python, located by its keys (`['channels']['roll']['gains']`)
/// rather than by a line of the TOML text made from it.
fn invalid_at_keys(error: quadviz_core::scenario::ScenarioError, made: &str) -> PyErr {
    let Some(d) = error.diagnostic() else {
        return invalid(error);
    };
    let keys: String = d
        .field
        .split('.')
        .filter(|part| !part.is_empty())
        .flat_map(|part| {
            let (key, indices) = part.split_once('[').map_or((part, ""), |(k, rest)| (k, rest));
            std::iter::once(format!("[{key:?}]")).chain(
                indices
                    .split('[')
                    .filter_map(|i| i.strip_suffix(']'))
                    .map(|i| format!("[{i}]"))
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    // The keys as Python subscripts, and as the field's dotted path (a campaign's name for it).
    let at = if keys.is_empty() {
        String::new()
    } else {
        format!(" at {keys} (`{}`)", d.field)
    };
    ScenarioError::new_err(format!("{made}{at}: {}", d.message))
}

impl Scenario {
    /// The scenario `validate` makes of `file`, validated on a thread of its own (Ctrl-C
    /// abandons it); `source` is the file no output may replace.
    fn validated(
        py: Python<'_>,
        file: PathBuf,
        source: PathBuf,
        validate: impl FnOnce(&Path) -> PyResult<(CoreScenario, DocumentMut)> + Send + 'static,
    ) -> PyResult<Self> {
        abandonable(py, move || {
            let (inner, document) = validate(&file)?;
            Ok(Self {
                inner,
                document,
                file,
                source,
            })
        })?
    }

    fn from_text(py: Python<'_>, text: String, file: PathBuf, source: PathBuf) -> PyResult<Self> {
        Self::validated(py, file, source, move |file| {
            CoreScenario::parse_document(&text, file).map_err(invalid)
        })
    }

    /// `document`, validated; an error is located by its keys, as `made` says where the
    /// document came from: no line of a file the caller wrote holds it.
    fn from_document(
        py: Python<'_>,
        document: DocumentMut,
        file: PathBuf,
        source: PathBuf,
        made: String,
    ) -> PyResult<Self> {
        Self::validated(py, file, source, move |file| {
            let inner = CoreScenario::from_document(document.clone(), file).map_err(|e| invalid_at_keys(e, &made))?;
            Ok((inner, document))
        })
    }

    /// The scenario's file, for the checks that no output replaces it.
    pub fn source(&self) -> PathBuf {
        self.source.clone()
    }
}

/// How deep a dict or list may nest: a scenario nests at most five deep, and a dict that contains
/// itself would otherwise recurse until the stack overflows.
const MAX_DEPTH: usize = 32;

/// Refuse a value nested past [`MAX_DEPTH`], at key path `at`.
fn check_depth(at: &str, depth: usize) -> PyResult<()> {
    if depth > MAX_DEPTH {
        return Err(ScenarioError::new_err(format!(
            "{at}: nested more than {MAX_DEPTH} deep (does a dict or list contain itself?): a scenario's tables nest a few levels at most"
        )));
    }
    Ok(())
}

/// A Python value as TOML: dicts are tables (inline inside arrays), a list of dicts an array of
/// tables (`[[controllers]]`), other lists arrays; bools, ints, floats and strings as they are.
fn item(value: &Bound<'_, PyAny>, at: &str, depth: usize) -> PyResult<Item> {
    check_depth(at, depth)?;
    if let Ok(dict) = value.cast::<PyDict>() {
        return nested_table(dict, at, depth).map(Item::Table);
    }
    if let Ok(list) = value
        .cast::<PyList>()
        .map(|l| l.as_any().clone())
        .or_else(|_| value.cast::<PyTuple>().map(|t| t.as_any().clone()))
    {
        let items: Vec<Bound<'_, PyAny>> = list.try_iter()?.collect::<PyResult<_>>()?;
        if !items.is_empty() && items.iter().all(|i| i.cast::<PyDict>().is_ok()) {
            let mut tables = ArrayOfTables::new();
            for (k, entry) in items.iter().enumerate() {
                tables.push(nested_table(entry.cast::<PyDict>()?, &format!("{at}[{k}]"), depth + 1)?);
            }
            return Ok(Item::ArrayOfTables(tables));
        }
    }
    value_of(value, at, depth).map(Item::Value)
}

/// A dict as a TOML table; `at` is its key path in messages (empty at the top).
pub fn table(dict: &Bound<'_, PyDict>, at: &str) -> PyResult<Table> {
    nested_table(dict, at, 0)
}

fn nested_table(dict: &Bound<'_, PyDict>, at: &str, depth: usize) -> PyResult<Table> {
    check_depth(at, depth)?;
    let mut table = Table::new();
    for (key, value) in dict.iter() {
        let key = key_of(&key, at)?;
        let path = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        table.insert(&key, item(&value, &path, depth + 1)?);
    }
    Ok(table)
}

/// A dict's key, which TOML has only as a string.
fn key_of(key: &Bound<'_, PyAny>, at: &str) -> PyResult<String> {
    key.extract()
        .map_err(|_| PyTypeError::new_err(format!("{at}: keys must be strings, got {key:?}")))
}

fn value_of(value: &Bound<'_, PyAny>, at: &str, depth: usize) -> PyResult<Value> {
    check_depth(at, depth)?;
    // bool before int: a Python bool is an int.
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::from(value.extract::<bool>()?));
    }
    if value.is_instance_of::<PyInt>() {
        let int = value.extract::<i64>().map_err(|_| {
            ScenarioError::new_err(format!(
                "{at}: {value} does not fit a TOML integer (−2⁶³ to 2⁶³ − 1); give a float if a number that large is meant"
            ))
        })?;
        return Ok(Value::from(int));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(Value::from(value.extract::<f64>()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Value::from(value.extract::<String>()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut inline = InlineTable::new();
        for (key, v) in dict.iter() {
            let key = key_of(&key, at)?;
            inline.insert(&key, value_of(&v, &format!("{at}.{key}"), depth + 1)?);
        }
        return Ok(Value::InlineTable(inline));
    }
    if value.cast::<PyList>().is_ok() || value.cast::<PyTuple>().is_ok() {
        let mut array = Array::new();
        for (k, v) in value.try_iter()?.enumerate() {
            array.push(value_of(&v?, &format!("{at}[{k}]"), depth + 1)?);
        }
        return Ok(Value::Array(array));
    }
    Err(PyTypeError::new_err(format!(
        "{at}: a scenario holds dicts, lists, bools, ints, floats and strings, not {}",
        value.get_type().name()?
    )))
}

#[pymethods]
impl Scenario {
    /// Read and validate a scenario file.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The TOML file (``scenarios/reference.toml`` documents every field).
    ///
    /// Returns
    /// -------
    /// Scenario
    ///
    /// Raises
    /// ------
    /// ScenarioError
    ///     Located at the file, line and field, saying what is valid.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        // As the CLI reads it (size cap, UTF-8, a directory), with its messages.
        let source = absolute(&path);
        Self::validated(py, path, source, |path| {
            CoreScenario::load_document(path).map_err(invalid)
        })
    }

    /// Validate scenario text.
    ///
    /// Parameters
    /// ----------
    /// text : str
    ///     A scenario file's text.
    /// name : str, optional
    ///     Stands for its file in messages and gives the default name. Default ``"scenario.toml"``.
    ///
    /// Returns
    /// -------
    /// Scenario
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario.toml"))]
    fn parse(py: Python<'_>, text: String, name: &str) -> PyResult<Self> {
        Self::from_text(py, text, PathBuf::from(name), absolute(Path::new(name)))
    }

    /// Validate a dict with the structure of the TOML file.
    ///
    /// Parameters
    /// ----------
    /// structure : dict
    ///     What ``tomllib.load`` gives for a scenario file: ``{"duration": 10.0, "channels":
    ///     {"roll": {...}}, "controllers": [{...}]}``.
    /// name : str, optional
    ///     Stands for its file in messages. Default ``"scenario.toml"``.
    ///
    /// Returns
    /// -------
    /// Scenario
    ///
    /// Raises
    /// ------
    /// ScenarioError, TypeError
    ///     Located by the dict's key path.
    #[staticmethod]
    #[pyo3(signature = (structure, name = "scenario.toml"))]
    fn from_dict(structure: &Bound<'_, PyDict>, name: &str) -> PyResult<Self> {
        let mut document = DocumentMut::new();
        *document.as_table_mut() = table(structure, "")?;
        let made = format!("the dict given as {name}");
        Self::from_document(
            structure.py(),
            document,
            PathBuf::from(name),
            absolute(Path::new(name)),
            made,
        )
    }

    /// A copy with fields set, validated again.
    ///
    /// Parameters
    /// ----------
    /// values : dict of str to float
    ///     Dotted field path → number, as a campaign names fields: ``"vehicle.mass"``,
    ///     ``"channels.*.disturbance.phase"``, ``"controllers.SMC.gains.roll.kappa"``,
    ///     ``"position.reference.center.2"``.
    ///
    /// Returns
    /// -------
    /// Scenario
    fn with_values(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut document = self.document.clone();
        let field_set = FieldSet::new(&self.document, &self.inner);
        for (key, value) in values.iter() {
            let field: String = key.extract()?;
            let value: f64 = value
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{field}: the value must be a number, got {value:?}")))?;
            let targets = field_set.targets(&field).map_err(ScenarioError::new_err)?;
            for target in &targets {
                fields::set(&mut document, target, value).map_err(ScenarioError::new_err)?;
            }
        }
        let made = format!("{} with_values({})", self.file.display(), values.repr()?);
        Self::from_document(values.py(), document, self.file.clone(), self.source.clone(), made)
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
