//! A threshold `COLUMN=VALUE` (`--threshold`), and the one error of this
//! crate: a command-line value that cannot be used, naming the option and
//! the value.

use std::fmt;
use std::str::FromStr;

/// An option's value that cannot be used (bad input: exit code 2).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadInput {
    /// The option and its value, as given (`--threshold max_force=200`).
    pub option: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.option, self.message)
    }
}

impl std::error::Error for BadInput {}

/// A threshold on a column: exceeded where the value is above it.
#[derive(Clone, Debug, PartialEq)]
pub struct Threshold {
    /// The column (an output, a line quantity, or both).
    pub column: String,
    /// Exceeded by values above it (in the column's unit).
    pub value: f64,
}

impl Threshold {
    /// `--threshold COLUMN=VALUE`, for messages.
    pub fn option(&self) -> String {
        format!("--threshold {}={}", self.column, self.value)
    }

    /// Whether it applies to output `name`: the column itself, or the line's
    /// extreme of it (`line.COLUMN`).
    pub fn applies_to(&self, name: &str) -> bool {
        name == self.column || name.strip_prefix("line.") == Some(self.column.as_str())
    }
}

impl FromStr for Threshold {
    type Err = BadInput;

    fn from_str(s: &str) -> Result<Self, BadInput> {
        let bad = |message: String| BadInput {
            option: format!("--threshold {s}"),
            message,
        };
        let Some((column, value)) = s.split_once('=') else {
            return Err(bad(
                "expected COLUMN=VALUE, e.g. max_contact_force_kn=200".into()
            ));
        };
        let column = column.trim();
        if column.is_empty() {
            return Err(bad("no column before `=`".into()));
        }
        let value = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(format!("`{}` is not a finite number", value.trim())))?;
        Ok(Self {
            column: column.into(),
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_parse_and_bad_ones_name_the_option() {
        let t: Threshold = " max_contact_force_kn = 200.5".parse().unwrap();
        assert_eq!(
            (t.column.as_str(), t.value),
            ("max_contact_force_kn", 200.5)
        );
        assert!(t.applies_to("max_contact_force_kn") && t.applies_to("line.max_contact_force_kn"));
        assert!(!t.applies_to("wheel.w1.max_contact_force_kn"));
        for bad in ["max_contact_force_kn", "=3", "a=x", "a=inf", "a="] {
            let e = bad.parse::<Threshold>().unwrap_err();
            assert_eq!(e.option, format!("--threshold {bad}"), "{e}");
        }
    }
}
