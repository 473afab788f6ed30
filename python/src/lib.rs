//! `gelcrawl._gelcrawl`: the Python extension over the gelcrawl library (PyO3). It calls the
//! library in-process and re-implements nothing: scenarios are loaded by
//! `gelcrawl::scenario` (the `--set` override syntax included), runs by
//! `gelcrawl::simulate::run`, the sampled fields are the library's trajectory
//! (`gelcrawl::trajectory::Trajectory`, also what a recording reads back as), ParaView output is
//! `gelcrawl::vtk`,
//! comparisons and sweeps are `gelcrawl::compare` and `gelcrawl::sweep`. Results cross as
//! numpy arrays and as the library's own JSON (the document `gelcrawl run --json` prints),
//! decoded by Python's `json` module. The GIL is released while the library computes.
//!
//! The pure-Python layer (python/gelcrawl/__init__.py) wraps these functions in the public
//! API (DataFrames, progress bars); see python/gelcrawl/_gelcrawl.pyi for the signatures.

// the libm crate's maths for the whole extension, so its numbers are the CLI's (docs/model.md §11)
use gelcrawl_portable_math as _;

use gelcrawl::error::Interruption;
use gelcrawl::scenario::schema::Kind;
use gelcrawl::scenario::{self, ScenarioError, Value};
use gelcrawl::simulate::{self, SimError, StepEvent, StepObserver};
use gelcrawl::trajectory::{Sample, SampleSink, Trajectory};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

pyo3::create_exception!(
    _gelcrawl,
    SolverError,
    PyRuntimeError,
    "The time integration failed. The message is the CLI's (where and what to try); the \
     attributes say where: t_min (simulated minutes), t_s, cycle (1-based), phase (as the message \
     names it, e.g. 'swell (cold)'), method, reason, hint."
);

/// How often the progress callback and the interrupt check run, in wall-clock time.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The Python exception of a library error, from its variant, as the CLI's exit codes: bad
/// input ValueError (2), a failed simulation SolverError (1; a run's with where it failed,
/// [`sim_error`]), an I/O failure OSError (1), an interruption KeyboardInterrupt (130; a
/// comparison's with `partial_json`, the document of the points that finished). The one place
/// library errors become exceptions.
fn py_error(py: Python<'_>, e: &gelcrawl::Error) -> PyErr {
    use gelcrawl::error::{Error, SimulationError};
    let message = e.to_string();
    match e.root() {
        Error::Input(_) => PyValueError::new_err(message),
        Error::Simulation(SimulationError::Run(s)) => sim_error(py, s, message),
        Error::Simulation(_) => SolverError::new_err(message),
        Error::Io { .. } => PyOSError::new_err(message),
        Error::Interrupted(i) => {
            let err = PyKeyboardInterrupt::new_err(message);
            if let Interruption::Compare(c) = i
                && let Ok(json) = to_json(&*c.finished)
            {
                let _ = err.value(py).setattr("partial_json", json);
            }
            err
        }
        Error::Context { .. } => unreachable!("root() is not a context"),
    }
}

/// The SolverError (or KeyboardInterrupt; for an observer's failure the exception of the
/// observer's error) of a failed run, with `message` (the error's, with any context).
fn sim_error(py: Python<'_>, e: &SimError, message: String) -> PyErr {
    // a failed simulation with where it stopped: the time, cycle, phase and reason as attributes
    let located = |t_min: f64, cycle: usize, phase: &str, reason: &str| {
        let err = SolverError::new_err(message.clone());
        let v = err.value(py);
        let _ = v.setattr("t_min", t_min);
        let _ = v.setattr("t_s", t_min * 60.0);
        let _ = v.setattr("cycle", cycle);
        let _ = v.setattr("phase", phase);
        let _ = v.setattr("reason", reason);
        err
    };
    match e {
        SimError::Solver {
            method,
            t_min,
            cycle,
            phase,
            reason,
            hint,
        } => {
            let err = located(*t_min, *cycle, phase, reason);
            let v = err.value(py);
            let _ = v.setattr("method", method.as_str());
            let _ = v.setattr("hint", hint.as_str());
            err
        }
        SimError::Interrupted { .. } => PyKeyboardInterrupt::new_err(message),
        // the protocol schedule could not go on (docs/model.md §13): a phase's guard or an
        // unreachable target, a failed simulation with where it stopped
        SimError::Protocol {
            t_min,
            cycle,
            phase,
            reason,
        } => located(*t_min, *cycle, phase, reason),
        // `gelcrawl::Error::from` turns an observer's failure into the observer's own error
        // (py_error maps it: a full disk OSError); a SimError wrapped by hand gets the same
        SimError::Observer { source, .. } => match source.kind() {
            gelcrawl::ErrorKind::Input => PyValueError::new_err(message),
            gelcrawl::ErrorKind::Io => PyOSError::new_err(message),
            gelcrawl::ErrorKind::Interrupted => PyKeyboardInterrupt::new_err(message),
            gelcrawl::ErrorKind::Simulation => match source.sim_error() {
                Some(s) => sim_error(py, s, message),
                None => SolverError::new_err(message),
            },
        },
    }
}

fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

