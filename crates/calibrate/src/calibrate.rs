//! One calibration: the scenario and the measurement, the unknowns
//! resolved, the bounded Levenberg-Marquardt fit of the forward model, and
//! the uncertainty at the solution.

use railvti_core::Scenario;
use railvti_core::scenario::{ScenarioError, validate, validate_track};

use crate::error::CalibrationError;
use crate::forward::{Forward, ForwardError};
use crate::jacobian::Column;
use crate::levenberg_marquardt::{JacobianFailed, Problem, fit};
use crate::measured::{Measurement, Quantity};
use crate::result::{Calibration, FittedParameter, Series};
use crate::smoothness;
use crate::uncertainty::uncertainty;
use crate::unknowns::{FieldRequest, FitKey, Parameter, apply, resolve};

/// The default distance of a relative-deflection sensor ahead of the
/// leading wheel (m): MRail's 1.22 m (4 ft).
pub const DEFAULT_SENSOR_OFFSET_M: f64 = 1.22;

/// The default iteration limit.
pub const DEFAULT_MAX_ITERATIONS: usize = 30;

/// Most iterations a request may ask for.
pub const MAX_ITERATIONS: usize = 1000;

/// Most Jacobian entries (data times unknowns, 8 bytes each: 400 MB): a
/// bound on what a request can make the fit allocate.
pub const MAX_JACOBIAN_ENTRIES: usize = 50_000_000;

/// How far a section's support moves the data ahead of the leading wheel
/// beyond the sensor, and behind the last wheel (m): a deflection bowl's
/// reach on soft track (3 decay lengths at 5 MPa is 4.6 m) with room for the
/// vehicle's own motion.
pub const REACH_M: f64 = 10.0;

/// What to fit to what.
#[derive(Clone, Debug)]
pub struct CalibrationRequest {
    /// The measurement.
    pub measured: Measurement,
    /// `--fit` keys.
    pub fits: Vec<FitKey>,
    /// `--fit-field`, if any.
    pub field: Option<FieldRequest>,
    /// A relative-deflection sensor's distance ahead of the leading wheel (m).
    pub sensor_offset_m: f64,
    /// A receptance's chainage (default: the track's middle).
    pub at_m: Option<f64>,
    /// Most iterations.
    pub max_iterations: usize,
}

impl CalibrationRequest {
    /// A request with the defaults: no unknown yet, MRail's sensor offset.
    pub fn new(measured: Measurement) -> Self {
        Self {
            measured,
            fits: Vec::new(),
            field: None,
            sensor_offset_m: DEFAULT_SENSOR_OFFSET_M,
            at_m: None,
            max_iterations: DEFAULT_MAX_ITERATIONS,
        }
    }
}

fn parse(table: &toml::Table, source: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse_table_with_overrides(table.clone(), source, &[])
}

/// Where a fit is, after each step it takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Iterations (Jacobians) so far.
    pub iteration: usize,
    /// Forward runs so far.
    pub runs: usize,
    /// RMS of the data residuals now, in the quantity's residual unit.
    pub rms_residual: f64,
}

/// Fits `request`'s unknowns of the scenario `table` (as written, `--set`
/// applied; `source` names it) to its measurement.
pub fn calibrate(
    table: &toml::Table,
    source: &str,
    request: &CalibrationRequest,
) -> Result<Calibration, CalibrationError> {
    calibrate_with_progress(table, source, request, &mut |_| {})
}

