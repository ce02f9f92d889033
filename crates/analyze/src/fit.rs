//! Fits across runs: `Y = a*X^b` (the paper's Tables 2-4), `Y = a + b*X` or
//! `Y = a*exp(b*X)`, by ordinary least squares in the space where the model
//! is linear (log-log for a power law, semi-log for an exponential), per
//! group of runs. polars joins the runs and peaks tables and splits the
//! groups; the regression is plain Rust.
//!
//! R^2 and the standard error of `b` are those of the linear regression in
//! that space. A group that cannot be fitted (fewer than 2 usable points,
//! non-positive values for a power law, a single X value) gets a row that
//! says why instead of numbers.

use std::fmt;
use std::str::FromStr;

use polars::prelude::*;

use super::error::{AnalyzeError, polars_err};
use super::runs::FILE_COLUMN;
use super::table::{Cell, FinishFrame, TableBuilder, cell_from_any};

/// The form of a fit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FitModel {
    /// `Y = a*X^b`, fitted as `ln Y = ln a + b ln X`.
    #[default]
    Power,
    /// `Y = a + b*X`.
    Linear,
    /// `Y = a*exp(b*X)`, fitted as `ln Y = ln a + b X`.
    Exp,
}

impl fmt::Display for FitModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FitModel {
    /// Every form.
    pub const ALL: [FitModel; 3] = [FitModel::Power, FitModel::Linear, FitModel::Exp];

    /// Its name (`power`, `linear`, `exp`): what `--model` takes.
    pub fn name(self) -> &'static str {
        match self {
            FitModel::Power => "power",
            FitModel::Linear => "linear",
            FitModel::Exp => "exp",
        }
    }

    /// The formula, for tables and legends.
    pub fn formula(self) -> &'static str {
        match self {
            FitModel::Power => "Y = a*X^b",
            FitModel::Linear => "Y = a + b*X",
            FitModel::Exp => "Y = a*exp(b*X)",
        }
    }

    /// The fitted curve at `x`.
    pub fn eval(self, a: f64, b: f64, x: f64) -> f64 {
        match self {
            FitModel::Power => a * x.powf(b),
            FitModel::Linear => a + b * x,
            FitModel::Exp => a * (b * x).exp(),
        }
    }

    /// Whether a point can enter this model's regression (logs need positive values).
    fn admits(self, x: f64, y: f64) -> bool {
        match self {
            FitModel::Power => x > 0.0 && y > 0.0,
            FitModel::Linear => true,
            FitModel::Exp => y > 0.0,
        }
    }
}

/// One `--fit Y:X`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FitSpec {
    /// The fitted quantity (a peaks or runs column).
    pub y: String,
    /// The explanatory quantity (usually a scenario key).
    pub x: String,
}

impl FromStr for FitSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.split_once(':') {
            Some((y, x)) if !y.trim().is_empty() && !x.trim().is_empty() => Ok(FitSpec {
                y: y.trim().into(),
                x: x.trim().into(),
            }),
            _ => Err(format!("expected Y:X (two column names), got `{s}`")),
        }
    }
}

impl fmt::Display for FitSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.y, self.x)
    }
}

/// The result of one regression.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Coefficient `a` (the intercept for a linear fit).
    pub a: f64,
    /// Coefficient `b` (exponent, slope or rate).
    pub b: f64,
    /// Coefficient of determination in the fitted space.
    pub r2: f64,
    /// Points used.
    pub n: usize,
    /// Standard error of `b` (none for 2 points).
    pub se_b: Option<f64>,
    /// Smallest X used.
    pub x_min: f64,
    /// Largest X used.
    pub x_max: f64,
}

/// Why a group has no fit.
#[derive(Clone, Debug, PartialEq)]
pub enum Unfit {
    /// Fewer than two points with both values.
    TooFewPoints {
        /// Points with both values.
        usable: usize,
    },
    /// Values a log cannot take.
    NonPositive {
        /// How many points.
        count: usize,
        /// Of how many usable ones.
        of: usize,
    },
    /// All X equal: no slope.
    NoSpread {
        /// The single X value.
        x: f64,
    },
}

impl fmt::Display for Unfit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unfit::TooFewPoints { usable } => write!(f, "fewer than 2 usable points ({usable})"),
            Unfit::NonPositive { count, of } => {
                write!(
                    f,
                    "non-positive values: {count} of {of} points have X or Y <= 0, which the log of this model cannot take"
                )
            }
            Unfit::NoSpread { x } => write!(f, "every point has X = {x}: no slope to fit"),
        }
    }
}

