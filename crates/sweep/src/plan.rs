//! The runs of a study: the cartesian product of its zip groups in a fixed
//! order (the first group varies slowest, like nested loops in file order),
//! each with a readable file-system-safe name made of its parameter values
//! (`modulus_mpa=62.3__depth_mm=2`), and the deterministic slices of `--shard`.
//! A sampling study's runs are its samples (`sample=0042`), at every grid
//! point of its axes if it has any (`modulus_mpa=10__sample=0042`).

use std::fmt;
use std::str::FromStr;

use super::error::SweepError;
use super::sample::SAMPLE_COLUMN;
use super::study::Study;
use railvti_core::scenario::Scenario;
use railvti_log::OutputSettings;

/// Longest run name before it is shortened and given a hash.
pub const MAX_NAME_LEN: usize = 120;
/// Joins the `name=value` parts of a run name.
pub const NAME_SEPARATOR: &str = "__";
/// Name of the single run of a study without axes.
pub const BASE_RUN_NAME: &str = "base";

/// One combination of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Position in the study's full plan (0-based; stable across shards).
    pub index: usize,
    /// File-system-safe name; the output is `<name>.mcap`.
    pub name: String,
    /// `(axis name, value)` for every axis, in axis order.
    pub params: Vec<(String, toml::Value)>,
    /// `(dotted key, value)` for every keyed axis: the scenario overrides.
    pub overrides: Vec<(String, toml::Value)>,
}

impl PlannedRun {
    /// The output file name.
    pub fn file_name(&self) -> String {
        format!("{}.mcap", self.name)
    }

    /// The overrides as `KEY=VALUE` text (for the log's metadata).
    pub fn override_texts(&self) -> Vec<String> {
        self.overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }
}

/// All runs of a study, in plan order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Axis names (the manifest's parameter columns).
    pub parameters: Vec<String>,
    /// The runs.
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// The combinations of `study`, named: the grid of its axes, and each
    /// grid point once per sample if it samples.
    pub fn new(study: &Study) -> Self {
        let grid = Self::grid(study);
        let Some(sample) = &study.sample else {
            return grid;
        };
        let mut parameters = grid.parameters;
        parameters.extend(sample.columns());
        let draws = sample.draws();
        let mut runs = Vec::with_capacity(grid.runs.len() * draws.len());
        for g in &grid.runs {
            for (i, draw) in draws.iter().enumerate() {
                let mut params = g.params.clone();
                params.push((SAMPLE_COLUMN.into(), toml::Value::Integer(i as i64)));
                params.extend(draw.iter().cloned());
                let mut overrides = g.overrides.clone();
                overrides.extend(draw.iter().cloned());
                let own = format!("{SAMPLE_COLUMN}={i:04}");
                let name = if study.axes.is_empty() {
                    own
                } else {
                    format!("{}{NAME_SEPARATOR}{own}", g.name)
                };
                runs.push(PlannedRun {
                    index: runs.len(),
                    name,
                    params,
                    overrides,
                });
            }
        }
        Self { parameters, runs }
    }

    /// The cartesian product of the axes' zip groups.
    fn grid(study: &Study) -> Self {
        let groups = study.groups();
        let sizes: Vec<usize> = groups
            .iter()
            .map(|g| study.axes[g[0]].values.len())
            .collect();
        let total: usize = sizes.iter().product();
        let mut runs = Vec::with_capacity(total);
        for index in 0..total {
            // mixed-radix digits of `index`, the last group fastest
            let mut choice = vec![0; groups.len()];
            let mut rest = index;
            for (g, &n) in sizes.iter().enumerate().rev() {
                choice[g] = rest % n;
                rest /= n;
            }
            let mut pick = vec![0; study.axes.len()];
            for (g, members) in groups.iter().enumerate() {
                for &a in members {
                    pick[a] = choice[g];
                }
            }
            let params = study
                .axes
                .iter()
                .zip(&pick)
                .map(|(a, &k)| (a.name.clone(), a.values[k].clone()))
                .collect();
            let overrides = study
                .axes
                .iter()
                .zip(&pick)
                .filter_map(|(a, &k)| a.key.clone().map(|key| (key, a.values[k].clone())))
                .collect();
            runs.push(PlannedRun {
                index,
                name: String::new(),
                params,
                overrides,
            });
        }
        assign_names(&mut runs);
        Self {
            parameters: study.axes.iter().map(|a| a.name.clone()).collect(),
            runs,
        }
    }

    /// The runs of shard `shard`, in plan order.
    pub fn shard(&self, shard: Shard) -> Vec<&PlannedRun> {
        shard_indices(self.runs.len(), shard)
            .into_iter()
            .map(|i| &self.runs[i])
            .collect()
    }
}