fn to_json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string_pretty(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A scenario: TOML text (a file's, the embedded default's or a dict's) with `--set`
/// overrides, resolved and validated by the library, then typed values set on it
/// (`Scenario::with`, docs/python.md "Typed values").
#[pyclass(module = "gelcrawl._gelcrawl", frozen, name = "Scenario")]
#[derive(Clone)]
struct PyScenario {
    /// The TOML text before the overrides.
    text: String,
    /// What messages call the text (a path, the default's name, "<dict>").
    source: String,
    /// The file, if the text is one's.
    path: Option<PathBuf>,
    overrides: Vec<String>,
    /// The typed values, in the order they were set: `scenario` is the text with the overrides,
    /// then these set by `Scenario::with`.
    values: Vec<(String, Value)>,
    scenario: scenario::Scenario,
}

fn resolve(
    text: &str,
    source: &str,
    overrides: &[String],
) -> Result<scenario::Scenario, ScenarioError> {
    let mut table = scenario::file::parse_toml(text, source)?;
    scenario::file::apply_overrides_noting(&mut table, overrides)?;
    scenario::file::scenario_from_table(table)
}

/// `scenario` with the typed `values` set (`Scenario::with`, validated); bad input is a
/// ValueError with the library's message.
fn with_values(
    scenario: &scenario::Scenario,
    values: &[(String, Value)],
) -> PyResult<scenario::Scenario> {
    if values.is_empty() {
        return Ok(scenario.clone());
    }
    let values: Vec<(&str, Value)> = values
        .iter()
        .map(|(k, v)| (k.as_str(), v.clone()))
        .collect();
    scenario.with(&values).map_err(value_error)
}

/// The exception of an unknown key: `gelcrawl.UnknownKeyError` (a KeyError and a ValueError),
/// with the library's message (the "did you mean" and the valid keys).
fn unknown_key(py: Python<'_>, key: &str) -> PyErr {
    let message = scenario::schema::unknown_key(key).to_string();
    match py
        .import("gelcrawl._gelcrawl")
        .and_then(|m| m.getattr("UnknownKeyError"))
        .and_then(|cls| cls.call1((message.clone(),)))
    {
        Ok(e) => PyErr::from_value(e),
        Err(_) => PyValueError::new_err(message),
    }
}

/// The typed value of `key` from a Python object: a float or int (not a bool) a number in SI
/// units, a str a text (a choice, a name, or a quantity with a unit such as "3 min"), a list or
/// tuple of lists or tuples of numbers a table (rows in SI units). Anything else is a TypeError
/// naming the key; a NaN or an infinity a ValueError naming it.
fn value_of(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let type_name = || {
        obj.get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".to_string())
    };
    let number = |x: &Bound<'_, PyAny>, at: &str| -> PyResult<Option<f64>> {
        if x.is_instance_of::<PyBool>()
            || !(x.is_instance_of::<PyFloat>() || x.is_instance_of::<PyInt>())
        {
            return Ok(None);
        }
        let v: f64 = x.extract()?;
        if !v.is_finite() {
            let shown = x.repr().map(|r| r.to_string()).unwrap_or_default();
            return Err(PyValueError::new_err(format!(
                "{at} = {shown}: expected a finite number"
            )));
        }
        Ok(Some(v))
    };
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::Text(obj.extract()?));
    }
    if let Some(x) = number(obj, key)? {
        return Ok(Value::Number(x));
    }
    let sequence =
        |x: &Bound<'_, PyAny>| x.is_instance_of::<PyList>() || x.is_instance_of::<PyTuple>();
    if !obj.is_instance_of::<PyBool>() && sequence(obj) {
        let mut rows = Vec::new();
        for (i, row) in obj.try_iter()?.enumerate() {
            let row = row?;
            if !sequence(&row) {
                return Err(PyTypeError::new_err(format!(
                    "{key}[{i}]: expected a row (a list of numbers in SI units), found {}",
                    row.get_type().name()?
                )));
            }
            let mut cells = Vec::new();
            for (j, x) in row.try_iter()?.enumerate() {
                let x = x?;
                match number(&x, &format!("{key}[{i}][{j}]"))? {
                    Some(v) => cells.push(v),
                    None => {
                        return Err(PyTypeError::new_err(format!(
                            "{key}[{i}][{j}]: expected a number in SI units, found {}",
                            x.get_type().name()?
                        )));
                    }
                }
            }
            rows.push(cells);
        }
        return Ok(Value::Table(rows));
    }
    Err(PyTypeError::new_err(format!(
        "{key}: expected a number (SI units), a string (a choice, a name or a quantity with a \
         unit, e.g. \"3 min\") or a list of rows of numbers, found {}",
        type_name()
    )))
}

/// The typed values of a dict `{key: value}` or a sequence of `(key, value)` pairs, in order;
/// an unknown key is an UnknownKeyError.
fn typed_values(py: Python<'_>, values: &Bound<'_, PyAny>) -> PyResult<Vec<(String, Value)>> {
    let items = match values.cast::<PyDict>() {
        Ok(d) => d.items().into_any(),
        Err(_) => values.clone(),
    };
    let mut out = Vec::new();
    for item in items.try_iter()? {
        let (key, value): (String, Bound<'_, PyAny>) = item?.extract()?;
        if scenario::schema::lookup(&key).is_none() {
            return Err(unknown_key(py, &key));
        }
        let value = value_of(&key, &value)?;
        out.push((key, value));
    }
    Ok(out)
}

/// A typed value as a Python object: a float (an int for a count), a str, a list of lists.
fn py_value(py: Python<'_>, key: &str, value: &Value) -> PyResult<Py<PyAny>> {
    let count = scenario::schema::lookup(key).is_some_and(|k| matches!(k.kind, Kind::Count { .. }));
    match value {
        Value::Number(x) if count && x.fract() == 0.0 && *x >= 0.0 && *x <= u64::MAX as f64 => {
            (*x as u64).into_py_any(py)
        }
        Value::Number(x) => x.into_py_any(py),
        Value::Text(t) => t.into_py_any(py),
        Value::Table(rows) => rows.into_py_any(py),
    }
}

/// A typed value as the `--set KEY=VALUE` text that reads back as exactly it
/// (`gelcrawl::scenario::Value::set_text`). Only for the library's entry points that take
/// `--set` texts (`CompareOptions::overrides`, `fit::Calibration::from_file`).
fn set_text(key: &str, value: &Value) -> String {
    format!("{key}={}", value.set_text())
}

/// `--set` texts from a sequence of strings (as given) and `(key, value)` pairs (typed values,
/// [`set_text`]), in order.
fn set_texts(py: Python<'_>, items: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    for item in items.try_iter()? {
        let item = item?;
        if item.is_instance_of::<PyString>() {
            out.push(item.extract()?);
        } else {
            let one = PyList::new(py, [item])?;
            for (k, v) in typed_values(py, one.as_any())? {
                out.push(set_text(&k, &v));
            }
        }
    }
    Ok(out)
}

