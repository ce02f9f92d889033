//! `railvti.calibrate`: the track model that explains a measurement
//! (`railvti calibrate`), fitted by the calibration crate
//! ([`railvti_calibrate::calibrate`]) on the scenario as the other functions
//! take it ([`crate::input::table`]: the same path, TOML text, dict or
//! baseline, the same overrides), with the GIL released.

use std::path::PathBuf;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict};
use railvti_calibrate::{
    CalibrationError, CalibrationRequest, DEFAULT_MAX_ITERATIONS, DEFAULT_SENSOR_OFFSET_M,
    FieldRequest, FitKey, Measurement,
};

/// A calibration's error as Python's: bad input (the measurement, a key,
/// bounds, the scenario) a `ValueError`, a failed run a `RuntimeError`,
/// with the crate's message.
fn py_error(e: CalibrationError) -> PyErr {
    if e.is_bad_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// Fits the unknowns to the measurement (see `railvti.calibrate`); returns
/// `(result_json, calibrated_toml)`: `Calibration::to_json()` as text (what
/// `railvti calibrate --json` prints) and the calibrated scenario.
#[pyfunction]
#[pyo3(signature = (
    scenario=None,
    *,
    measured,
    fit=Vec::new(),
    fit_field=None,
    section_m=None,
    sensor_offset_m=DEFAULT_SENSOR_OFFSET_M,
    at_m=None,
    max_iterations=DEFAULT_MAX_ITERATIONS,
    overrides=None,
))]
#[allow(clippy::too_many_arguments)] // the keywords of `railvti.calibrate`
pub fn calibrate<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    measured: PathBuf,
    fit: Vec<String>,
    fit_field: Option<String>,
    section_m: Option<f64>,
    sensor_offset_m: f64,
    at_m: Option<f64>,
    max_iterations: usize,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<(String, String)> {
    let input = crate::input::table(scenario, overrides)?;
    let measured = measured
        .to_str()
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "measured: the path {} is not UTF-8",
                measured.display()
            ))
        })?
        .to_string();
    let fits = fit
        .iter()
        .map(|f| FitKey::parse(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(py_error)?;
    let field = match (fit_field, section_m) {
        (Some(f), Some(l)) => Some(FieldRequest::parse(&f, l).map_err(py_error)?),
        (Some(f), None) => {
            return Err(PyValueError::new_err(format!(
                "fit_field {f}: needs section_m, the sections' length (m), as --fit-field needs --section-m"
            )));
        }
        (None, Some(l)) => {
            return Err(PyValueError::new_err(format!(
                "section_m {l}: a section length without fit_field (the field it divides)"
            )));
        }
        (None, None) => None,
    };
    let result = crate::detached(py, move || {
        let mut request = CalibrationRequest::new(Measurement::read(&measured)?);
        request.fits = fits;
        request.field = field;
        request.sensor_offset_m = sensor_offset_m;
        request.at_m = at_m;
        request.max_iterations = max_iterations;
        let c = railvti_calibrate::calibrate(&input.table, &input.source.source, &request)?;
        Ok::<_, CalibrationError>((c.to_json().to_string(), c.calibrated_toml()))
    })?;
    result.map_err(py_error)
}