/// The scenario of `run`: the base with the run's name and its overrides applied,
/// validated exactly like `--set`. An error fails this run only.
pub fn resolve(study: &Study, run: &PlannedRun) -> Result<Scenario, String> {
    let mut overrides = Vec::with_capacity(run.overrides.len() + 1);
    overrides.push(("name".to_string(), toml::Value::String(run.name.clone())));
    overrides.extend(run.overrides.iter().cloned());
    let mut scenario =
        Scenario::from_toml_with_overrides(&study.base.text, &study.base.source, &overrides)
            .map_err(|e| e.to_string())?;
    OutputSettings::resolve(&mut scenario, &study.base.source).map_err(|e| e.to_string())?;
    Ok(scenario)
}

/// A value as it appears in run names and the manifest: integers and
/// integral floats without a fraction (`2`), other floats in shortest
/// round-trip form (`62.3`, `1e-7`), strings as they are.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{}", *x as i64),
        toml::Value::Float(x) => format!("{x:?}"),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// Replaces every character but ASCII letters, digits and `._+-=` by `_`.
pub fn sanitize(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '+' | '-' | '=') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// 64-bit FNV-1a: a stable hash (unlike `DefaultHasher`) for run names
/// and the streams of sample seeds.
pub(crate) fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn readable_name(params: &[(String, toml::Value)]) -> String {
    if params.is_empty() {
        return BASE_RUN_NAME.into();
    }
    let parts: Vec<String> = params
        .iter()
        .map(|(n, v)| sanitize(&format!("{n}={}", value_text(v))))
        .collect();
    parts.join(NAME_SEPARATOR)
}

/// Exact text of a combination (TOML values keep `2` and `"2"` apart).
fn canonical(params: &[(String, toml::Value)]) -> String {
    params.iter().map(|(n, v)| format!("{n}={v}\n")).collect()
}

fn with_hash(readable: &str, params: &[(String, toml::Value)], hex_digits: usize) -> String {
    let hash = format!("{:016x}", fnv1a(&canonical(params)));
    let suffix = format!("{NAME_SEPARATOR}h{}", &hash[..hex_digits]);
    let keep = MAX_NAME_LEN
        .saturating_sub(suffix.len())
        .min(readable.len());
    format!("{}{suffix}", &readable[..keep])
}

/// Readable names; a hash suffix only for names that are too long or that
/// would clash (also on case-insensitive file systems).
fn assign_names(runs: &mut [PlannedRun]) {
    use std::collections::HashMap;
    let readable: Vec<String> = runs.iter().map(|r| readable_name(&r.params)).collect();
    let mut seen: HashMap<String, usize> = HashMap::new();
    for n in &readable {
        *seen.entry(n.to_ascii_lowercase()).or_default() += 1;
    }
    for (run, name) in runs.iter_mut().zip(&readable) {
        run.name = if name.len() > MAX_NAME_LEN || seen[&name.to_ascii_lowercase()] > 1 {
            with_hash(name, &run.params, 8)
        } else {
            name.clone()
        };
    }
    // Should two hashed names still clash, use the whole hash.
    let mut again: HashMap<String, usize> = HashMap::new();
    for r in runs.iter() {
        *again.entry(r.name.to_ascii_lowercase()).or_default() += 1;
    }
    for (run, name) in runs.iter_mut().zip(&readable) {
        if again[&run.name.to_ascii_lowercase()] > 1 {
            run.name = with_hash(name, &run.params, 16);
        }
    }
}

/// `--shard I/N`: the I-th (0-based) of N deterministic slices of the plan.
/// Runs are dealt round-robin (run k goes to shard k mod N), so parameter
/// regions that run slower spread over all shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index I (0 <= I < N).
    pub index: usize,
    /// Number of shards N (>= 1).
    pub count: usize,
}