/// A bound or an axis value as the CLI's text: a str as given (a quantity with its unit, or the
/// CLI's own value text), a number (not a bool) in the library's shortest exact form
/// (`gelcrawl::format::shortest`); anything else a TypeError naming `at`.
fn cli_value(at: &str, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    if obj.is_instance_of::<PyString>() {
        return obj.extract();
    }
    if !obj.is_instance_of::<PyBool>()
        && (obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>())
    {
        let x: f64 = obj.extract()?;
        return Ok(gelcrawl::format::shortest(x));
    }
    Err(PyTypeError::new_err(format!(
        "{at}: expected a number (SI units) or a string, found {}",
        obj.get_type().name()?
    )))
}

/// The CLI texts of a sequence of strings (kept as given) and `(key, value)` pairs, each pair
/// written by `text(key, value)`.
fn cli_texts(
    items: &Bound<'_, PyAny>,
    text: impl Fn(&str, &Bound<'_, PyAny>) -> PyResult<String>,
) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    for item in items.try_iter()? {
        let item = item?;
        if item.is_instance_of::<PyString>() {
            out.push(item.extract()?);
        } else {
            let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
            out.push(format!("{key}={}", text(&key, &value)?));
        }
    }
    Ok(out)
}

/// The CLI's `--axis KEY=VALUES` texts of a sequence of strings (as given) and `(key, values)`
/// pairs (a list of values joined by commas, or one value; [`cli_value`]). The library's grid
/// parser (`gelcrawl::grid::parse_axis`) reads them, as the CLI's.
fn axis_texts(items: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    cli_texts(items, |key, values| {
        if values.is_instance_of::<PyList>() || values.is_instance_of::<PyTuple>() {
            let mut texts = Vec::new();
            for (i, v) in values.try_iter()?.enumerate() {
                texts.push(cli_value(&format!("axes[{key:?}][{i}]"), &v?)?);
            }
            Ok(texts.join(","))
        } else {
            cli_value(&format!("axes[{key:?}]"), values)
        }
    })
}

/// The CLI's `--vary KEY=MIN:MAX` texts of a sequence of strings (as given) and `(key, (min,
/// max))` pairs ([`cli_value`]), read by `gelcrawl::optimize::parse_variables` as the CLI's.
fn vary_texts(items: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    cli_texts(items, |key, bounds| {
        let (lo, hi): (Bound<'_, PyAny>, Bound<'_, PyAny>) = bounds.extract()?;
        let lo = cli_value(&format!("vary[{key:?}][0]"), &lo)?;
        let hi = cli_value(&format!("vary[{key:?}][1]"), &hi)?;
        Ok(format!("{lo}:{hi}"))
    })
}

/// Whether the `--set` text `text` sets `key`, a key exclusive with it, or a key that applies
/// only under some values of the choice `key` (which a typed set of the choice would drop).
fn sets_key(text: &str, key: &str) -> bool {
    let set = text.split_once('=').map_or(text, |(k, _)| k).trim();
    if set == key {
        return true;
    }
    match (set.split_once('.'), key.split_once('.')) {
        (Some((s1, n1)), Some((s2, n2))) if s1 == s2 => {
            scenario::file::exclusive_with(s1, n1).contains(&n2)
                || scenario::schema::lookup(set).is_some_and(|k| {
                    matches!(k.applies, scenario::schema::Applies::When { key: choice, .. } if choice == n2)
                })
        }
        _ => false,
    }
}

#[pymethods]
impl PyScenario {
    /// Scenario(path=None, overrides=()): the TOML file `path`, or the embedded default
    /// (the paper's c = 0.67, s/w = 0.5 experiment), with overrides "section.key=value"
    /// as `gelcrawl run --set` takes them. Raises ValueError with the CLI's message.
    #[new]
    #[pyo3(signature = (path=None, overrides=Vec::new()))]
    fn new(path: Option<PathBuf>, overrides: Vec<String>) -> PyResult<PyScenario> {
        let source = scenario::ScenarioSource::read(path.as_deref()).map_err(value_error)?;
        let (scenario, _) = source.scenario(&overrides).map_err(value_error)?;
        Ok(PyScenario {
            source: source.name(),
            text: source.text,
            path,
            overrides,
            values: Vec::new(),
            scenario,
        })
    }

    /// A scenario from the JSON text of a dict laid out like a scenario file (sections of
    /// keys; quantities as numbers in SI or unit strings).
    #[staticmethod]
    #[pyo3(signature = (json, overrides=Vec::new()))]
    fn from_json(json: &str, overrides: Vec<String>) -> PyResult<PyScenario> {
        let value: serde_json::Value = serde_json::from_str(json).map_err(value_error)?;
        let table: toml::Table = toml::Table::try_from(value)
            .map_err(|e| value_error(format!("the scenario dict is not a TOML table: {e}")))?;
        let text = toml::to_string(&table).map_err(value_error)?;
        let source = "<dict>".to_string();
        let scenario = resolve(&text, &source, &overrides).map_err(value_error)?;
        Ok(PyScenario {
            text,
            source,
            path: None,
            overrides,
            values: Vec::new(),
            scenario,
        })
    }

    /// What `restore` takes to rebuild this scenario (pickling): (text, source, path,
    /// overrides, values as (key, value) pairs).
    #[allow(clippy::type_complexity)]
    fn state(
        &self,
        py: Python<'_>,
    ) -> PyResult<(
        String,
        String,
        Option<PathBuf>,
        Vec<String>,
        Vec<(String, Py<PyAny>)>,
    )> {
        Ok((
            self.text.clone(),
            self.source.clone(),
            self.path.clone(),
            self.overrides.clone(),
            self.values(py)?,
        ))
    }

    /// The scenario of a `state()`: its text (not the file read again) with its overrides, then
    /// its typed values.
    #[staticmethod]
    fn restore(
        py: Python<'_>,
        text: String,
        source: String,
        path: Option<PathBuf>,
        overrides: Vec<String>,
        values: &Bound<'_, PyAny>,
    ) -> PyResult<PyScenario> {
        let values = typed_values(py, values)?;
        let scenario = resolve(&text, &source, &overrides).map_err(value_error)?;
        let scenario = with_values(&scenario, &values)?;
        Ok(PyScenario {
            text,
            source,
            path,
            overrides,
            values,
            scenario,
        })
    }