/// [`calibrate`], telling `progress` after each step the fit takes.
pub fn calibrate_with_progress(
    table: &toml::Table,
    source: &str,
    request: &CalibrationRequest,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Calibration, CalibrationError> {
    let m = &request.measured;
    let quantity = m.quantity;
    let scenario = parse(table, source).map_err(CalibrationError::Scenario)?;
    match quantity {
        Quantity::Receptance => validate_track(&scenario),
        _ => validate(&scenario),
    }
    .map_err(CalibrationError::Scenario)?;
    if quantity == Quantity::RelativeDeflection
        && !(request.sensor_offset_m.is_finite() && request.sensor_offset_m > 0.0)
    {
        return Err(CalibrationError::unknown(
            "--sensor-offset-m",
            &request.sensor_offset_m.to_string(),
            "a distance > 0 m ahead of the leading wheel",
        ));
    }
    if quantity == Quantity::Receptance && request.field.is_some() {
        return Err(CalibrationError::unknown(
            "--fit-field",
            &request
                .field
                .as_ref()
                .map_or(String::new(), |f| f.key.clone()),
            "a point receptance sees the track around one point: fit a field to deflections along the line",
        ));
    }
    let speed = scenario.vehicle.speed_kmh / 3.6;
    let start = scenario.vehicle.start_m;
    // the data's chainages (a time is the leading wheel's chainage then)
    let chainage = |a: f64| match quantity {
        Quantity::AxleBoxAcceleration => start + speed * a,
        _ => a,
    };
    let ahead = match quantity {
        Quantity::RelativeDeflection => request.sensor_offset_m,
        _ => 0.0,
    };
    let data_m = (
        m.abscissa.first().map_or(0.0, |a| chainage(*a)),
        m.abscissa.last().map_or(0.0, |a| chainage(*a)) + ahead,
    );
    let mut table = table.clone();
    let parameters = resolve(
        &mut table,
        &scenario,
        &request.fits,
        request.field.as_ref(),
        data_m,
    )?;
    let forward = Forward {
        measurement: m.clone(),
        sensor_offset_m: request.sensor_offset_m,
        at_m: request.at_m,
    };
    let data = forward.data();
    if data.len() <= parameters.len() {
        return Err(CalibrationError::Mismatch(format!(
            "{}: {} data for {} unknowns: a fit needs more data than unknowns",
            m.path,
            data.len(),
            parameters.len()
        )));
    }
    if data.len().saturating_mul(parameters.len()) > MAX_JACOBIAN_ENTRIES {
        return Err(CalibrationError::Mismatch(format!(
            "{}: {} data for {} unknowns is more than the {MAX_JACOBIAN_ENTRIES} Jacobian entries a fit holds: sample the measurement more coarsely or fit a shorter stretch",
            m.path,
            data.len(),
            parameters.len()
        )));
    }
    if !(1..=MAX_ITERATIONS).contains(&request.max_iterations) {
        return Err(CalibrationError::unknown(
            "--max-iterations",
            &request.max_iterations.to_string(),
            format!("1 to {MAX_ITERATIONS}"),
        ));
    }
    // each section's reach in the data rows
    let vehicle_length_m = railvti_core::Model::build(&scenario)
        .map(|model| {
            model
                .vehicle
                .wheels
                .iter()
                .map(|w| w.offset_m)
                .fold(0.0, f64::max)
        })
        .unwrap_or(0.0);
    let columns: Vec<Column> = parameters
        .iter()
        .map(|p| Column {
            rows: p.section_m.map(|(a, b)| {
                let lo = a - ahead - REACH_M;
                let hi = b + vehicle_length_m + REACH_M;
                let first = m.abscissa.partition_point(|x| chainage(*x) < lo);
                let last = m.abscissa.partition_point(|x| chainage(*x) <= hi);
                first..last.max(first)
            }),
        })
        .collect();
    // the residuals at a batch of points, their runs stepped together
    let eval = |points: &[Vec<f64>]| -> Vec<Result<Vec<f64>, ForwardError>> {
        let scenarios = points
            .iter()
            .map(|values| {
                let t = apply(&table, &parameters, values).map_err(|e| {
                    ForwardError::Invalid(ScenarioError::invalid(
                        "--fit",
                        e,
                        "a key the scenario can take",
                    ))
                })?;
                parse(&t, source).map_err(ForwardError::Invalid)
            })
            .collect();
        forward
            .predict_many(scenarios)
            .into_iter()
            .map(|model| Ok(forward.residuals(&model?, &data)))
            .collect()
    };
    let scale: Vec<f64> = parameters.iter().map(scale_of).collect();
    let z0: Vec<f64> = parameters
        .iter()
        .zip(&scale)
        .map(|(p, s)| p.initial / s)
        .collect();
    let field: Vec<usize> = (0..parameters.len())
        .filter(|&j| parameters[j].section_m.is_some())
        .collect();
    let problem = Problem {
        lower_z: parameters
            .iter()
            .zip(&scale)
            .map(|(p, s)| p.lower / s)
            .collect(),
        upper_z: parameters
            .iter()
            .zip(&scale)
            .map(|(p, s)| p.upper / s)
            .collect(),
        scale: scale.clone(),
        columns,
        field: (field.len() > 1).then_some(field.clone()),
        eval: &eval,
        max_iterations: request.max_iterations.max(1),
    };
    let start = vec![parameters.iter().map(|p| p.initial).collect::<Vec<_>>()];
    let r_start = eval(&start)
        .pop()
        .expect("one result for one point")
        .map_err(start_error)?;
    let n_data = r_start.len().max(1) as f64;
    let mut report = |iteration: usize, runs: usize, rss: f64| {
        progress(&Progress {
            iteration,
            runs: runs + 1,
            rms_residual: (rss / n_data).sqrt(),
        })
    };
    let solution =
        fit(&problem, z0, r_start.clone(), &mut report).map_err(|JacobianFailed(e)| {
            CalibrationError::Run(format!("a finite-difference run failed: {}", describe(e)))
        })?;
    let z = &solution.z;
    let jtj = solution.jac.transpose() * &solution.jac;
    let mut a = jtj.clone();
    if let Some(f) = &problem.field {
        let (_, l) = smoothness::rows(z, &scale, f);
        a += l.transpose() * &l * solution.alpha;
    }
    let n = solution.r.len();
    let rss: f64 = solution.r.iter().map(|r| r * r).sum();
    let u = uncertainty(&jtj, &a, rss, n);
    let fitted: Vec<FittedParameter> = parameters
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let value = z[j] * scale[j];
            let std_error = u.std_error[j].map(|s| s * scale[j]);
            let ci95 = std_error.map(|s| (value - u.t975 * s, value + u.t975 * s));
            FittedParameter {
                key: p.key.clone(),
                initial: p.initial,
                value,
                std_error,
                ci95,
                identified: std_error.is_some_and(|s| u.t975 * s < value.abs()),
                at_bound: value <= p.lower || value >= p.upper,
                lower: p.lower,
                upper: p.upper,
                section_m: p.section_m,
            }
        })
        .collect();
    let values: Vec<f64> = fitted.iter().map(|p| p.value).collect();
    let calibrated = apply(&table, &parameters, &values).map_err(CalibrationError::Mismatch)?;
    let series = series(&forward, &data, &r_start, &solution.r);
    Ok(Calibration {
        measured_file: m.path.clone(),
        quantity,
        parameters: fitted,
        correlation: u.correlation,
        rms_residual: (rss / n as f64).sqrt(),
        residual_unit: quantity.residual_unit(),
        residual_std: u.sigma,
        dof: u.dof,
        data: m.len(),
        iterations: solution.iterations,
        runs: solution.runs + 1,
        converged: solution.converged,
        stop: solution.stop,
        smoothness_weight: problem.field.is_some().then_some(solution.alpha),
        series,
        calibrated,
    })
}