/// Least squares of `model` through the points (non-finite points are not
/// usable and are skipped; values a log cannot take make the group unfit).
pub fn least_squares(model: FitModel, points: &[(f64, f64)]) -> Result<Fit, Unfit> {
    let usable: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let bad = usable.iter().filter(|(x, y)| !model.admits(*x, *y)).count();
    if bad > 0 {
        return Err(Unfit::NonPositive {
            count: bad,
            of: usable.len(),
        });
    }
    let n = usable.len();
    if n < 2 {
        return Err(Unfit::TooFewPoints { usable: n });
    }
    let (u, v): (Vec<f64>, Vec<f64>) = usable
        .iter()
        .map(|&(x, y)| match model {
            FitModel::Power => (x.ln(), y.ln()),
            FitModel::Linear => (x, y),
            FitModel::Exp => (x, y.ln()),
        })
        .unzip();
    let nf = n as f64;
    let (mu, mv) = (u.iter().sum::<f64>() / nf, v.iter().sum::<f64>() / nf);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (ui, vi) in u.iter().zip(&v) {
        sxx += (ui - mu) * (ui - mu);
        sxy += (ui - mu) * (vi - mv);
        syy += (vi - mv) * (vi - mv);
    }
    let x_min = usable.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let x_max = usable.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    if sxx <= f64::EPSILON * f64::EPSILON * mu.abs().max(1.0).powi(2) * nf {
        return Err(Unfit::NoSpread { x: x_min });
    }
    let b = sxy / sxx;
    let c = mv - b * mu;
    let sse: f64 = u
        .iter()
        .zip(&v)
        .map(|(ui, vi)| (vi - c - b * ui).powi(2))
        .sum();
    let r2 = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
    let se_b = (n > 2).then(|| (sse / (nf - 2.0) / sxx).sqrt());
    let a = match model {
        FitModel::Linear => c,
        FitModel::Power | FitModel::Exp => c.exp(),
    };
    Ok(Fit {
        a,
        b,
        r2,
        n,
        se_b,
        x_min,
        x_max,
    })
}

/// The fit of one group of runs.
#[derive(Clone, Debug)]
pub struct GroupFit {
    /// The `--by` columns and their values in this group.
    pub key: Vec<(String, Cell)>,
    /// `col=value, ...` (or `all`).
    pub label: String,
    /// The group's (X, Y) points with both values present.
    pub points: Vec<(f64, f64)>,
    /// Rows in the group (with or without values).
    pub rows: usize,
    /// The fit, or why there is none.
    pub outcome: Result<Fit, Unfit>,
}

/// All groups of one `--fit`.
#[derive(Clone, Debug)]
pub struct FitResult {
    /// What was fitted.
    pub spec: FitSpec,
    /// The model.
    pub model: FitModel,
    /// One per group, in order of first appearance.
    pub groups: Vec<GroupFit>,
}

/// Joins the runs and peaks tables on the file (polars left join: every run
/// keeps its row, a peak column it lacks is null).
pub fn join_runs_peaks(runs: &DataFrame, peaks: &DataFrame) -> Result<DataFrame, AnalyzeError> {
    if peaks.width() == 0 {
        return Ok(runs.clone());
    }
    runs.left_join(peaks, [FILE_COLUMN], [FILE_COLUMN])
        .map_err(polars_err("joining runs and peaks"))
}