    /// This scenario with more overrides (applied after the present ones, to the text; typed
    /// values stay set after them, so an override of a key a typed value sets, or of a key
    /// exclusive with it, is refused).
    fn with_overrides(&self, overrides: Vec<String>) -> PyResult<PyScenario> {
        for o in &overrides {
            if let Some((key, _)) = self.values.iter().find(|(k, _)| sets_key(o, k)) {
                return Err(value_error(format!(
                    "--set {o:?}: {key} is a typed value of this scenario (with_values), which \
                     applies after the overrides: set it with with_values"
                )));
            }
        }
        let mut all = self.overrides.clone();
        all.extend(overrides);
        let scenario = resolve(&self.text, &self.source, &all).map_err(value_error)?;
        let scenario = with_values(&scenario, &self.values)?;
        Ok(PyScenario {
            overrides: all,
            scenario,
            ..self.clone()
        })
    }

    /// This scenario with typed values set, in order (`Scenario::with`, then validated): a dict
    /// `{key: value}` or `(key, value)` pairs; a float or int is a number in SI units, a str a
    /// choice, a name or a quantity with a unit ("3 min"), a list of rows of numbers a table.
    /// The same scenario, and the same first error, as `--set` overrides of the same values.
    /// An unknown key raises UnknownKeyError, a value of another type TypeError, a value out of
    /// range ValueError (the library's message: the key, the value and the range).
    fn with_values(&self, py: Python<'_>, values: &Bound<'_, PyAny>) -> PyResult<PyScenario> {
        let new = typed_values(py, values)?;
        let scenario = with_values(&self.scenario, &new)?;
        let mut all = self.values.clone();
        all.extend(new);
        Ok(PyScenario {
            values: all,
            scenario,
            ..self.clone()
        })
    }

    /// The value of the dotted key `key` in the resolved scenario: a float in SI units (an int
    /// for a count), a str (a choice or a name), a list of rows (a table), or None when the
    /// scenario does not use the key (`friction.mu_plus` under the ratchet law). An unknown key
    /// raises UnknownKeyError with the library's "did you mean".
    fn get(&self, py: Python<'_>, key: &str) -> PyResult<Option<Py<PyAny>>> {
        if scenario::schema::lookup(key).is_none() {
            return Err(unknown_key(py, key));
        }
        match self.scenario.get(key).map_err(value_error)? {
            Some(v) => py_value(py, key, &v).map(Some),
            None => Ok(None),
        }
    }

    /// The typed values set, in order, as (key, value) pairs.
    #[getter]
    fn values(&self, py: Python<'_>) -> PyResult<Vec<(String, Py<PyAny>)>> {
        self.values
            .iter()
            .map(|(k, v)| Ok((k.clone(), py_value(py, k, v)?)))
            .collect()
    }

    /// The overrides and then the typed values as `--set KEY=VALUE` texts that read back as
    /// exactly this scenario from its text (a number in the library's shortest form, a text as
    /// a TOML string): what `gelcrawl run FILE --set ...` takes, and what the library's entry
    /// points that take texts (compare, fit) receive.
    fn set_args(&self) -> Vec<String> {
        let mut out = self.overrides.clone();
        out.extend(self.values.iter().map(|(k, v)| set_text(k, v)));
        out
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// The file it was read from (None for the embedded default or a dict).
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// The overrides applied, in order.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// What messages call the text: the file's path, the embedded default's name, or
    /// "<dict>".
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// The source text, before the overrides.
    #[getter]
    fn source_text(&self) -> String {
        self.text.clone()
    }

    /// The scenario fully resolved (every default filled in, overrides applied, SI units), as
    /// `gelcrawl scenario FILE` prints it.
    fn to_toml(&self) -> String {
        scenario::to_resolved_toml(&self.scenario)
    }

    /// JSON of the derived quantities (`gelcrawl check`): confinement, phi0, L0, equilibrium
    /// strains, friction coefficients...
    fn check_json(&self) -> PyResult<String> {
        to_json(&gelcrawl::derived::Derived::new(&self.scenario))
    }

    /// The `gelcrawl check` report as text.
    fn check_report(&self) -> String {
        let s = &self.scenario;
        gelcrawl::report::derived_report(s, &gelcrawl::derived::Derived::new(s))
    }

    /// Simulated duration of the run [s].
    #[getter]
    fn duration_s(&self) -> f64 {
        self.scenario.duration()
    }

    /// Time between samples of the sampled fields [s] (output.sample_interval).
    #[getter]
    fn sample_interval_s(&self) -> f64 {
        self.scenario.output.sample_interval
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?} from {}{}{})",
            self.scenario.name,
            self.source,
            if self.overrides.is_empty() {
                String::new()
            } else {
                format!(", overrides {:?}", self.overrides)
            },
            if self.values.is_empty() {
                String::new()
            } else {
                let v: Vec<String> = self
                    .values
                    .iter()
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect();
                format!(", values [{}]", v.join(", "))
            }
        )
    }
}

/// Polls the Python interrupt and calls the progress callback at most every PROGRESS_EVERY.
struct Progress {
    callback: Option<Py<PyAny>>,
    last: Instant,
    end: f64,
    stop: StopFlag,
    error: Option<PyErr>,
}

impl Progress {
    fn new(callback: Option<Py<PyAny>>, end: f64) -> Progress {
        Progress {
            callback,
            last: Instant::now(),
            end,
            stop: StopFlag::new(),
            error: None,
        }
    }

    fn tick(&mut self, t: f64, force: bool) {
        if !force && self.last.elapsed() < PROGRESS_EVERY {
            return;
        }
        self.last = Instant::now();
        let result = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if let Some(cb) = &self.callback {
                cb.call1(py, (t, self.end))?;
            }
            Ok(())
        });
        if let Err(e) = result {
            self.error = Some(e);
            self.stop.0.store(true, Ordering::SeqCst);
        }
    }
}

