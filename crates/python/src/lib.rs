//! `railvti._railvti`, the native half of the Python package `railvti`
//! (`python/railvti`): runs scenarios and reads logs in Rust, with the GIL
//! released, and hands the results over as NumPy arrays. The pure-Python
//! half (`python/railvti/__init__.py`) shapes them for the user.
//!
//! Nothing panics across the boundary: the Rust work runs inside
//! [`std::panic::catch_unwind`], and a panic becomes a `RuntimeError`.

pub mod calibrate;
pub mod convert;
pub mod input;
pub mod run;
pub mod stats;

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use railvti_core::Model;
use railvti_log::channels::{CHANNELS, scene};
use railvti_log::tables::{self, ChannelFilter, ReadError};

use run::RunFailure;

/// The message of a panic's payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

/// Runs `work` without the GIL; a panic in it becomes a `RuntimeError`.
fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .map_err(|p| {
            PyRuntimeError::new_err(format!(
                "railvti: internal error (please report it): {}",
                panic_message(&*p)
            ))
        })
}

/// The channels to keep: `topics`, or by default every channel but the 3D
/// scene; one flag per entry of [`CHANNELS`].
fn wanted(topics: Option<Vec<String>>) -> PyResult<Vec<bool>> {
    let Some(topics) = topics else {
        return Ok(CHANNELS.iter().map(|c| c.topic != scene::TOPIC).collect());
    };
    let mut wanted = vec![false; CHANNELS.len()];
    for t in &topics {
        let Some(i) = CHANNELS.iter().position(|c| c.topic == t) else {
            let known: Vec<&str> = CHANNELS.iter().map(|c| c.topic).collect();
            return Err(PyValueError::new_err(format!(
                "channels: no channel `{t}`; the channels are {}",
                known.join(", ")
            )));
        };
        wanted[i] = true;
    }
    Ok(wanted)
}

/// Runs a scenario (see `railvti.simulate`); returns a dict with
/// `summary_json` (`railvti simulate --json`'s text), `channels` (see
/// [`convert::channels`]) and `log` (the path written, or None).
#[pyfunction]
#[pyo3(signature = (scenario=None, *, overrides=None, log=None, force=false, channels=None))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
    log: Option<PathBuf>,
    force: bool,
    channels: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let input = input::resolve(scenario, overrides)?;
    let wanted = wanted(channels)?;
    let result = detached(py, move || {
        let model = Model::build(&input.scenario)
            .map_err(|e| RunFailure::BadInput(format!("invalid scenario: {e}")))?;
        let result = run::run(
            &model,
            &input.source,
            wanted,
            log.as_deref().map(|p| (p, force)),
        )?;
        let summary = serde_json::to_string(&result.summary)
            .map_err(|e| RunFailure::Failed(e.to_string()))?;
        Ok::<_, RunFailure>((summary, result))
    })?;
    let (summary, result) = result.map_err(|e| match e {
        RunFailure::BadInput(m) => PyValueError::new_err(m),
        RunFailure::Failed(m) => PyRuntimeError::new_err(m),
    })?;
    let out = PyDict::new(py);
    out.set_item("summary_json", summary)?;
    out.set_item("channels", convert::channels(py, result.channels)?)?;
    out.set_item("log", result.log)?;
    Ok(out)
}

