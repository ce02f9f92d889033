//! The study file: a base scenario and the axes along which it varies.
//!
//! ```toml
//! name = "modulus-dip"                 # optional; default: the file name
//! scenario = "../paper-baseline.toml"  # a path relative to this file, or an inline table
//!                                      # ([scenario] ...); omitted: the built-in baseline
//! [[axis]]
//! key = "track.support.modulus_mpa"    # a dotted scenario key, as for `--set`
//! from = 10
//! to = 200
//! count = 6
//! spacing = "log"                      # "linear" (default) or "log"
//!
//! [[axis]]
//! key = "irregularity.0.depth_mm"
//! values = [0, 1, 2]
//!
//! [[axis]]
//! key = "track.axial.temperature_change_c"
//! values = [0, -30, 30]
//! zip = "thermal"                      # axes of one zip group vary together
//! [[axis]]
//! name = "case"                        # no key: a label only, in run names and the manifest
//! values = ["neutral", "tension", "compression"]
//! zip = "thermal"
//! ```
//!
//! Every axis has `values` or a range: `from`, `to` and either `step` (linear
//! only; integers stay integers) or `count` (both ends included). Range values
//! other than the ends are rounded to 12 significant digits (linear) or to the
//! fewest digits from 6 on that keep them distinct (log), so names stay readable.
//! An axis is named by `name`, by default the last part of its key.
//!
//! A `[sample]` section makes it a sampling study (`crate::sample`): `n`
//! scenarios drawn from distributions of keys, each with its own seeds, at
//! every grid point of the axes if there are any.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::range::{Spacing, range};
use super::sample::{Sample, SampleFile};
use railvti_core::{MAX_TOML_FILE_BYTES, read_text};

/// A parsed, checked study with every axis expanded to its list of values.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// The study file (named in errors and logs).
    pub path: PathBuf,
    /// Study name (default: the file stem).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The base scenario.
    pub base: BaseScenario,
    /// The axes in file order.
    pub axes: Vec<Axis>,
    /// `[sample]`: a sampling study (at every grid point of the axes, if any).
    pub sample: Option<Sample>,
}

/// The scenario every combination starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseScenario {
    /// The scenario as TOML text (the file, or the inline table written out).
    pub text: String,
    /// Where it came from: the file path, `<inline in study.toml>` or the built-in baseline.
    pub source: String,
    /// The text parsed as a TOML table (written inline into the resolved study).
    pub table: toml::Table,
}

/// One axis: a scenario key (or a label) and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted scenario key; None for a label-only axis.
    pub key: Option<String>,
    /// Short name used in run names and as the manifest column.
    pub name: String,
    /// The values, in order.
    pub values: Vec<toml::Value>,
    /// Zip group: axes of one group vary together.
    pub zip: Option<String>,
}

/// The study file as written.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scenario: Option<toml::Value>,
    #[serde(default, rename = "axis")]
    axes: Vec<AxisFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sample: Option<SampleFile>,
}

/// One `[[axis]]` as written.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    key: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    zip: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    values: Option<Vec<toml::Value>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    from: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    to: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    step: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    count: Option<i64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    spacing: Option<Spacing>,
}

/// Source text of the base scenario when the study gives none.
pub const BUILT_IN_BASE: &str = "<built-in paper baseline>";