/// The sampled fields of a run as numpy arrays (samples x nodes / elements), from the
/// library's one trajectory type (`gelcrawl::trajectory::Trajectory`).
fn samples_dict(py: Python<'_>, tr: Trajectory) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let s = tr.len();
    let (n, e) = (tr.nodes, tr.elements);
    let mat = |v: Vec<f64>, cols: usize| -> PyResult<Bound<'_, PyAny>> {
        Ok(PyArray1::from_vec(py, v).reshape([s, cols])?.into_any())
    };
    // one entry per anchor point per sample
    let ap_sample: Vec<u32> = (0..s)
        .flat_map(|k| std::iter::repeat_n(k as u32, tr.anchor_points_of(k).len()))
        .collect();
    let ap_time_s: Vec<f64> = ap_sample.iter().map(|&k| tr.time_s[k as usize]).collect();
    let aps = &tr.anchor_points;
    let ap = PyDict::new(py);
    ap.set_item("sample", PyArray1::from_vec(py, ap_sample))?;
    ap.set_item("time_s", PyArray1::from_vec(py, ap_time_s))?;
    ap.set_item(
        "reference_m",
        PyArray1::from_vec(py, aps.iter().map(|a| a.reference_m).collect()),
    )?;
    ap.set_item(
        "position_m",
        PyArray1::from_vec(py, aps.iter().map(|a| a.position_m).collect()),
    )?;
    ap.set_item(
        "alpha",
        PyArray1::from_vec(py, aps.iter().map(|a| a.alpha).collect()),
    )?;
    ap.set_item(
        "extending",
        PyArray1::from_vec(py, aps.iter().map(|a| a.extending).collect()),
    )?;
    let cycle: Vec<u32> = tr.cycle.iter().map(|&c| c as u32 + 1).collect();
    let phase: Vec<&str> = tr.phase.iter().map(|&p| phase_name(p)).collect();
    d.set_item("time_s", PyArray1::from_vec(py, tr.time_s))?;
    d.set_item("reference_x_m", PyArray1::from_vec(py, tr.reference_x_m))?;
    d.set_item("element_x_m", PyArray1::from_vec(py, tr.element_x_m))?;
    d.set_item("x_m", mat(tr.x_m, n)?)?;
    d.set_item("velocity_m_s", mat(tr.velocity_m_s, n)?)?;
    d.set_item("stuck", PyArray1::from_vec(py, tr.stuck).reshape([s, n])?)?;
    d.set_item("wall_shear_pa", mat(tr.wall_shear_pa, n)?)?;
    d.set_item("strain", mat(tr.strain, e)?)?;
    d.set_item("phi", mat(tr.phi, e)?)?;
    d.set_item("axial_stress_pa", mat(tr.axial_stress_pa, e)?)?;
    d.set_item("normal_pressure_pa", mat(tr.normal_pressure_pa, e)?)?;
    d.set_item("centre_m", PyArray1::from_vec(py, tr.centre_m))?;
    d.set_item("length_m", PyArray1::from_vec(py, tr.length_m))?;
    d.set_item(
        "bath_temperature_k",
        PyArray1::from_vec(py, tr.bath_temperature_k),
    )?;
    d.set_item(
        "gel_temperature_k",
        PyArray1::from_vec(py, tr.gel_temperature_k),
    )?;
    d.set_item("cycle", PyArray1::from_vec(py, cycle))?;
    d.set_item("phase", phase)?;
    d.set_item("anchor_points", ap)?;
    Ok(d)
}

/// The phase as the recording names it ("swell", "deswell").
fn phase_name(p: gelcrawl::schedule::Phase) -> &'static str {
    match p {
        gelcrawl::schedule::Phase::Swell => "swell",
        gelcrawl::schedule::Phase::Deswell => "deswell",
    }
}

/// The run's observer: collects the samples (when asked; a sample at a cycle end comes
/// labelled as the ending cycle's, by the library's sampler) and drives the progress callback.
struct Collector {
    samples: Option<Trajectory>,
    interval: f64,
    progress: Progress,
}

impl StepObserver for Collector {
    fn step(&mut self, e: &StepEvent) -> gelcrawl::Result<()> {
        self.progress.tick(e.snapshot.t, false);
        Ok(())
    }
    fn sample_interval(&self) -> Option<f64> {
        self.samples.as_ref().map(|_| self.interval)
    }
    fn sample(&mut self, s: &Sample) -> gelcrawl::Result<()> {
        match &mut self.samples {
            Some(tr) => tr.push(s),
            None => Ok(()),
        }
    }
}

/// _run(scenario, samples=True, vtk=None, progress=None) -> dict: runs `scenario` with the GIL
/// released. Returns {"json": the `gelcrawl run --json` document, "summary": it decoded,
/// "samples": the sampled fields as numpy arrays or None, "vtk": {dir, samples, bytes} or None}.
#[pyfunction]
#[pyo3(signature = (scenario, samples=true, vtk=None, progress=None))]
fn _run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    samples: bool,
    vtk: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &scenario.scenario;
    let mut collector = Collector {
        samples: (samples || vtk.is_some()).then(|| Trajectory::new(true)),
        interval: s.output.sample_interval,
        progress: Progress::new(progress, s.duration()),
    };
    let outcome = py.detach(|| {
        let physics = gelcrawl::physics::Physics::new(s);
        let stop = collector.progress.stop.clone();
        let stop = || stop.get();
        let (result, vtk_stats) = match &vtk {
            Some(dir) => {
                let mut series = gelcrawl::vtk::VtkSeries::new(s, dir, &mut collector)?;
                let result = simulate::run_physics(&physics, &mut series, &stop);
                let stats = match &result {
                    Ok(_) => Some(series.finish()?),
                    Err(_) => None,
                };
                (result, stats)
            }
            None => (simulate::run_physics(&physics, &mut collector, &stop), None),
        };
        collector.progress.tick(s.duration(), true);
        Ok::<_, gelcrawl::Error>((result, vtk_stats))
    });
    let (result, vtk_stats) = match outcome {
        Ok(x) => x,
        Err(e) => return Err(py_error(py, &e)),
    };
    if let Some(e) = collector.progress.error.take() {
        return Err(e);
    }
    let r = result.map_err(|e| py_error(py, &e.into()))?;
    let json = to_json(&r)?;
    let d = PyDict::new(py);
    d.set_item("summary", json_loads(py, &json)?)?;
    d.set_item("json", json)?;
    match collector.samples {
        Some(tr) => d.set_item("samples", samples_dict(py, tr)?)?,
        None => d.set_item("samples", py.None())?,
    }
    match vtk_stats {
        Some(v) => {
            let vd = PyDict::new(py);
            vd.set_item("dir", v.dir)?;
            vd.set_item("samples", v.samples)?;
            vd.set_item("bytes", v.bytes)?;
            d.set_item("vtk", vd)?;
        }
        None => d.set_item("vtk", py.None())?,
    }
    Ok(d)
}