/// Runs several scenarios, those of one mesh stepped together (see
/// `railvti.simulate` with a list); returns a list of what [`simulate`]
/// returns for each (without logs). A scenario that is not valid raises
/// `ValueError` naming its index before anything runs.
#[pyfunction]
#[pyo3(signature = (scenarios, *, overrides=None, channels=None))]
fn simulate_many<'py>(
    py: Python<'py>,
    scenarios: Vec<Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
    channels: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyList>> {
    if scenarios.len() > MAX_BATCH_SCENARIOS {
        return Err(PyValueError::new_err(format!(
            "{} scenarios in one call: at most {MAX_BATCH_SCENARIOS} (run more in several calls or with `railvti sweep`)",
            scenarios.len()
        )));
    }
    let mut inputs = Vec::with_capacity(scenarios.len());
    for (i, s) in scenarios.iter().enumerate() {
        let s = (!s.is_none()).then_some(s);
        let input = input::resolve(s, overrides).map_err(|e| {
            if e.is_instance_of::<PyValueError>(py) {
                PyValueError::new_err(format!("scenario {i} of the list: {e}"))
            } else {
                e
            }
        })?;
        inputs.push(input);
    }
    let wanted = wanted(channels)?;
    let results = detached(py, move || {
        let mut models = Vec::with_capacity(inputs.len());
        for (i, input) in inputs.into_iter().enumerate() {
            let model = Model::build(&input.scenario).map_err(|e| {
                RunFailure::BadInput(format!("scenario {i} of the list: invalid scenario: {e}"))
            })?;
            models.push((model, input.source));
        }
        run::run_many(&models, wanted)
            .into_iter()
            .map(|r| {
                let r = r?;
                let summary = serde_json::to_string(&r.summary)
                    .map_err(|e| RunFailure::Failed(e.to_string()))?;
                Ok((summary, r))
            })
            .collect::<Result<Vec<_>, RunFailure>>()
    })?;
    let results = results.map_err(|e| match e {
        RunFailure::BadInput(m) => PyValueError::new_err(m),
        RunFailure::Failed(m) => PyRuntimeError::new_err(m),
    })?;
    let out = PyList::empty(py);
    for (summary, result) in results {
        let d = PyDict::new(py);
        d.set_item("summary_json", summary)?;
        d.set_item("channels", convert::channels(py, result.channels)?)?;
        d.set_item("log", result.log)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The most scenarios one `simulate` call with a list takes (each holds its
/// channels' tables in memory until the call returns).
const MAX_BATCH_SCENARIOS: usize = 10_000;

/// The resolved scenario as JSON text (see `railvti.scenario`): the keys
/// `scenario show` prints (through TOML, which leaves unset options out).
#[pyfunction]
#[pyo3(signature = (scenario=None, *, overrides=None))]
fn scenario<'py>(
    scenario: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let input = input::resolve(scenario, overrides)?;
    scenario_json(&input.scenario).map_err(PyValueError::new_err)
}

/// `s` as JSON, with the keys and values of its TOML (`scenario show`).
fn scenario_json(s: &railvti_core::Scenario) -> Result<String, String> {
    let value = toml::Value::try_from(s).map_err(|e| e.to_string())?;
    serde_json::to_string(&value).map_err(|e| e.to_string())
}

/// Reads a log (see `railvti.read_log`): a dict with `channels`,
/// `metadata` (record name -> key -> text), `skipped`, `messages`, `bytes`,
/// `damage` (None, or `(truncated, reason, recovered_messages)`),
/// `summary_json` and `scenario_json` (None where the log has none).
#[pyfunction]
fn read_log<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let read = detached(py, || {
        let log = tables::read_log(&path, &ChannelFilter::All)?;
        let summary = log
            .metadata
            .get(railvti_log::metadata::SUMMARY)
            .and_then(|m| railvti_log::read::run_summary(m).ok())
            .and_then(|(s, _)| serde_json::to_string(&s).ok());
        let scenario = railvti_log::read_scenario(&path)
            .ok()
            .and_then(|s| scenario_json(&s).ok());
        Ok::<_, ReadError>((log, summary, scenario))
    })?;
    let (log, summary, scenario) = read.map_err(|e| match e {
        ReadError::Io(e) if e.source.kind() == std::io::ErrorKind::NotFound => {
            pyo3::exceptions::PyFileNotFoundError::new_err(e.to_string())
        }
        ReadError::Io(e) => PyOSError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    })?;
    let out = PyDict::new(py);
    out.set_item("path", log.path)?;
    out.set_item("bytes", log.bytes)?;
    out.set_item("messages", log.messages)?;
    out.set_item("metadata", log.metadata)?;
    out.set_item("skipped", log.skipped)?;
    out.set_item(
        "damage",
        log.damage
            .map(|d| (d.truncated, d.reason, d.recovered_messages)),
    )?;
    out.set_item("summary_json", summary)?;
    out.set_item("scenario_json", scenario)?;
    out.set_item("channels", convert::channels(py, log.channels)?)?;
    Ok(out)
}

/// Every channel of a log: `(topic, schema name, what it holds)`.
#[pyfunction]
fn channel_list<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    PyList::new(
        py,
        CHANNELS.iter().map(|c| (c.topic, c.schema_name, c.what)),
    )
}

/// Panics in Rust with `message`, for the test that a panic reaches Python
/// as a `RuntimeError` (not part of the package's interface).
#[pyfunction]
fn _panic(py: Python<'_>, message: String) -> PyResult<()> {
    detached(py, move || -> () { panic!("{message}") })
}

/// The native module.
#[pymodule]
mod _railvti {
    #[pymodule_export]
    use super::calibrate::calibrate;
    #[pymodule_export]
    use super::stats::stats;
    #[pymodule_export]
    use super::{_panic, channel_list, read_log, scenario, simulate, simulate_many};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }

    use pyo3::prelude::*;
}
