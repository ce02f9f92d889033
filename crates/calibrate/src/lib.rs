//! # railvti-calibrate
//!
//! The track model that explains a measurement: `railvti calibrate`. Given
//! a scenario, a measured relative deflection, rail deflection, point
//! receptance or axle-box acceleration ([`Measurement`], its header saying
//! which) and the unknowns (any numeric scenario key with bounds,
//! [`FitKey`], or a modulus field by chainage, [`FieldRequest`]), it fits
//! the unknowns by bounded Levenberg-Marquardt on railvti's own forward
//! model (dynamic runs with the moving window, or the frequency-domain
//! receptance), the Jacobian by parallel finite differences (coloured for a
//! field), and reports each unknown with a standard error, a 95 % interval,
//! whether the data identify it, and the correlations ([`Calibration`]).
//! docs/calibration.md has the method and its checks.
//!
//! ```no_run
//! use railvti_calibrate::{CalibrationRequest, FitKey, Measurement, calibrate};
//! let table: toml::Table = std::fs::read_to_string("track.toml").unwrap().parse().unwrap();
//! let mut request = CalibrationRequest::new(Measurement::read("mrail.csv").unwrap());
//! request.fits.push(FitKey::parse("track.support.modulus_mpa=5..500").unwrap());
//! let result = calibrate(&table, "track.toml", &request).unwrap();
//! println!("{}", result.to_json());
//! ```

mod calibrate;
mod error;
mod forward;
mod jacobian;
mod levenberg_marquardt;
mod measured;
mod result;
mod smoothness;
mod synthetic;
mod uncertainty;
mod unknowns;

pub use calibrate::{
    CalibrationRequest, DEFAULT_MAX_ITERATIONS, DEFAULT_SENSOR_OFFSET_M, MAX_ITERATIONS,
    MAX_JACOBIAN_ENTRIES, Progress, REACH_M, calibrate, calibrate_with_progress,
};
pub use error::CalibrationError;
pub use measured::{Measurement, Quantity};
pub use result::{Calibration, FittedParameter, Series};
pub use synthetic::{Synthetic, modulus_profile, synthesize};
pub use unknowns::{FIELD_KEYS, FieldRequest, FitKey, MAX_UNKNOWNS};