/// A stop flag shared between the observer (which raises it) and the solver's poll.
#[derive(Clone)]
struct StopFlag(std::sync::Arc<AtomicBool>);

impl StopFlag {
    fn new() -> StopFlag {
        StopFlag(std::sync::Arc::new(AtomicBool::new(false)))
    }
    fn get(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// _read_recording(path) -> dict: a recording written by `gelcrawl run -o`, read by the
/// library's MCAP reader: {"samples": the sampled fields as in _run, "cycles": the cycle ends
/// (index, t_s, centre_m, step_m), "mean_step_m", "metadata": the file's metadata}.
#[pyfunction]
fn _read_recording(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    use gelcrawl::record::{inspect, read};
    let rec = py
        .detach(|| read::read_file(&path, read::ReadOptions { profiles: true }))
        .map_err(|e| py_error(py, &e))?;
    let ins = inspect::inspect_recording(&rec).map_err(|e| py_error(py, &e))?;
    let samples = rec
        .trajectory()
        .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
    let d = PyDict::new(py);
    d.set_item("samples", samples_dict(py, samples)?)?;
    let cycles = PyDict::new(py);
    cycles.set_item(
        "index",
        PyArray1::from_vec(py, ins.cycles.iter().map(|c| c.index as u64).collect()),
    )?;
    cycles.set_item(
        "t_s",
        PyArray1::from_vec(py, ins.cycles.iter().map(|c| c.t_s).collect()),
    )?;
    cycles.set_item(
        "centre_m",
        PyArray1::from_vec(py, ins.cycles.iter().map(|c| c.centre_m).collect()),
    )?;
    cycles.set_item(
        "step_m",
        PyArray1::from_vec(py, ins.cycles.iter().map(|c| c.step_m).collect()),
    )?;
    d.set_item("cycles", cycles)?;
    d.set_item("mean_step_m", ins.mean_step_m)?;
    d.set_item(
        "metadata",
        ins.metadata.clone().into_iter().collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// Tells the sweep's progress callback of every point recorded (from the worker threads, each
/// call under the GIL); an exception of the callback stops the sweep and is raised.
struct SweepProgress {
    callback: Option<Py<PyAny>>,
    done: AtomicUsize,
    stop: AtomicBool,
    error: std::sync::Mutex<Option<PyErr>>,
}

impl SweepProgress {
    fn call(&self, args: (usize, Option<usize>)) {
        if let Some(cb) = &self.callback
            && let Err(e) = Python::attach(|py| cb.call1(py, args).map(drop))
        {
            self.stop.store(true, Ordering::SeqCst);
            let mut first = self.error.lock().unwrap_or_else(|e| e.into_inner());
            first.get_or_insert(e);
        }
    }
}

impl gelcrawl::sweep::SweepObserver for SweepProgress {
    fn started(&self, points: usize) {
        self.call((0, Some(points)));
    }
    fn point_done(&self, _point: usize, _failed: bool) {
        let done = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        self.call((done, None));
    }
}

/// _sweep(file, output, jobs=None, retry_failed=False, progress=None) -> str: runs (or resumes)
/// the sweep file `file` into the CSV `output` on `jobs` threads (None: all cores), as
/// `gelcrawl sweep FILE -o OUTPUT` does; returns (the summary JSON written beside the CSV, the
/// CLI's message listing the failed points or None): a failed point is a row of the CSV with its
/// error, as in the CLI, and an entry of the summary's `failures`. Ctrl-C raises
/// KeyboardInterrupt with the library's message (how many points the CSV holds) within
/// PROGRESS_EVERY plus one solver step of every running point.
#[pyfunction]
#[pyo3(signature = (file, output, jobs=None, retry_failed=false, progress=None))]
fn _sweep(
    py: Python<'_>,
    file: PathBuf,
    output: PathBuf,
    jobs: Option<usize>,
    retry_failed: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, Option<String>)> {
    let opts = gelcrawl::sweep::SweepOptions {
        file,
        output: Some(output),
        jobs,
        retry_failed,
        ..Default::default()
    };
    let observer = SweepProgress {
        callback: progress,
        done: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
        error: std::sync::Mutex::new(None),
    };
    let (result, interrupt) = watched(py, |stop| {
        let halt = || stop() || observer.stop.load(Ordering::SeqCst);
        gelcrawl::sweep::run_sweep(&opts, &observer, &halt)
    });
    if let Some(e) = observer
        .error
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
    {
        return Err(e);
    }
    if let Some(e) = interrupt {
        // the sweep's own message (what is recorded, how to resume) when it stopped
        return Err(match &result {
            Err(r) if matches!(r.interruption(), Some(Interruption::Sweep(_))) => py_error(py, r),
            _ => e,
        });
    }
    let summary = result.map_err(|e| py_error(py, &e))?;
    let failed = gelcrawl::sweep::points_failed(&summary).map(|f| f.to_string());
    Ok((to_json(&summary)?, failed))
}

/// _compare(file, overrides, axes, optimum, dynamic, jobs, reading) -> (str, str | None):
/// `gelcrawl compare --json`'s document (`reading` is `--reading`: "corrected" or
/// "paper-literal", docs/model.md §9) (the dynamic step against the paper's quasi-static theory and
/// measurements; a point whose simulation failed is a row with its `dynamic_error`) and the
/// CLI's message listing the failed points (None when none failed). Ctrl-C raises KeyboardInterrupt
/// within PROGRESS_EVERY plus one solver step of every running point, its attribute
/// `partial_json` the document of the points that finished (in grid order, no optima).
#[pyfunction]
#[pyo3(signature = (file=None, overrides=None, axes=None, optimum=false, dynamic=true, jobs=None, reading="corrected"))]
#[allow(clippy::too_many_arguments)]
fn _compare(
    py: Python<'_>,
    file: Option<PathBuf>,
    overrides: Option<Bound<'_, PyAny>>,
    axes: Option<Bound<'_, PyAny>>,
    optimum: bool,
    dynamic: bool,
    jobs: Option<usize>,
    reading: &str,
) -> PyResult<(String, Option<String>)> {
    let reading = gelcrawl::quasistatic::Reading::parse(reading).map_err(|e| py_error(py, &e))?;
    // the library's comparison takes `--set` texts: typed values cross as their exact texts
    let overrides = match &overrides {
        Some(o) => set_texts(py, o)?,
        None => Vec::new(),
    };
    // and its grid axes: numbers as the library's shortest texts
    let axes = match &axes {
        Some(a) => axis_texts(a)?,
        None => Vec::new(),
    };
    let opts = gelcrawl::compare::CompareOptions {
        file,
        axes,
        overrides,
        optimum,
        no_dynamic: !dynamic,
        jobs,
        reading,
        ..Default::default()
    };
    let (result, interrupt) = watched(py, |stop| {
        gelcrawl::compare::run_comparison_until(&opts, stop)
    });
    if let Some(err) = interrupt {
        return Err(match &result {
            // the points that finished, as `partial_json` (py_error)
            Err(e) if matches!(e.interruption(), Some(Interruption::Compare(_))) => py_error(py, e),
            // every point finished as the interrupt came
            Ok(cmp) => {
                err.value(py).setattr("partial_json", to_json(cmp)?)?;
                err
            }
            Err(_) => err,
        });
    }
    let cmp = result.map_err(|e| py_error(py, &e))?;
    let failed = gelcrawl::compare::points_failed(&cmp).map(|f| f.to_string());
    Ok((to_json(&cmp)?, failed))
}

/// _periodic(scenario) -> str: `gelcrawl run --periodic --json`'s document: the periodic
/// steady state solved directly (Newton-Krylov shooting on the period map, docs/periodic.md):
/// orbit step and speed, cycle residual, Floquet multipliers, period integrations.
#[pyfunction]
fn _periodic(py: Python<'_>, scenario: &PyScenario) -> PyResult<String> {
    let s = &scenario.scenario;
    gelcrawl::limits::check_periodic(s).map_err(|e| py_error(py, &e))?;
    let outcome = py.detach(|| {
        // Ctrl-C: the signal is looked at every PROGRESS_EVERY of wall time, as in _run
        let last = std::cell::Cell::new(Instant::now());
        let pending = std::cell::RefCell::new(None::<PyErr>);
        let stop = || {
            if pending.borrow().is_some() {
                return true;
            }
            if last.get().elapsed() < PROGRESS_EVERY {
                return false;
            }
            last.set(Instant::now());
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                *pending.borrow_mut() = Some(e);
                return true;
            }
            false
        };
        let opts = gelcrawl::periodic::PeriodicOptions::default();
        let r = gelcrawl::periodic::solve(s, &opts, &stop);
        (r, pending.into_inner())
    });
    match outcome {
        (_, Some(e)) => Err(e),
        (Err(e), None) => Err(py_error(py, &e.into())),
        (Ok(r), None) => to_json(&r),
    }
}

/// _error_estimate(scenario) -> str: the `error_estimate` object of `gelcrawl run
/// --error-estimate --json` (docs/model.md §11 "Error estimate"): the scenario run as `gelcrawl
/// run` runs it, then at N/2 and at a 10x looser tolerance; the GIL released, Ctrl-C a
/// KeyboardInterrupt.
#[pyfunction]
fn _error_estimate(py: Python<'_>, scenario: &PyScenario) -> PyResult<String> {
    let s = &scenario.scenario;
    gelcrawl::estimate::variants(s).map_err(|e| py_error(py, &e))?;
    let out = interruptible(py, |stop| {
        let mut quiet = |_: &gelcrawl::simulate::StepEvent| -> gelcrawl::Result<()> { Ok(()) };
        let base = gelcrawl::simulate::run(s, &mut quiet, &|| stop())?;
        gelcrawl::estimate::error_estimate(s, &base, &|| stop())
    })?;
    match out {
        Ok(e) => to_json(&e),
        Err(e) => Err(py_error(py, &e)),
    }
}

/// Runs `work` on a thread of its own with the GIL released, this thread looking at Python's
/// signals every PROGRESS_EVERY of wall time meanwhile: a KeyboardInterrupt (Ctrl-C) raises the
/// stop flag `work` polls (the library polls it between steps on every worker thread) and is
/// returned beside `work`'s result, which then holds what finished. (The library runs its
/// simulations on worker threads, where Python's signals cannot be looked at: CPython handles
/// them on the main thread only.)
fn watched<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> T + Send,
) -> (T, Option<PyErr>) {
    let flag = AtomicBool::new(false);
    py.detach(|| {
        std::thread::scope(|s| {
            let flag = &flag;
            let worker = s.spawn(move || work(&|| flag.load(Ordering::SeqCst)));
            let mut pending = None;
            let mut last = Instant::now();
            while !worker.is_finished() {
                std::thread::sleep(Duration::from_millis(5));
                if pending.is_none() && last.elapsed() >= PROGRESS_EVERY {
                    last = Instant::now();
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        pending = Some(e);
                        flag.store(true, Ordering::SeqCst);
                    }
                }
            }
            let out = worker
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
            (out, pending)
        })
    })
}

/// [`watched`], the interrupt as the error.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> T + Send,
) -> PyResult<T> {
    match watched(py, work) {
        (_, Some(e)) => Err(e),
        (out, None) => Ok(out),
    }
}