/// A parameter's scale: its starting magnitude, else its bounds' width, else 1.
fn scale_of(p: &Parameter) -> f64 {
    if p.initial != 0.0 {
        p.initial.abs()
    } else if (p.upper - p.lower).is_finite() {
        p.upper - p.lower
    } else {
        1.0
    }
}

fn describe(e: ForwardError) -> String {
    match e {
        ForwardError::Invalid(e) => e.to_string(),
        ForwardError::Mismatch(m) | ForwardError::Failed(m) => m,
    }
}

fn start_error(e: ForwardError) -> CalibrationError {
    match e {
        ForwardError::Invalid(e) => CalibrationError::Scenario(e),
        ForwardError::Mismatch(m) => CalibrationError::Mismatch(m),
        ForwardError::Failed(m) => CalibrationError::Run(m),
    }
}

/// The measured and modelled data in the file's units.
fn series(forward: &Forward, data: &[f64], r_start: &[f64], r_end: &[f64]) -> Series {
    let m = &forward.measurement;
    let n = m.len();
    let back = |d: &[f64], r: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let v = d[i] + r[i];
                if m.quantity == Quantity::Receptance {
                    v.exp()
                } else {
                    v
                }
            })
            .collect()
    };
    Series {
        abscissa_name: m.quantity.abscissa_column().to_string(),
        value_name: m.quantity.value_column().to_string(),
        abscissa: m.abscissa.clone(),
        measured: m.value.clone(),
        initial: back(data, r_start),
        fitted: back(data, r_end),
    }
}
