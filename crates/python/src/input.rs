//! The scenario as Python gives it: `None` (the built-in paper baseline), a
//! path, a TOML string or a dict in the scenario file's shape, and overrides
//! as a dict of the dotted keys of `--set`. Everything is resolved as the
//! command line resolves it (the same overrides, `apply_overrides`, the same
//! parse and validation, [`Scenario::parse_table_with_overrides`]), so an
//! invalid input gets the command line's message. [`table`] stops before
//! the parse (the table `railvti.calibrate` fits), [`resolve`] goes on.

use std::path::PathBuf;

use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use railvti_core::Scenario;
use railvti_core::scenario::{ScenarioError, apply_overrides, validate};
use railvti_core::{MAX_TOML_FILE_BYTES, read_text};
use railvti_log::{OutputSettings, ScenarioSource};

/// A scenario, read and validated, with where it came from (for the log).
pub struct ScenarioInput {
    /// The resolved scenario.
    pub scenario: Scenario,
    /// The text, source and overrides as the log records them.
    pub source: ScenarioSource,
}

/// The scenario given as it came from Python, before it is parsed.
enum Given {
    Baseline,
    Path(PathBuf),
    Toml(String),
    Table(toml::Table),
}

/// Whether a string is TOML text rather than a path: a path has no line
/// break and no `=`, and does not start with a table header.
fn looks_like_toml(s: &str) -> bool {
    s.contains('\n') || s.contains('=') || s.trim_start().starts_with('[')
}

fn given(scenario: Option<&Bound<'_, PyAny>>) -> PyResult<Given> {
    let Some(obj) = scenario.filter(|o| !o.is_none()) else {
        return Ok(Given::Baseline);
    };
    if let Ok(d) = obj.cast::<PyDict>() {
        return match py_to_toml(d.as_any(), "scenario")? {
            toml::Value::Table(t) => Ok(Given::Table(t)),
            _ => unreachable!("a dict converts to a table"),
        };
    }
    if obj.is_instance_of::<PyString>() {
        let s: String = obj.extract()?;
        return Ok(if looks_like_toml(&s) {
            Given::Toml(s)
        } else {
            Given::Path(PathBuf::from(s))
        });
    }
    if obj.hasattr("__fspath__")? {
        return Ok(Given::Path(obj.extract::<PathBuf>()?));
    }
    Err(PyTypeError::new_err(format!(
        "scenario: expected None, a path, a TOML string or a dict, got {}",
        obj.get_type().name()?
    )))
}

/// A Python value as a TOML value; `what` names it in an error.
pub fn py_to_toml(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    py_to_toml_at(obj, what, 0)
}

/// Deepest nesting of lists and dicts in a value given from Python: a
/// scenario nests a few levels; a list that contains itself would recurse
/// without end.
pub const MAX_PY_DEPTH: usize = 64;

fn py_to_toml_at(obj: &Bound<'_, PyAny>, what: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > MAX_PY_DEPTH {
        return Err(PyValueError::new_err(format!(
            "{what}: nested more than {MAX_PY_DEPTH} lists or dicts deep (a list or dict that contains itself?)"
        )));
    }
    if obj.is_none() {
        return Err(PyValueError::new_err(format!(
            "{what}: None has no TOML value; leave the key out for its default"
        )));
    }
    // bool before int: a bool is an int in Python
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            PyValueError::new_err(format!(
                "{what}: {obj} is out of the range of a 64-bit integer"
            ))
        });
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{what}: keys must be strings, got {}",
                    k.repr().map(|r| r.to_string()).unwrap_or_default()
                ))
            })?;
            let value = py_to_toml_at(&v, &format!("{what}.{key}"), depth + 1)?;
            t.insert(key, value);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(py_to_toml_at(&item?, &format!("{what}.{i}"), depth + 1)?);
        }
        return Ok(toml::Value::Array(items));
    }
    // NumPy scalars and other numbers
    if let Ok(f) = obj.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: a {} has no TOML value (expected bool, int, float, str, list or dict)",
        obj.get_type().name()?
    )))
}

/// `overrides` as `(dotted key, value)` pairs, in the dict's order.
fn overrides(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, toml::Value)>> {
    let mut out = Vec::new();
    if let Some(d) = overrides {
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(
                    "overrides: keys must be dotted strings such as \"track.support.modulus_mpa\"",
                )
            })?;
            let value = py_to_toml(&v, &format!("overrides[{key:?}]"))?;
            out.push((key, value));
        }
    }
    Ok(out)
}

/// The message of an invalid scenario, as `railvti` prints it.
fn invalid(e: ScenarioError) -> PyErr {
    PyValueError::new_err(format!("invalid scenario: {e}").trim_end().to_string())
}

/// The scenario table as given, the overrides applied, before it is parsed
/// (what `railvti calibrate` fits: its table, `--set` applied).
pub struct ScenarioTable {
    /// The table, the overrides applied.
    pub table: toml::Table,
    /// The text, source and overrides as the log records them.
    pub source: ScenarioSource,
}

/// Reads the scenario and applies the overrides, as the command line does
/// (the same keys, the same messages), without parsing or validating it.
pub fn table(
    scenario: Option<&Bound<'_, PyAny>>,
    overrides_dict: Option<&Bound<'_, PyDict>>,
) -> PyResult<ScenarioTable> {
    let overrides = overrides(overrides_dict)?;
    let (mut table, text, source) = match given(scenario)? {
        Given::Baseline => (
            toml::Table::new(),
            String::new(),
            "<built-in paper baseline>".to_string(),
        ),
        Given::Path(p) => {
            let text = read_text(&p, MAX_TOML_FILE_BYTES).map_err(|e| {
                PyOSError::new_err(format!("cannot read scenario {}: {e}", p.display()))
            })?;
            let source = p.display().to_string();
            (parse(&text, &source)?, text, source)
        }
        Given::Toml(text) => {
            let source = "<TOML string>".to_string();
            (parse(&text, &source)?, text, source)
        }
        Given::Table(t) => {
            let text = toml::to_string(&t).map_err(|e| {
                PyValueError::new_err(format!("scenario: the dict is not a TOML table: {e}"))
            })?;
            (t, text, "<dict>".to_string())
        }
    };
    apply_overrides(&mut table, &overrides).map_err(invalid)?;
    let overrides = overrides.iter().map(|(k, v)| format!("{k}={v}")).collect();
    Ok(ScenarioTable {
        table,
        source: ScenarioSource {
            text,
            source,
            overrides,
        },
    })
}

/// Reads, overrides and validates the scenario, as the command line does.
pub fn resolve(
    scenario: Option<&Bound<'_, PyAny>>,
    overrides_dict: Option<&Bound<'_, PyDict>>,
) -> PyResult<ScenarioInput> {
    let ScenarioTable { table, source } = table(scenario, overrides_dict)?;
    let mut scenario = Scenario::parse_table_with_overrides(table, &source.source, &[])
        .and_then(|s| validate(&s).map(|()| s))
        .map_err(invalid)?;
    OutputSettings::resolve(&mut scenario, &source.source).map_err(invalid)?;
    Ok(ScenarioInput { scenario, source })
}

fn parse(text: &str, source: &str) -> PyResult<toml::Table> {
    text.parse().map_err(|e: toml::de::Error| {
        invalid(ScenarioError::Parse {
            source_name: source.into(),
            message: e.to_string(),
        })
    })
}