impl Study {
    /// Reads and checks the study file at `path`; a scenario path in it is
    /// relative to the study's folder.
    pub fn from_path(path: &Path) -> Result<Self, SweepError> {
        let text = read_text(path, MAX_TOML_FILE_BYTES).map_err(|e| SweepError::ReadStudy {
            path: path.into(),
            source: e.into(),
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml(&text, path, dir)
    }

    /// Parses and checks study text. `path` names it in errors (and gives the
    /// default name); `dir` is the folder a scenario path is relative to.
    pub fn from_toml(text: &str, path: &Path, dir: &Path) -> Result<Self, SweepError> {
        let file: StudyFile = toml::from_str(text).map_err(|e| SweepError::StudyParse {
            path: path.into(),
            message: e.to_string(),
        })?;
        let name = match file.name {
            Some(n) if n.trim().is_empty() => {
                return Err(SweepError::invalid(
                    path,
                    "name",
                    "\"\"",
                    "a non-empty study name",
                ));
            }
            Some(n) => n,
            None => path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "study".into()),
        };
        let base = base_scenario(file.scenario, path, dir)?;
        let mut axes = Vec::with_capacity(file.axes.len());
        for (i, a) in file.axes.into_iter().enumerate() {
            axes.push(axis(a, i, path)?);
        }
        check_axes(&axes, path)?;
        let mut study = Self {
            path: path.into(),
            name,
            description: file.description.unwrap_or_default(),
            base,
            axes,
            sample: None,
        };
        if let Some(sample) = file.sample {
            let grid_runs = study
                .groups()
                .iter()
                .map(|g| study.axes[g[0]].values.len())
                .fold(1usize, usize::saturating_mul);
            study.sample = Some(Sample::from_file(
                sample,
                &study.base,
                &study.axes,
                grid_runs,
                path,
            )?);
        }
        Ok(study)
    }

    /// The zip groups in order of first appearance: indices into `axes`. An
    /// axis without `zip` is a group of its own.
    pub fn groups(&self) -> Vec<Vec<usize>> {
        let mut groups: Vec<(Option<&str>, Vec<usize>)> = Vec::new();
        for (i, a) in self.axes.iter().enumerate() {
            match a.zip.as_deref() {
                Some(z) => match groups.iter_mut().find(|(g, _)| *g == Some(z)) {
                    Some((_, members)) => members.push(i),
                    None => groups.push((Some(z), vec![i])),
                },
                None => groups.push((None, vec![i])),
            }
        }
        groups.into_iter().map(|(_, m)| m).collect()
    }

    /// The resolved study as TOML: the base scenario inline (as given) and every
    /// axis as its explicit list of values. It plans exactly the same runs.
    pub fn to_resolved_toml(&self) -> String {
        let file = StudyFile {
            name: Some(self.name.clone()),
            description: (!self.description.is_empty()).then(|| self.description.clone()),
            scenario: Some(toml::Value::Table(self.base.table.clone())),
            axes: self
                .axes
                .iter()
                .map(|a| AxisFile {
                    key: a.key.clone(),
                    name: Some(a.name.clone()),
                    zip: a.zip.clone(),
                    values: Some(a.values.clone()),
                    ..AxisFile::default()
                })
                .collect(),
            sample: self.sample.as_ref().map(Sample::to_file),
        };
        let body = toml::to_string(&file)
            .unwrap_or_else(|e| format!("# cannot serialise the study: {e}\n"));
        format!(
            "# Resolved study written by railvti {} from {} (base scenario: {}).\n# Every axis is its explicit list of values, every default of [sample] written out; `railvti sweep` on this file plans the same runs.\n\n{body}",
            env!("CARGO_PKG_VERSION"),
            self.path.display(),
            self.base.source
        )
    }
}

fn base_scenario(
    spec: Option<toml::Value>,
    path: &Path,
    dir: &Path,
) -> Result<BaseScenario, SweepError> {
    match spec {
        None => Ok(BaseScenario {
            text: String::new(),
            source: BUILT_IN_BASE.into(),
            table: toml::Table::new(),
        }),
        Some(toml::Value::Table(table)) => Ok(BaseScenario {
            text: toml::to_string(&table).unwrap_or_default(),
            source: format!("<inline in {}>", path.display()),
            table,
        }),
        Some(toml::Value::String(file)) => {
            if file.trim().is_empty() {
                return Err(SweepError::invalid(
                    path,
                    "scenario",
                    "\"\"",
                    "the path of a scenario file or an inline table",
                ));
            }
            let full = dir.join(&file);
            let text =
                read_text(&full, MAX_TOML_FILE_BYTES).map_err(|e| SweepError::ReadScenario {
                    study: path.into(),
                    path: full.clone(),
                    source: e.into(),
                })?;
            let table: toml::Table =
                text.parse()
                    .map_err(|e: toml::de::Error| SweepError::StudyParse {
                        path: full.clone(),
                        message: format!(
                            "the base scenario of {} is not valid TOML: {e}",
                            path.display()
                        ),
                    })?;
            Ok(BaseScenario {
                text,
                source: full.display().to_string(),
                table,
            })
        }
        Some(other) => Err(SweepError::invalid(
            path,
            "scenario",
            other,
            "the path of a scenario file (a string) or an inline table",
        )),
    }
}

/// Characters allowed in axis names and zip group names.
fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')
}

/// Whether `key` is a dotted scenario key: parts of letters, digits, `_`
/// or `-`, joined by `.`.
pub(crate) fn is_dotted_key(key: &str) -> bool {
    !key.is_empty()
        && key.split('.').all(|p| {
            !p.is_empty()
                && p.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        })
}

