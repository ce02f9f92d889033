//! The measurement file (`--measured FILE.csv`): its header says what it
//! holds ([`Quantity`]); the line-data reader's rules (comma, semicolon or
//! whitespace separated, `#` comments, finite numbers, the first column
//! strictly increasing) and its errors, naming the file, line and column.

use railvti_core::model::support::line_table;
use railvti_core::scenario::ScenarioError;
use serde::Serialize;

use crate::error::CalibrationError;

/// The option naming the file, for errors.
const FIELD: &str = "--measured";

/// What a measurement file holds, said by its header.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// `chainage_m,relative_deflection_mm`: the rail's deflection under the
    /// leading wheel minus its deflection `sensor_offset_m` ahead of it (mm,
    /// positive when the rail under the wheel is lower), as a moving vehicle
    /// measures the rail surface against the wheels' contact plane; the
    /// chainage is the leading wheel's.
    RelativeDeflection,
    /// `chainage_m,rail_deflection_mm`: the rail's deflection under the
    /// leading wheel (mm, down positive).
    RailDeflection,
    /// `frequency_hz,receptance_m_per_n[,phase_deg]`: a point receptance
    /// of the track at `--at` (magnitude m/N, phase degrees).
    Receptance,
    /// `t_s,axle_box_acceleration_m_s2`: the leading wheelset's vertical
    /// acceleration (m/s², down positive) against the run's time.
    AxleBoxAcceleration,
}

impl Quantity {
    /// The header's columns of each quantity: abscissa, value, optional.
    const HEADERS: [(Quantity, &'static [&'static str]); 4] = [
        (
            Quantity::RelativeDeflection,
            &["chainage_m", "relative_deflection_mm"],
        ),
        (
            Quantity::RailDeflection,
            &["chainage_m", "rail_deflection_mm"],
        ),
        (
            Quantity::Receptance,
            &["frequency_hz", "receptance_m_per_n", "phase_deg"],
        ),
        (
            Quantity::AxleBoxAcceleration,
            &["t_s", "axle_box_acceleration_m_s2"],
        ),
    ];

    /// The header's columns.
    pub fn columns(self) -> &'static [&'static str] {
        Self::HEADERS
            .iter()
            .find(|(q, _)| *q == self)
            .map(|(_, c)| *c)
            .unwrap_or(&[])
    }

    /// The value column's name.
    pub fn value_column(self) -> &'static str {
        self.columns()[1]
    }

    /// The abscissa column's name.
    pub fn abscissa_column(self) -> &'static str {
        self.columns()[0]
    }

    /// The unit the residual is in: the value's (mm, m/s²) or, for a
    /// receptance, natural-log units (`ln |H|` and the phase in radians, the
    /// real and imaginary parts of `ln H`).
    pub fn residual_unit(self) -> &'static str {
        match self {
            Self::RelativeDeflection | Self::RailDeflection => "mm",
            Self::Receptance => "ln(m/N) and rad",
            Self::AxleBoxAcceleration => "m/s^2",
        }
    }

    /// The quantity whose value column is `name` (`relative_deflection_mm`,
    /// `rail_deflection_mm`, `receptance_m_per_n`,
    /// `axle_box_acceleration_m_s2`).
    pub fn from_value_column(name: &str) -> Option<Self> {
        Self::HEADERS
            .iter()
            .find(|(_, c)| c[1] == name)
            .map(|(q, _)| *q)
    }

    /// The value columns, for messages.
    pub fn value_columns() -> Vec<&'static str> {
        Self::HEADERS.iter().map(|(_, c)| c[1]).collect()
    }

    /// Every header accepted, for messages.
    fn accepted() -> String {
        Self::HEADERS
            .iter()
            .map(|(_, c)| {
                let n = if c.len() == 3 { 2 } else { c.len() };
                let mut s = c[..n].join(",");
                if c.len() == 3 {
                    s.push_str(&format!("[,{}]", c[2]));
                }
                format!("`{s}`")
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A measurement: what it is and its rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// The file (for messages).
    pub path: String,
    /// What the file holds.
    pub quantity: Quantity,
    /// Chainages (m), frequencies (Hz) or times (s), increasing.
    pub abscissa: Vec<f64>,
    /// The measured values, in the value column's unit.
    pub value: Vec<f64>,
    /// A receptance's phases (degrees), if the file has them.
    pub phase_deg: Option<Vec<f64>>,
}

impl Measurement {
    /// Reads `path`. The header (its first line that is not a comment)
    /// names the quantity; every error names the file, line and column.
    pub fn read(path: &str) -> Result<Self, CalibrationError> {
        let bad = |value: String, expected: String| {
            CalibrationError::Measured(ScenarioError::invalid(FIELD, value, expected))
        };
        let text = railvti_core::read_text(path.as_ref(), line_table::MAX_LINE_FILE_BYTES)
            .map_err(|e| bad(path.to_string(), format!("a readable UTF-8 CSV file ({e})")))?;
        let header = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))
            .ok_or_else(|| {
                bad(
                    path.to_string(),
                    "a header line and rows (the file is empty)".into(),
                )
            })?;
        let cells = line_table::cells(header);
        let quantity = Quantity::HEADERS
            .iter()
            .find(|(_, cols)| {
                cells.len() >= 2 && cells.len() <= cols.len() && cells[..] == cols[..cells.len()]
            })
            .map(|(q, _)| *q)
            .ok_or_else(|| {
                bad(
                    format!("{path}: header `{header}`"),
                    format!(
                        "a header saying what the file holds: one of {}",
                        Quantity::accepted()
                    ),
                )
            })?;
        let table = line_table::parse(&text, path, FIELD, quantity.columns(), false, 2, 1, false)
            .map_err(CalibrationError::Measured)?;
        let col = |name: &str| {
            table
                .column(name)
                .map(|c| table.rows.iter().map(|r| r[c]).collect::<Vec<f64>>())
        };
        let abscissa = col(quantity.abscissa_column()).unwrap_or_default();
        let value = col(quantity.value_column()).unwrap_or_default();
        if quantity == Quantity::Receptance {
            for (line, (f, m)) in abscissa.iter().zip(&value).enumerate() {
                if *f <= 0.0 || *m <= 0.0 {
                    return Err(bad(
                        format!(
                            "{path}: row {} (frequency_hz {f}, receptance_m_per_n {m:e})",
                            line + 1
                        ),
                        "frequencies > 0 Hz and magnitudes > 0 m/N".into(),
                    ));
                }
            }
        }
        Ok(Self {
            path: path.to_string(),
            quantity,
            abscissa,
            value,
            phase_deg: col("phase_deg"),
        })
    }

    /// The rows.
    pub fn len(&self) -> usize {
        self.value.len()
    }

    /// Whether there is no row.
    pub fn is_empty(&self) -> bool {
        self.value.is_empty()
    }

    /// Writes the measurement as a CSV file of its own header (a synthetic
    /// measurement, a model's prediction).
    pub fn to_csv(&self) -> String {
        let cols = self.quantity.columns();
        let mut out = match &self.phase_deg {
            Some(_) => cols.join(","),
            None => cols[..2].join(","),
        };
        out.push('\n');
        for i in 0..self.len() {
            if self.quantity == Quantity::Receptance {
                out.push_str(&format!("{},{:e}", self.abscissa[i], self.value[i]));
            } else {
                out.push_str(&format!("{},{}", self.abscissa[i], self.value[i]));
            }
            if let Some(p) = &self.phase_deg {
                out.push_str(&format!(",{}", p[i]));
            }
            out.push('\n');
        }
        out
    }
}