/// _fit(file, overrides, check_gradient, jobs) -> str: `gelcrawl fit FILE --json`'s document
/// (docs/fit.md): estimates with standard errors, correlations, residuals, condition,
/// warnings, iterations and simulator runs; with check_gradient the forward-against-central
/// comparison at the estimate.
#[pyfunction]
#[pyo3(signature = (file, overrides=None, check_gradient=false, jobs=None))]
fn _fit(
    py: Python<'_>,
    file: PathBuf,
    overrides: Option<Bound<'_, PyAny>>,
    check_gradient: bool,
    jobs: Option<usize>,
) -> PyResult<String> {
    // the library's calibration takes `--set` texts: typed values cross as their exact texts
    let overrides = match &overrides {
        Some(o) => set_texts(py, o)?,
        None => Vec::new(),
    };
    let cal =
        gelcrawl::fit::Calibration::from_file(&file, &overrides).map_err(|e| py_error(py, &e))?;
    let r = interruptible(py, |stop| {
        gelcrawl::parallel::with_jobs(jobs, || {
            gelcrawl::fit::fit_report(&cal, check_gradient, stop)
        })
    })?
    .map_err(|e| py_error(py, &e))?
    .map_err(|e| py_error(py, &e))?;
    to_json(&r)
}

/// _optimize(scenario, vary, goal, steady, grid, xtol, max_local, jobs) -> str: `gelcrawl optimize
/// --json`'s document (docs/fit.md, "Optimisation"): the design within the `vary` bounds
/// ("KEY=MIN:MAX") that maximises the steady step or speed, the run at it, the fall-off
/// around it and every evaluation.
#[pyfunction]
#[pyo3(signature = (scenario, vary, goal="step", steady="lsq", grid=5, xtol=0.005, max_local=40, jobs=None))]
#[allow(clippy::too_many_arguments)]
fn _optimize(
    py: Python<'_>,
    scenario: &PyScenario,
    vary: Bound<'_, PyAny>,
    goal: &str,
    steady: &str,
    grid: usize,
    xtol: f64,
    max_local: usize,
    jobs: Option<usize>,
) -> PyResult<String> {
    use gelcrawl::optimize::{Goal, OptimizeOptions, Steady};
    // the library parses `--vary` texts: numbers as its shortest texts
    let vary = vary_texts(&vary)?;
    let goal = Goal::parse(goal).ok_or_else(|| {
        value_error(format!(
            "goal = {goal:?} is not a goal: expected \"step\" or \"speed\""
        ))
    })?;
    let steady = Steady::parse(steady).ok_or_else(|| {
        value_error(format!(
            "steady = {steady:?} is not a steady state: expected \"lsq\", \"settled\" or \"periodic\""
        ))
    })?;
    // with typed values the base is the resolved scenario (the library's resolved TOML reads
    // back as exactly it; optimize sets each design on it as typed values)
    let (text, overrides) = if scenario.values.is_empty() {
        (scenario.text.clone(), scenario.overrides.clone())
    } else {
        (scenario::to_resolved_toml(&scenario.scenario), Vec::new())
    };
    let base = scenario::ScenarioSource {
        path: scenario.path.clone(),
        text,
    };
    let variables = gelcrawl::optimize::parse_variables(&base, &overrides, &vary)
        .map_err(|e| py_error(py, &e))?;
    let r = interruptible(py, |stop| {
        let opts = OptimizeOptions {
            base,
            overrides,
            variables,
            goal,
            steady,
            grid,
            xtol,
            max_local,
            stop,
        };
        gelcrawl::parallel::with_jobs(jobs, || gelcrawl::optimize::optimize(&opts))
    })?
    .map_err(|e| py_error(py, &e))?
    .map_err(|e| py_error(py, &e))?;
    to_json(&r)
}

