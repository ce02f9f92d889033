//! A calibration's result: each unknown with its standard error, 95 %
//! interval and whether the data identify it, their correlations, the
//! residual and the work done, the measured and modelled data for a plot,
//! and the calibrated scenario.

use serde_json::{Value, json};

use crate::measured::Quantity;

/// One fitted unknown.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedParameter {
    /// The dotted scenario key.
    pub key: String,
    /// The starting value.
    pub initial: f64,
    /// The fitted value.
    pub value: f64,
    /// Its standard error; `None` where the data do not see it.
    pub std_error: Option<f64>,
    /// The 95 % interval `value -/+ t std_error`.
    pub ci95: Option<(f64, f64)>,
    /// Whether the data identify it: it has a standard error and its 95 %
    /// interval's half-width is below its magnitude.
    pub identified: bool,
    /// Whether the value sits on a bound.
    pub at_bound: bool,
    /// Bounds (infinite where none).
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// A field section's stretch `[from_m, to_m]`.
    pub section_m: Option<(f64, f64)>,
}

/// The measured and modelled data, in the measurement's units (a
/// receptance's magnitude in m/N).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The abscissa's column name (`chainage_m`, `frequency_hz`, `t_s`).
    pub abscissa_name: String,
    /// The value's column name.
    pub value_name: String,
    /// Abscissae.
    pub abscissa: Vec<f64>,
    /// Measured values.
    pub measured: Vec<f64>,
    /// The model at the starting values.
    pub initial: Vec<f64>,
    /// The model at the fitted values.
    pub fitted: Vec<f64>,
}

/// A calibration's result.
#[derive(Clone, Debug)]
pub struct Calibration {
    /// The measurement file.
    pub measured_file: String,
    /// What it holds.
    pub quantity: Quantity,
    /// The unknowns, the `--fit` keys first, then a field's sections in
    /// chainage order.
    pub parameters: Vec<FittedParameter>,
    /// Correlations between the unknowns (`None` where either has no
    /// standard error).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// RMS of the data residuals (model - measured), in `residual_unit`.
    pub rms_residual: f64,
    /// The residuals' unit.
    pub residual_unit: &'static str,
    /// The residual standard deviation over the degrees of freedom.
    pub residual_std: f64,
    /// Degrees of freedom (data minus the effective number of unknowns).
    pub dof: f64,
    /// Data rows fitted.
    pub data: usize,
    /// Iterations (Jacobians).
    pub iterations: usize,
    /// Forward runs made.
    pub runs: usize,
    /// Whether a convergence tolerance was met.
    pub converged: bool,
    /// Why the fit stopped.
    pub stop: String,
    /// A field's smoothness weight (chosen by GCV), if a field was fitted.
    pub smoothness_weight: Option<f64>,
    /// The measured and modelled data.
    pub series: Series,
    /// The calibrated scenario (the input with the fitted values).
    pub calibrated: toml::Table,
}

fn finite(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

impl Calibration {
    /// The fitted field's sections, in chainage order.
    pub fn field(&self) -> impl Iterator<Item = &FittedParameter> {
        self.parameters.iter().filter(|p| p.section_m.is_some())
    }

    /// Whether every unknown is identified.
    pub fn all_identified(&self) -> bool {
        self.parameters.iter().all(|p| p.identified)
    }

    /// The calibrated scenario as TOML text.
    pub fn calibrated_toml(&self) -> String {
        toml::to_string(&self.calibrated)
            .unwrap_or_else(|e| format!("# cannot serialise the calibrated scenario: {e}\n"))
    }

    /// The result as JSON: `parameters.KEY.{value, std_error, ci95, ...}`,
    /// `correlation`, `rms_residual`, `iterations`, `runs`, ... (the
    /// command's `--json` and the Python package's dict).
    pub fn to_json(&self) -> Value {
        let mut parameters = serde_json::Map::new();
        for p in &self.parameters {
            let mut o = json!({
                "value": p.value,
                "initial": p.initial,
                "std_error": p.std_error,
                "ci95": p.ci95.map(|(a, b)| vec![a, b]),
                "identified": p.identified,
                "at_bound": p.at_bound,
                "lower": finite(p.lower),
                "upper": finite(p.upper),
            });
            if let Some((a, b)) = p.section_m {
                o["from_m"] = json!(a);
                o["to_m"] = json!(b);
            }
            parameters.insert(p.key.clone(), o);
        }
        json!({
            "measured": {
                "file": self.measured_file,
                "quantity": self.quantity,
                "rows": self.data,
            },
            "parameters": parameters,
            "keys": self.parameters.iter().map(|p| p.key.clone()).collect::<Vec<_>>(),
            "correlation": self.correlation,
            "rms_residual": self.rms_residual,
            "residual_unit": self.residual_unit,
            "residual_std": self.residual_std,
            "dof": self.dof,
            "iterations": self.iterations,
            "runs": self.runs,
            "converged": self.converged,
            "stop": self.stop,
            "smoothness_weight": self.smoothness_weight,
            "unidentified": self.parameters.iter().filter(|p| !p.identified).map(|p| p.key.clone()).collect::<Vec<_>>(),
        })
    }

    /// The fitted field as CSV
    /// (`from_m,to_m,modulus_mpa,std_error_mpa,ci95_low_mpa,ci95_high_mpa,identified`,
    /// a missing standard error an empty cell).
    pub fn field_csv(&self) -> String {
        let mut out = String::from(
            "from_m,to_m,modulus_mpa,std_error_mpa,ci95_low_mpa,ci95_high_mpa,identified\n",
        );
        let cell = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
        for p in self.field() {
            let (a, b) = p.section_m.unwrap_or_default();
            out.push_str(&format!(
                "{a},{b},{},{},{},{},{}\n",
                p.value,
                cell(p.std_error),
                cell(p.ci95.map(|c| c.0)),
                cell(p.ci95.map(|c| c.1)),
                p.identified
            ));
        }
        out
    }

    /// The measured and modelled data as CSV (`ABSCISSA,measured,initial,fitted`).
    pub fn series_csv(&self) -> String {
        let s = &self.series;
        let mut out = format!(
            "{},measured_{v},initial_{v},fitted_{v}\n",
            s.abscissa_name,
            v = s.value_name
        );
        for i in 0..s.abscissa.len() {
            out.push_str(&format!(
                "{},{},{},{}\n",
                s.abscissa[i], s.measured[i], s.initial[i], s.fitted[i]
            ));
        }
        out
    }
}