fn axis(a: AxisFile, i: usize, path: &Path) -> Result<Axis, SweepError> {
    let field = |f: &str| format!("axis[{i}].{f}");
    if let Some(key) = &a.key
        && !is_dotted_key(key)
    {
        return Err(SweepError::invalid(
            path,
            field("key"),
            format!("{key:?}"),
            "a dotted scenario key such as \"track.support.modulus_mpa\" or \"irregularity.0.depth_mm\"",
        ));
    }
    let name = match (&a.name, &a.key) {
        (Some(n), _) => n.clone(),
        (None, Some(key)) => default_name(key),
        (None, None) => {
            return Err(SweepError::invalid(
                path,
                format!("axis[{i}]"),
                "an axis without `key` or `name`",
                "`key` (a scenario key) or, for a label-only axis, `name`",
            ));
        }
    };
    if name.is_empty() || !name.chars().all(is_name_char) {
        return Err(SweepError::invalid(
            path,
            field("name"),
            format!("{name:?}"),
            "a name of letters, digits, `_`, `-` or `.` (it goes into file names)",
        ));
    }
    if let Some(z) = &a.zip
        && (z.is_empty() || !z.chars().all(is_name_char))
    {
        return Err(SweepError::invalid(
            path,
            field("zip"),
            format!("{z:?}"),
            "a group name of letters, digits, `_`, `-` or `.`",
        ));
    }
    let is_range = a.from.is_some()
        || a.to.is_some()
        || a.step.is_some()
        || a.count.is_some()
        || a.spacing.is_some();
    let values = match (a.values, is_range) {
        (Some(_), true) => {
            return Err(SweepError::invalid(
                path,
                format!("axis[{i}]"),
                "both `values` and a range",
                "either `values = [..]` or `from`, `to` and `step` or `count`",
            ));
        }
        (Some(v), false) => {
            if v.is_empty() {
                return Err(SweepError::invalid(
                    path,
                    field("values"),
                    "[]",
                    "at least one value",
                ));
            }
            v
        }
        (None, true) => range(
            &a.from,
            &a.to,
            &a.step,
            a.count,
            a.spacing.unwrap_or_default(),
            i,
            path,
        )?,
        (None, false) => {
            return Err(SweepError::invalid(
                path,
                format!("axis[{i}]"),
                "an axis without values",
                "`values = [..]` or `from`, `to` and `step` or `count`",
            ));
        }
    };
    Ok(Axis {
        key: a.key,
        name,
        values,
        zip: a.zip,
    })
}

/// Default axis name: the last part of the key (with the one before it if the
/// last is an array index).
fn default_name(key: &str) -> String {
    let parts: Vec<&str> = key.split('.').collect();
    match parts.as_slice() {
        [.., a, b] if b.chars().all(|c| c.is_ascii_digit()) => format!("{a}_{b}"),
        [.., b] => (*b).to_string(),
        [] => key.to_string(),
    }
}

