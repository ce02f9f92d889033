//! Ranges of an axis: `from`, `to` and `step` (linear; integers stay
//! integers) or `count` (both ends included, linear or log spacing). Values
//! other than the ends are rounded to 12 significant digits (linear: no
//! `0.30000000000000004`) or to the fewest digits from 6 on that keep them
//! distinct (log), so run names stay readable; the ends are exact.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::SweepError;

/// Largest number of values a range may produce.
pub const MAX_RANGE_VALUES: usize = 100_000;

/// Spacing of a range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Equal differences.
    #[default]
    Linear,
    /// Equal ratios.
    Log,
}

/// A number of a range field: (value, whether it was written as an integer).
fn number(
    v: &Option<toml::Value>,
    i: usize,
    f: &str,
    path: &Path,
) -> Result<Option<(f64, bool)>, SweepError> {
    match v {
        None => Ok(None),
        Some(toml::Value::Integer(n)) => Ok(Some((*n as f64, true))),
        Some(toml::Value::Float(x)) if x.is_finite() => Ok(Some((*x, false))),
        Some(other) => Err(SweepError::invalid(
            path,
            format!("axis[{i}].{f}"),
            other,
            "a finite number",
        )),
    }
}

pub(crate) fn range(
    from: &Option<toml::Value>,
    to: &Option<toml::Value>,
    step: &Option<toml::Value>,
    count: Option<i64>,
    spacing: Spacing,
    i: usize,
    path: &Path,
) -> Result<Vec<toml::Value>, SweepError> {
    let field = |f: &str| format!("axis[{i}].{f}");
    let missing = |f: &str| {
        SweepError::invalid(
            path,
            field(f),
            "missing",
            "a number: a range needs `from`, `to` and `step` or `count`",
        )
    };
    let (a, a_int) = number(from, i, "from", path)?.ok_or_else(|| missing("from"))?;
    let (b, b_int) = number(to, i, "to", path)?.ok_or_else(|| missing("to"))?;
    let step = number(step, i, "step", path)?;
    match (step, count) {
        (Some(_), Some(_)) => Err(SweepError::invalid(
            path,
            format!("axis[{i}]"),
            "both `step` and `count`",
            "one of them",
        )),
        (None, None) => Err(SweepError::invalid(
            path,
            format!("axis[{i}]"),
            "a range without `step` or `count`",
            "`step = ..` (linear) or `count = ..`",
        )),
        (Some(_), None) if spacing == Spacing::Log => Err(SweepError::invalid(
            path,
            field("step"),
            "a step with spacing = \"log\"",
            "`count` for a log range (values per range, both ends included)",
        )),
        (Some((s, s_int)), None) => {
            if s == 0.0 || (b - a) * s < 0.0 {
                return Err(SweepError::invalid(
                    path,
                    field("step"),
                    s,
                    format!("a non-zero step with the sign of to - from = {}", b - a),
                ));
            }
            let n = ((b - a) / s + 1e-9).floor() + 1.0;
            if n > MAX_RANGE_VALUES as f64 {
                return Err(SweepError::invalid(
                    path,
                    field("step"),
                    s,
                    format!("a step giving at most {MAX_RANGE_VALUES} values (this one gives {n})"),
                ));
            }
            let n = n as usize;
            if a_int && b_int && s_int {
                let (a, s) = (a as i64, s as i64);
                return Ok((0..n as i64)
                    .map(|k| toml::Value::Integer(a + k * s))
                    .collect());
            }
            Ok((0..n)
                .map(|k| {
                    toml::Value::Float(if k == 0 {
                        a
                    } else {
                        round_sig(a + k as f64 * s, 12)
                    })
                })
                .collect())
        }
        (None, Some(c)) => {
            if c < 2 || c as usize > MAX_RANGE_VALUES {
                return Err(SweepError::invalid(
                    path,
                    field("count"),
                    c,
                    format!(
                        "2 to {MAX_RANGE_VALUES} (a range includes both ends; for one value use values = [..])"
                    ),
                ));
            }
            let c = c as usize;
            let last = (c - 1) as f64;
            let raw: Vec<f64> = match spacing {
                Spacing::Linear => (0..c).map(|k| a + (b - a) * k as f64 / last).collect(),
                Spacing::Log => {
                    for (f, v) in [("from", a), ("to", b)] {
                        if v <= 0.0 {
                            return Err(SweepError::invalid(
                                path,
                                field(f),
                                v,
                                "a value > 0 for spacing = \"log\"",
                            ));
                        }
                    }
                    (0..c).map(|k| a * (b / a).powf(k as f64 / last)).collect()
                }
            };
            let digits = match spacing {
                Spacing::Linear => 12,
                Spacing::Log => (6..=15).find(|&d| distinct(&raw, d)).unwrap_or(17),
            };
            Ok(raw
                .iter()
                .enumerate()
                .map(|(k, &x)| {
                    toml::Value::Float(match k {
                        0 => a,
                        k if k == c - 1 => b,
                        _ => round_sig(x, digits),
                    })
                })
                .collect())
        }
    }
}

/// `x` rounded to `digits` significant digits.
fn round_sig(x: f64, digits: usize) -> f64 {
    format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x)
}

fn distinct(xs: &[f64], digits: usize) -> bool {
    xs.windows(2)
        .all(|w| round_sig(w[0], digits) != round_sig(w[1], digits))
}
