//! A measured receptance to compare with (`railvti receptance --measured`):
//! a CSV file of `frequency_hz, magnitude_m_per_n[, phase_deg]` rows (or
//! railvti's own `receptance.csv`) in
//! increasing frequency (the line-data reader's rules: header optional,
//! comma, semicolon or whitespace separated, `#` comments), and the RMS
//! difference of the two magnitudes on a log axis.

use crate::model::support::line_table;
use crate::scenario::ScenarioError;

/// The columns a file may have: a measurement's (`frequency_hz`,
/// `magnitude_m_per_n`, `phase_deg`), or those of railvti's own
/// `receptance.csv`, whose point receptance is then compared, so that two
/// computed tracks can be overlaid too.
const COLUMNS: [&str; 11] = [
    "frequency_hz",
    "magnitude_m_per_n",
    "phase_deg",
    "point_magnitude_m_per_n",
    "point_phase_deg",
    "point_real_m_per_n",
    "point_imag_m_per_n",
    "transfer_magnitude_m_per_n",
    "transfer_phase_deg",
    "transfer_real_m_per_n",
    "transfer_imag_m_per_n",
];

/// The option that names the file, for errors.
const FIELD: &str = "--measured";

/// A measured receptance.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredReceptance {
    /// Frequencies (Hz), increasing.
    pub frequency_hz: Vec<f64>,
    /// Magnitudes (m/N).
    pub magnitude_m_per_n: Vec<f64>,
    /// Phases (degrees), if the file has them.
    pub phase_deg: Option<Vec<f64>>,
}

impl MeasuredReceptance {
    /// Reads `path`; every error names the file, the column and the value.
    pub fn read(path: &str) -> Result<Self, ScenarioError> {
        let table = line_table::read(path, FIELD, &COLUMNS, true, 2, 1, false)?;
        let col = |name: &str| {
            table
                .column(name)
                .map(|c| table.rows.iter().map(|r| r[c]).collect::<Vec<f64>>())
        };
        let frequency_hz = col("frequency_hz").unwrap_or_default();
        let magnitude_m_per_n = col("magnitude_m_per_n")
            .or_else(|| col("point_magnitude_m_per_n"))
            .ok_or_else(|| {
                ScenarioError::invalid(
                    FIELD,
                    path,
                    "a column magnitude_m_per_n (or railvti's point_magnitude_m_per_n)",
                )
            })?;
        for (f, m) in frequency_hz.iter().zip(&magnitude_m_per_n) {
            if !(f.is_finite() && *f > 0.0) {
                return Err(ScenarioError::invalid(
                    FIELD,
                    format!("{path}: frequency_hz {f}"),
                    "frequencies > 0 Hz",
                ));
            }
            if !(m.is_finite() && *m > 0.0) {
                return Err(ScenarioError::invalid(
                    FIELD,
                    format!("{path}: magnitude_m_per_n {m:e} at {f} Hz"),
                    "magnitudes > 0 m/N (a log axis)",
                ));
            }
        }
        Ok(Self {
            frequency_hz,
            magnitude_m_per_n,
            phase_deg: col("phase_deg").or_else(|| col("point_phase_deg")),
        })
    }
}

/// RMS over the points of `log10(model / measured)` (decades; times 20 it
/// is in dB).
pub fn rms_log10_difference(model_m_per_n: &[f64], measured_m_per_n: &[f64]) -> f64 {
    let n = model_m_per_n.len().min(measured_m_per_n.len());
    if n == 0 {
        return f64::NAN;
    }
    let sum: f64 = model_m_per_n
        .iter()
        .zip(measured_m_per_n)
        .map(|(a, b)| (a / b).log10().powi(2))
        .sum();
    (sum / n as f64).sqrt()
}