fn check_column(table: &DataFrame, option: &str, name: &str) -> Result<(), AnalyzeError> {
    if table.column(name).is_ok() {
        return Ok(());
    }
    let names: Vec<String> = table
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let last = name.rsplit('.').next().unwrap_or(name);
    let close: Vec<&String> = names
        .iter()
        .filter(|n| n.contains(last) || name.contains(n.as_str()))
        .take(6)
        .collect();
    let hint = if close.is_empty() {
        String::new()
    } else {
        format!(
            "; did you mean {}?",
            close
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    Err(AnalyzeError::UnknownColumn {
        option: option.into(),
        name: name.into(),
        table: "runs + peaks".into(),
        hint,
    })
}

fn numbers(df: &DataFrame, option: &str, name: &str) -> Result<Vec<f64>, AnalyzeError> {
    let c = df
        .column(name)
        .map_err(polars_err(format!("reading `{name}`")))?;
    if !(c.dtype().is_primitive_numeric() || c.dtype() == &DataType::Null) {
        return Err(AnalyzeError::Usage {
            option: option.into(),
            message: format!("column `{name}` holds {}, not numbers", c.dtype()),
        });
    }
    let s = c
        .as_materialized_series()
        .cast(&DataType::Float64)
        .map_err(polars_err(format!("reading `{name}`")))?;
    Ok(s.f64()
        .map_err(polars_err(format!("reading `{name}`")))?
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

/// Fits `spec` per group of `by` columns of `table` (the joined runs and peaks).
pub fn fit_groups(
    table: &DataFrame,
    spec: &FitSpec,
    by: &[String],
    model: FitModel,
) -> Result<FitResult, AnalyzeError> {
    check_column(table, "--fit", &spec.y)?;
    check_column(table, "--fit", &spec.x)?;
    for b in by {
        check_column(table, "--by", b)?;
    }
    let parts = if by.is_empty() || table.height() == 0 {
        vec![table.clone()]
    } else {
        table
            .partition_by_stable(by.iter().map(String::as_str), true)
            .map_err(polars_err("grouping runs by --by"))?
    };
    let mut groups = Vec::with_capacity(parts.len());
    for part in parts {
        let xs = numbers(&part, "--fit", &spec.x)?;
        let ys = numbers(&part, "--fit", &spec.y)?;
        let points: Vec<(f64, f64)> = xs
            .into_iter()
            .zip(ys)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let mut key = Vec::new();
        for b in by {
            let v = part
                .column(b)
                .map_err(polars_err("reading a --by column"))?
                .get(0)
                .map_err(polars_err("reading a --by column"))?;
            key.push((b.clone(), cell_from_any(&v)));
        }
        let label = if key.is_empty() {
            "all".to_string()
        } else {
            key.iter()
                .map(|(k, v)| format!("{k}={}", v.to_text().unwrap_or_else(|| "null".into())))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let outcome = least_squares(model, &points);
        groups.push(GroupFit {
            key,
            label,
            points,
            rows: part.height(),
            outcome,
        });
    }
    Ok(FitResult {
        spec: spec.clone(),
        model,
        groups,
    })
}

/// The `fits` table: one row per fit and group.
pub fn fits_table(results: &[FitResult]) -> Result<DataFrame, AnalyzeError> {
    let mut t = TableBuilder::new();
    for r in results {
        for g in &r.groups {
            t.set("y", Cell::Str(r.spec.y.as_str().into()));
            t.set("x", Cell::Str(r.spec.x.as_str().into()));
            t.set("model", Cell::Str(r.model.to_string().into()));
            t.set("group", Cell::Str(g.label.as_str().into()));
            for (k, v) in &g.key {
                t.set(k, v.clone());
            }
            t.set("rows", Cell::Int(g.rows as i64));
            let f = g.outcome.as_ref().ok();
            let num = |v: Option<f64>| v.map_or(Cell::Null, Cell::Float);
            t.set("n", Cell::Int(f.map_or(g.points.len(), |f| f.n) as i64));
            t.set("a", num(f.map(|f| f.a)));
            t.set("b", num(f.map(|f| f.b)));
            t.set("r2", num(f.map(|f| f.r2)));
            t.set("se_b", num(f.and_then(|f| f.se_b)));
            t.set("x_min", num(f.map(|f| f.x_min)));
            t.set("x_max", num(f.map(|f| f.x_max)));
            t.set(
                "status",
                Cell::Str(match &g.outcome {
                    Ok(_) => "ok".into(),
                    Err(u) => u.to_string().into(),
                }),
            );
            t.end_row();
        }
    }
    t.finish_frame("fits")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_linear_and_exp_laws_are_recovered() {
        let pts: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, 2.0 - 0.5 * i as f64)).collect();
        let f = least_squares(FitModel::Linear, &pts).unwrap();
        assert!(
            (f.a - 2.0).abs() < 1e-12 && (f.b + 0.5).abs() < 1e-12 && (f.r2 - 1.0).abs() < 1e-12
        );
        let pts: Vec<(f64, f64)> = (0..6)
            .map(|i| (i as f64, 3.0 * (0.2 * i as f64).exp()))
            .collect();
        let f = least_squares(FitModel::Exp, &pts).unwrap();
        assert!((f.a - 3.0).abs() < 1e-12 && (f.b - 0.2).abs() < 1e-12);
    }

    #[test]
    fn unfit_groups_say_why() {
        assert_eq!(
            least_squares(FitModel::Power, &[(1.0, 2.0)]),
            Err(Unfit::TooFewPoints { usable: 1 })
        );
        assert_eq!(
            least_squares(FitModel::Power, &[(1.0, 2.0), (0.0, 1.0), (2.0, -1.0)]),
            Err(Unfit::NonPositive { count: 2, of: 3 })
        );
        assert_eq!(
            least_squares(FitModel::Linear, &[(1.0, 2.0), (1.0, 3.0)]),
            Err(Unfit::NoSpread { x: 1.0 })
        );
        assert!(least_squares(FitModel::Linear, &[(0.0, -2.0), (1.0, -3.0)]).is_ok());
    }

    #[test]
    fn fit_spec_parses() {
        let s: FitSpec = "max_rail_deflection_mm:track.support.modulus_mpa"
            .parse()
            .unwrap();
        assert_eq!(s.y, "max_rail_deflection_mm");
        assert_eq!(s.x, "track.support.modulus_mpa");
        assert!("nocolon".parse::<FitSpec>().is_err());
        assert!(":x".parse::<FitSpec>().is_err());
    }

    #[test]
    fn groups_by_an_all_null_column() {
        let mut t = TableBuilder::new();
        for (x, y) in [(1.0, 2.0), (2.0, 4.0), (4.0, 8.0)] {
            t.push_row([
                ("x", Cell::Float(x)),
                ("y", Cell::Float(y)),
                ("g", Cell::Null),
            ]);
        }
        let df = t.finish_frame("test").unwrap();
        let spec: FitSpec = "y:x".parse().unwrap();
        let r = fit_groups(&df, &spec, &["g".into()], FitModel::Power).unwrap();
        assert_eq!(r.groups.len(), 1);
        assert_eq!(r.groups[0].label, "g=null");
        let f = r.groups[0].outcome.clone().unwrap();
        assert!((f.a - 2.0).abs() < 1e-12 && (f.b - 1.0).abs() < 1e-12);
    }
}