fn check_axes(axes: &[Axis], path: &Path) -> Result<(), SweepError> {
    for (i, a) in axes.iter().enumerate() {
        for (j, b) in axes[..i].iter().enumerate() {
            if a.key.is_some() && a.key == b.key {
                return Err(SweepError::invalid(
                    path,
                    format!("axis[{i}].key"),
                    format!("{:?}", a.key.as_deref().unwrap_or_default()),
                    format!("a key not already varied by axis[{j}]"),
                ));
            }
            if a.name.eq_ignore_ascii_case(&b.name) {
                return Err(SweepError::invalid(
                    path,
                    format!("axis[{i}].name"),
                    format!("{:?}", a.name),
                    format!(
                        "a name distinct from axis[{j}]'s (names label runs and manifest columns); set `name` on one of them"
                    ),
                ));
            }
            if let (Some(z), Some(zb)) = (&a.zip, &b.zip)
                && z == zb
                && a.values.len() != b.values.len()
            {
                return Err(SweepError::invalid(
                    path,
                    format!("axis[{i}].values"),
                    format!("{} values", a.values.len()),
                    format!(
                        "{} values like axis[{j}] (`{}`) of zip group `{z}`: zipped axes vary together",
                        b.values.len(),
                        b.name
                    ),
                ));
            }
        }
        if super::manifest::is_reserved_column(&a.name) {
            return Err(SweepError::invalid(
                path,
                format!("axis[{i}].name"),
                format!("{:?}", a.name),
                "a name that is not one of the manifest's own columns; set `name` to another one",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(text: &str) -> Result<Study, SweepError> {
        Study::from_toml(text, Path::new("s.toml"), Path::new("."))
    }

    fn floats(a: &Axis) -> Vec<f64> {
        a.values
            .iter()
            .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap())
            .collect()
    }

    #[test]
    fn ranges_expand() {
        let s = study(
            "[[axis]]\nkey='a.b'\nfrom=0\nto=1\nstep=0.1\n\
             [[axis]]\nkey='a.c'\nfrom=10\nto=200\ncount=5\nspacing='log'\n\
             [[axis]]\nkey='a.d'\nfrom=0\nto=10\nstep=5\n",
        )
        .unwrap();
        let a = floats(&s.axes[0]);
        assert_eq!(a.len(), 11);
        assert_eq!(a[3], 0.3);
        assert_eq!(a[10], 1.0);
        let c = floats(&s.axes[1]);
        assert_eq!(c[0], 10.0);
        assert_eq!(c[4], 200.0);
        assert_eq!(c[2], 44.7214);
        assert_eq!(
            s.axes[2].values,
            vec![
                toml::Value::Integer(0),
                toml::Value::Integer(5),
                toml::Value::Integer(10)
            ]
        );
        assert_eq!(s.axes[1].name, "c");
    }

    #[test]
    fn errors_name_the_file_the_field_and_the_value() {
        let cases = [
            (
                "[[axis]]\nkey='a'\nfrom=1\nto=2\nstep=-1\n",
                "axis[0].step = -1",
            ),
            (
                "[[axis]]\nkey='a'\nfrom=0\nto=2\ncount=3\nspacing='log'\n",
                "axis[0].from = 0",
            ),
            (
                "[[axis]]\nkey='a'\nfrom=1\nto=2\ncount=1\n",
                "axis[0].count = 1",
            ),
            ("[[axis]]\nkey='a'\nvalues=[]\n", "axis[0].values = []"),
            (
                "[[axis]]\nkey='a..b'\nvalues=[1]\n",
                "axis[0].key = \"a..b\"",
            ),
            ("[[axis]]\nvalues=[1]\n", "axis[0]"),
            (
                "[[axis]]\nkey='x.a'\nvalues=[1]\n[[axis]]\nkey='y.a'\nvalues=[1]\n",
                "axis[1].name = \"a\"",
            ),
            (
                "[[axis]]\nkey='a'\nvalues=[1,2]\nzip='g'\n[[axis]]\nname='l'\nvalues=['x']\nzip='g'\n",
                "axis[1].values = 1 values",
            ),
            (
                "[[axis]]\nkey='a'\nvalues=[1]\nstep=1\n",
                "both `values` and a range",
            ),
            ("[[axis]]\nkey='a'\nvals=[1]\n", "unknown field `vals`"),
            ("scenario = 3\n", "scenario = 3"),
            (
                "[[axis]]\nkey='status'\nvalues=[1]\n",
                "axis[0].name = \"status\"",
            ),
        ];
        for (text, want) in cases {
            let e = study(text).unwrap_err().to_string();
            assert!(e.starts_with("s.toml"), "{e}");
            assert!(e.contains(want), "`{e}` should contain `{want}`");
        }
    }

    #[test]
    fn zip_groups_keep_first_appearance_order() {
        let s = study(
            "[[axis]]\nkey='t'\nvalues=[0,30]\nzip='g'\n[[axis]]\nkey='m'\nvalues=[1]\n[[axis]]\nname='label'\nvalues=['a','b']\nzip='g'\n",
        )
        .unwrap();
        assert_eq!(s.groups(), vec![vec![0, 2], vec![1]]);
    }

    #[test]
    fn the_resolved_study_parses_back_to_the_same_study() {
        let s = study(
            "name='x'\n[scenario.vehicle]\nend_m=26.5\n[[axis]]\nkey='track.support.modulus_mpa'\nfrom=10\nto=200\ncount=4\nspacing='log'\n[[axis]]\nname='l'\nvalues=['a']\n",
        )
        .unwrap();
        let back = study(&s.to_resolved_toml()).unwrap();
        assert_eq!(back.axes, s.axes);
        assert_eq!(back.base.table, s.base.table);
        assert_eq!(back.name, "x");

        for method in ["random", "lhs", "sobol"] {
            let s = study(&format!(
                "[[scenario.irregularity]]\nkind = 'random'\nspectrum = 'german_low'\n\
                 [[axis]]\nkey = 'track.support.modulus_mpa'\nvalues = [10, 62.3]\n\
                 [sample]\nn = 4\nmethod = '{method}'\nseed = 5\n\
                 [[sample.vary]]\nkey = 'vehicle.speed_kmh'\ndistribution = 'triangular'\nlow = 140\nmode = 150\nhigh = 180\n\
                 [[sample.vary]]\nkey = 'irregularity.0.spectrum'\ndistribution = 'choices'\nvalues = ['german_low', 'fra_class6']\n"
            ))
            .unwrap();
            let text = s.to_resolved_toml();
            let back = study(&text).unwrap();
            assert_eq!(back.sample, s.sample, "{text}");
            assert_eq!(
                super::super::plan::Plan::new(&back),
                super::super::plan::Plan::new(&s)
            );
        }
    }
}