/// _validate(file, overrides, jobs) -> str: `gelcrawl validate --json`'s document
/// (docs/validation.md): the paper's claims, each with the model's values per schedule mode and
/// a verdict by its rule.
#[pyfunction]
#[pyo3(signature = (file=None, overrides=None, jobs=None))]
fn _validate(
    py: Python<'_>,
    file: Option<PathBuf>,
    overrides: Option<Bound<'_, PyAny>>,
    jobs: Option<usize>,
) -> PyResult<String> {
    // the report loads its scenario from `--set` texts: typed values cross as their exact texts
    let overrides = match &overrides {
        Some(o) => set_texts(py, o)?,
        None => Vec::new(),
    };
    let options = gelcrawl::validate::ValidateOptions {
        file,
        overrides,
        jobs,
    };
    let r = interruptible(py, |stop| gelcrawl::validate::run_until(&options, stop))?
        .map_err(|e| py_error(py, &e))?;
    to_json(&r)
}

/// The gelcrawl library's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// The class of [`unknown_key`]'s exception.
const UNKNOWN_KEY_ERROR: &std::ffi::CStr = c"
class UnknownKeyError(KeyError, ValueError):
    '''A scenario key the schema does not know (Scenario.get, Scenario.with_values, a dict of
    overrides): both a KeyError and a ValueError. The message is the library's, with its
    \"did you mean\" and the valid keys.'''
    __module__ = 'gelcrawl'

    def __str__(self):
        return str(self.args[0]) if self.args else ''
";

#[pymodule]
fn _gelcrawl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    // both a KeyError (a key the scenario does not have) and a ValueError (bad input, as every
    // other refusal of the library: docs/layout.md "Errors")
    let globals = PyDict::new(m.py());
    m.py().run(UNKNOWN_KEY_ERROR, Some(&globals), None)?;
    m.add("UnknownKeyError", globals.get_item("UnknownKeyError")?)?;
    m.add("SolverError", m.py().get_type::<SolverError>())?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(_read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(_compare, m)?)?;
    m.add_function(wrap_pyfunction!(_periodic, m)?)?;
    m.add_function(wrap_pyfunction!(_error_estimate, m)?)?;
    m.add_function(wrap_pyfunction!(_fit, m)?)?;
    m.add_function(wrap_pyfunction!(_optimize, m)?)?;
    m.add_function(wrap_pyfunction!(_validate, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    Ok(())
}