impl Shard {
    /// The whole plan (shard 0 of 1).
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; an error unless `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, SweepError> {
        let text = format!("{index}/{count}");
        if count == 0 {
            return Err(SweepError::BadShard {
                text,
                message: "N must be at least 1".into(),
            });
        }
        if index >= count {
            return Err(SweepError::BadShard {
                text,
                message: format!(
                    "I must be below N: I is 0-based, 0..={} (with Slurm use --array=0-{})",
                    count - 1,
                    count - 1
                ),
            });
        }
        Ok(Self { index, count })
    }

    /// Whether run `index` of the plan belongs to this shard.
    pub fn contains(self, index: usize) -> bool {
        index % self.count == self.index
    }

    /// Whether this is the whole plan.
    pub fn is_all(self) -> bool {
        self.count == 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = SweepError;

    fn from_str(s: &str) -> Result<Self, SweepError> {
        let bad = |message: &str| SweepError::BadShard {
            text: s.into(),
            message: message.into(),
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 0/4 (I is 0-based)"))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| bad("I must be a whole number >= 0"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N must be a whole number >= 1"))?;
        Shard::new(i, n).map_err(|e| match e {
            SweepError::BadShard { message, .. } => bad(&message),
            other => other,
        })
    }
}

/// Indices (0..total) of the runs of `shard`, ascending.
pub fn shard_indices(total: usize, shard: Shard) -> Vec<usize> {
    (shard.index..total).step_by(shard.count).collect()
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn plan(text: &str) -> Plan {
        Plan::new(&Study::from_toml(text, Path::new("s.toml"), Path::new(".")).unwrap())
    }

    #[test]
    fn product_order_and_readable_names() {
        let p = plan(
            "[[axis]]\nkey='track.support.modulus_mpa'\nvalues=[10, 62.3]\n\
             [[axis]]\nkey='irregularity.0.depth_mm'\nvalues=[0.0, 2]\n",
        );
        let names: Vec<&str> = p.runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "modulus_mpa=10__depth_mm=0",
                "modulus_mpa=10__depth_mm=2",
                "modulus_mpa=62.3__depth_mm=0",
                "modulus_mpa=62.3__depth_mm=2"
            ]
        );
        assert_eq!(p.parameters, ["modulus_mpa", "depth_mm"]);
        assert_eq!(
            p.runs[3].overrides[0],
            ("track.support.modulus_mpa".into(), toml::Value::Float(62.3))
        );
    }

    #[test]
    fn zipped_axes_vary_together() {
        let p = plan(
            "[[axis]]\nkey='t'\nvalues=[0, -30]\nzip='g'\n[[axis]]\nkey='m'\nvalues=[1, 2, 3]\n\
             [[axis]]\nname='case'\nvalues=['neutral', 'tension 30']\nzip='g'\n",
        );
        assert_eq!(p.runs.len(), 6);
        assert_eq!(p.runs[4].name, "t=-30__m=2__case=tension_30");
        assert_eq!(p.runs[4].overrides.len(), 2, "a label is not an override");
    }

    #[test]
    fn clashing_or_long_names_get_a_stable_hash() {
        let p = plan("[[axis]]\nname='l'\nvalues=['a b', 'a/b', 'A_B', 'c']\n");
        assert!(p.runs[0].name.starts_with("l=a_b__h"), "{}", p.runs[0].name);
        assert_ne!(p.runs[0].name, p.runs[1].name);
        assert_ne!(p.runs[0].name.to_lowercase(), p.runs[2].name.to_lowercase());
        assert_eq!(p.runs[3].name, "l=c");
        assert_eq!(
            plan("[[axis]]\nname='l'\nvalues=['a b', 'a/b', 'A_B', 'c']\n"),
            p,
            "deterministic"
        );
        let long = "x".repeat(300);
        let p = plan(&format!("[[axis]]\nname='l'\nvalues=['{long}']\n"));
        assert!(p.runs[0].name.len() <= MAX_NAME_LEN && p.runs[0].name.contains("__h"));
        assert_eq!(plan("").runs[0].name, BASE_RUN_NAME);
    }

    #[test]
    fn a_sampling_study_runs_each_sample_at_each_grid_point_with_the_same_draws() {
        let p = plan(
            "[[scenario.irregularity]]\nkind = 'random'\nspectrum = 'german_low'\n\
             [[axis]]\nkey = 'track.support.modulus_mpa'\nvalues = [10, 62.3]\n\
             [sample]\nn = 3\nseed = 1\n\
             [[sample.vary]]\nkey = 'vehicle.speed_kmh'\ndistribution = 'uniform'\nlow = 140\nhigh = 180\n",
        );
        let names: Vec<&str> = p.runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "modulus_mpa=10__sample=0000",
                "modulus_mpa=10__sample=0001",
                "modulus_mpa=10__sample=0002",
                "modulus_mpa=62.3__sample=0000",
                "modulus_mpa=62.3__sample=0001",
                "modulus_mpa=62.3__sample=0002",
            ]
        );
        assert_eq!(
            p.parameters,
            [
                "modulus_mpa",
                "sample",
                "vehicle.speed_kmh",
                "irregularity.0.seed"
            ]
        );
        for i in 0..3 {
            let (a, b) = (&p.runs[i], &p.runs[3 + i]);
            assert_eq!(a.index, i);
            assert_eq!(
                a.params[1],
                ("sample".into(), toml::Value::Integer(i as i64))
            );
            assert_eq!(a.overrides[1..], b.overrides[1..], "common random numbers");
            assert_eq!(a.overrides[1].0, "vehicle.speed_kmh");
            assert_eq!(a.overrides[2].0, "irregularity.0.seed");
            assert_eq!(
                a.params[2..],
                a.overrides[1..],
                "the manifest has every value set"
            );
        }
        assert_ne!(
            p.runs[0].overrides[2], p.runs[1].overrides[2],
            "seeds differ"
        );
        let alone = plan(
            "[[scenario.irregularity]]\nkind = 'random'\nspectrum = 'german_low'\n[sample]\nn = 2\n",
        );
        let names: Vec<&str> = alone.runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["sample=0000", "sample=0001"]);
        assert_eq!(alone.parameters, ["sample", "irregularity.0.seed"]);
    }

    #[test]
    fn shard_arguments() {
        assert_eq!(
            "2/4".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 4 }
        );
        let e = "4/4".parse::<Shard>().unwrap_err().to_string();
        assert!(
            e.contains("--shard 4/4") && e.contains("0-based") && e.contains("--array=0-3"),
            "{e}"
        );
        assert!("1/0".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
        assert_eq!(shard_indices(7, Shard { index: 1, count: 3 }), [1, 4]);
    }
}
