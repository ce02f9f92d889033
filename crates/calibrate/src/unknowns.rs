//! The unknowns: `--fit KEY[=LO..HI]` (any numeric scenario key, with
//! optional bounds) and `--fit-field KEY --section-m L` (a piecewise
//! constant field by chainage, one unknown per section), resolved against
//! the scenario into named parameters with starting values and bounds, and
//! applied to the scenario table for every run.

use railvti_core::Scenario;
use railvti_core::scenario::{apply_override, dotted_value};

use crate::error::CalibrationError;

/// Most unknowns one calibration may have (a field of 25 m sections over 25
/// km): a bound on what a request can make the fit allocate (the normal
/// matrix is unknowns squared).
pub const MAX_UNKNOWNS: usize = 1000;

/// One `--fit KEY[=LO..HI]`.
#[derive(Clone, Debug, PartialEq)]
pub struct FitKey {
    /// The dotted scenario key.
    pub key: String,
    /// Lower bound (`-inf` if none).
    pub lower: f64,
    /// Upper bound (`inf` if none).
    pub upper: f64,
}

impl FitKey {
    /// Parses `KEY`, `KEY=LO..HI`, `KEY=LO..` or `KEY=..HI`.
    pub fn parse(text: &str) -> Result<Self, CalibrationError> {
        let err = |m: String| CalibrationError::unknown("--fit", text, m);
        let (key, bounds) = match text.split_once('=') {
            Some((k, b)) => (k.trim(), Some(b.trim())),
            None => (text.trim(), None),
        };
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(err(
                "expected a dotted scenario key, e.g. `track.support.modulus_mpa=10..200`".into(),
            ));
        }
        let (lower, upper) = match bounds {
            None => (f64::NEG_INFINITY, f64::INFINITY),
            Some(b) => parse_bounds(b).map_err(err)?,
        };
        Ok(Self {
            key: key.to_string(),
            lower,
            upper,
        })
    }
}

/// `LO..HI` (either side may be empty): finite numbers, `LO < HI`.
fn parse_bounds(b: &str) -> Result<(f64, f64), String> {
    let (lo, hi) = b
        .split_once("..")
        .ok_or_else(|| format!("bounds `{b}`: expected LO..HI, e.g. 10..200"))?;
    let num = |s: &str, inf: f64| -> Result<f64, String> {
        let s = s.trim();
        if s.is_empty() {
            return Ok(inf);
        }
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("bound `{s}` is not a finite number")),
        }
    };
    let (lo, hi) = (num(lo, f64::NEG_INFINITY)?, num(hi, f64::INFINITY)?);
    if lo >= hi {
        return Err(format!("bounds {lo}..{hi}: LO must be below HI"));
    }
    Ok((lo, hi))
}

/// `--fit-field KEY --section-m L [bounds]`: a field of unknowns by chainage.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldRequest {
    /// The field's key: `track.support.modulus_mpa`.
    pub key: String,
    /// Section length (m).
    pub section_m: f64,
    /// Bounds of every section's value.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

/// The keys a field can be fitted for.
pub const FIELD_KEYS: [&str; 1] = ["track.support.modulus_mpa"];

impl FieldRequest {
    /// Parses `KEY[=LO..HI]` with the section length.
    pub fn parse(text: &str, section_m: f64) -> Result<Self, CalibrationError> {
        let k = FitKey::parse(text).map_err(|e| match e {
            CalibrationError::Unknown { key, message, .. } => CalibrationError::Unknown {
                option: "--fit-field",
                key,
                message,
            },
            e => e,
        })?;
        if !FIELD_KEYS.contains(&k.key.as_str()) {
            return Err(CalibrationError::unknown(
                "--fit-field",
                &k.key,
                format!(
                    "a field can be fitted for {} (continuous support, sections by chainage)",
                    FIELD_KEYS.join(", ")
                ),
            ));
        }
        if !(section_m.is_finite() && section_m > 0.0) {
            return Err(CalibrationError::unknown(
                "--section-m",
                &section_m.to_string(),
                "a section length > 0 m",
            ));
        }
        // a modulus is positive: without a lower bound the field's is > 0
        let lower = if k.lower.is_finite() { k.lower } else { 0.0 };
        if lower < 0.0 || lower >= k.upper {
            return Err(CalibrationError::unknown(
                "--fit-field",
                text,
                "bounds of a modulus: 0 <= LO < HI",
            ));
        }
        Ok(Self {
            key: k.key,
            section_m,
            lower,
            upper: k.upper,
        })
    }
}

/// A resolved unknown: its key, start, bounds and, for a field's section,
/// the stretch it holds.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Parameter {
    /// The dotted key the value is written to.
    pub key: String,
    /// The starting value (the scenario's).
    pub initial: f64,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// A field section's `[from_m, to_m]`.
    pub section_m: Option<(f64, f64)>,
}

/// The scenario's value at dotted `key` (defaults filled in), a float.
fn numeric_value(resolved: &toml::Table, key: &str) -> Result<f64, String> {
    match dotted_value(resolved, key) {
        None => Err("not a key of the scenario (`railvti scenario show` lists them)".into()),
        Some(toml::Value::Float(f)) => Ok(*f),
        Some(toml::Value::Integer(_)) => {
            Err("a whole number (a count), not a quantity a fit can vary".into())
        }
        Some(other) => Err(format!("not numeric (it is {})", other.type_str())),
    }
}

/// The unknowns of `fits` and `field` on `table` (the scenario as written,
/// with the field's sections appended to `track.support.sections`, which
/// this function does); `data_m` is the measured stretch a field covers.
pub(crate) fn resolve(
    table: &mut toml::Table,
    scenario: &Scenario,
    fits: &[FitKey],
    field: Option<&FieldRequest>,
    data_m: (f64, f64),
) -> Result<Vec<Parameter>, CalibrationError> {
    let resolved = toml::Table::try_from(scenario)
        .map_err(|e| CalibrationError::Mismatch(format!("cannot read the scenario's keys: {e}")))?;
    let mut out = Vec::new();
    for f in fits {
        let initial = numeric_value(&resolved, &f.key)
            .map_err(|m| CalibrationError::unknown("--fit", &f.key, m))?;
        if out.iter().any(|p: &Parameter| p.key == f.key) {
            return Err(CalibrationError::unknown("--fit", &f.key, "given twice"));
        }
        out.push(Parameter {
            key: f.key.clone(),
            initial: initial.clamp(f.lower, f.upper),
            lower: f.lower,
            upper: f.upper,
            section_m: None,
        });
    }
    if let Some(field) = field {
        let s = &scenario.track.support;
        if s.kind != railvti_core::scenario::SupportKind::Continuous {
            return Err(CalibrationError::unknown(
                "--fit-field",
                &field.key,
                "a modulus field needs continuous support (track.support.kind = \"continuous\")",
            ));
        }
        if !s.sections.is_empty() || !s.ramps.is_empty() || s.modulus_csv.is_some() {
            return Err(CalibrationError::unknown(
                "--fit-field",
                &field.key,
                "the field's sections replace the track's: remove track.support.sections, ramps and modulus_csv",
            ));
        }
        let length_m = scenario.track.length_m;
        // the sections tile the measured stretch on a grid from chainage 0
        let first = (data_m.0 / field.section_m).floor().max(0.0);
        let last = (data_m.1 / field.section_m).ceil();
        let count = (last - first).max(1.0);
        if count > MAX_UNKNOWNS as f64 {
            return Err(CalibrationError::unknown(
                "--section-m",
                &field.section_m.to_string(),
                format!(
                    "at most {MAX_UNKNOWNS} sections over the measured stretch ({count} asked)"
                ),
            ));
        }
        let initial = s.modulus_mpa.clamp(field.lower, field.upper);
        let mut sections = Vec::new();
        for j in 0..count as usize {
            let from_m = (first + j as f64) * field.section_m;
            let to_m = (from_m + field.section_m).min(length_m);
            if to_m <= from_m {
                break;
            }
            sections.push((from_m, to_m));
        }
        let list = table
            .entry("track")
            .or_insert_with(|| toml::Value::Table(Default::default()))
            .as_table_mut()
            .and_then(|t| {
                t.entry("support")
                    .or_insert_with(|| toml::Value::Table(Default::default()))
                    .as_table_mut()
            })
            .ok_or_else(|| CalibrationError::Mismatch("track.support is not a table".into()))?;
        let mut array = Vec::new();
        for (j, (from_m, to_m)) in sections.iter().enumerate() {
            let mut t = toml::Table::new();
            t.insert("from_m".into(), toml::Value::Float(*from_m));
            t.insert("to_m".into(), toml::Value::Float(*to_m));
            t.insert("modulus_mpa".into(), toml::Value::Float(initial));
            array.push(toml::Value::Table(t));
            out.push(Parameter {
                key: format!("track.support.sections.{j}.modulus_mpa"),
                initial,
                lower: field.lower,
                upper: field.upper,
                section_m: Some((*from_m, *to_m)),
            });
        }
        list.insert("sections".into(), toml::Value::Array(array));
    }
    if out.is_empty() {
        return Err(CalibrationError::unknown(
            "--fit",
            "",
            "nothing to fit: give --fit KEY[=LO..HI] or --fit-field KEY --section-m L",
        ));
    }
    if out.len() > MAX_UNKNOWNS {
        return Err(CalibrationError::unknown(
            "--fit",
            &format!("{} unknowns", out.len()),
            format!("at most {MAX_UNKNOWNS}"),
        ));
    }
    Ok(out)
}

/// `table` with every parameter set to its value in `values`.
pub(crate) fn apply(
    table: &toml::Table,
    parameters: &[Parameter],
    values: &[f64],
) -> Result<toml::Table, String> {
    let mut t = table.clone();
    for (p, v) in parameters.iter().zip(values) {
        apply_override(&mut t, &p.key, toml::Value::Float(*v))?;
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_parse_and_refuse() {
        let k = FitKey::parse("track.support.modulus_mpa=10..200").unwrap();
        assert_eq!((k.lower, k.upper), (10.0, 200.0));
        let k = FitKey::parse("a.b=..5").unwrap();
        assert_eq!((k.lower, k.upper), (f64::NEG_INFINITY, 5.0));
        assert!(FitKey::parse("a.b=5..5").is_err());
        assert!(FitKey::parse("a.b=9..2").is_err());
        assert!(FitKey::parse("a.b=x..2").is_err());
        assert!(FitKey::parse("a..b").is_err());
        assert!(FitKey::parse("a.b=nan..2").is_err());
    }

    #[test]
    fn keys_must_be_numeric_quantities() {
        let s = Scenario::default();
        let v = toml::Table::try_from(&s).unwrap();
        assert!(numeric_value(&v, "track.support.modulus_mpa").is_ok());
        assert!(
            numeric_value(&v, "track.support.kind")
                .unwrap_err()
                .contains("not numeric")
        );
        assert!(
            numeric_value(&v, "track.support.nothing")
                .unwrap_err()
                .contains("not a key")
        );
        assert!(
            numeric_value(&v, "vehicle.cars")
                .unwrap_err()
                .contains("whole number")
        );
    }
}
