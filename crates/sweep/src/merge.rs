//! `railvti sweep --merge DIR...`: joins the manifests of the shards of one
//! study (every `manifest*.csv` in the folders) into one `manifest.csv`. With
//! the resolved `study.toml` of the folders, every planned run gets a row:
//! those no manifest has are `missing` (a shard that never ran or was killed).

use std::path::{Component, Path, PathBuf};

use super::error::SweepError;
use super::manifest::{self, MANIFEST, Manifest, Row, RunState, write_atomic};
use super::plan::{Plan, value_text};
use super::runner::STUDY_FILE;
use super::study::Study;

/// What a merge found.
#[derive(Clone, Debug, PartialEq)]
pub struct MergeReport {
    /// The merged manifest.
    pub manifest: PathBuf,
    /// The manifests read.
    pub inputs: Vec<PathBuf>,
    /// Rows by status.
    pub ok: usize,
    /// See `ok`.
    pub failed: usize,
    /// See `ok`.
    pub interrupted: usize,
    /// Runs of the study that no manifest has (0 without a `study.toml`).
    pub missing: usize,
    /// Whether a `study.toml` was found to check the rows against.
    pub checked_against_study: bool,
}

impl MergeReport {
    /// Whether every run of the study is there and ok.
    pub fn all_complete(&self) -> bool {
        self.failed + self.interrupted + self.missing == 0
    }
}

/// The `manifest*.csv` files of `dir`, sorted by name.
fn manifests_in(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| SweepError::io(dir, "cannot list the folder to merge", e))?;
    let mut found = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| SweepError::io(dir, "cannot list the folder to merge", e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("manifest") && name.ends_with(".csv") && entry.path().is_file() {
            found.push(entry.path());
        }
    }
    found.sort();
    Ok(found)
}

/// `target` relative to the folder `base` (both made absolute first).
pub fn relative_to(target: &Path, base: &Path) -> PathBuf {
    let abs = |p: &Path| {
        std::fs::canonicalize(p).unwrap_or_else(|_| {
            std::env::current_dir()
                .map(|d| d.join(p))
                .unwrap_or_else(|_| p.to_path_buf())
        })
    };
    let (t, b) = (abs(target), abs(base));
    let tc: Vec<Component> = t.components().collect();
    let bc: Vec<Component> = b.components().collect();
    let common = tc.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c);
    }
    out
}

/// Merges the manifests of `dirs` into `out/manifest.csv` (`out` defaults to
/// the first folder). File paths are rewritten relative to `out`. Where the
/// same run appears twice, the most recently written manifest wins.
pub fn merge_dirs(dirs: &[PathBuf], out: Option<&Path>) -> Result<MergeReport, SweepError> {
    let Some(first) = dirs.first() else {
        return Err(SweepError::Usage(
            "--merge needs at least one folder".into(),
        ));
    };
    let out = out.unwrap_or(first);
    std::fs::create_dir_all(out)
        .map_err(|e| SweepError::io(out, "cannot create the output folder", e))?;
    let mut study: Option<(PathBuf, Study)> = None;
    let mut inputs: Vec<(std::time::SystemTime, PathBuf, Manifest)> = Vec::new();
    for dir in dirs {
        let study_path = dir.join(STUDY_FILE);
        if study_path.is_file() {
            let s = Study::from_path(&study_path)?;
            match &study {
                None => study = Some((study_path, s)),
                Some((p, known))
                    if known.axes != s.axes
                        || known.sample != s.sample
                        || known.base.table != s.base.table
                        || known.name != s.name =>
                {
                    return Err(SweepError::Manifest {
                        path: study_path.clone(),
                        message: format!(
                            "is another study than {}: the folders do not belong to one sweep",
                            p.display()
                        ),
                    });
                }
                Some(_) => {}
            }
        }
        for path in manifests_in(dir)? {
            let mut m = Manifest::read(&path)?;
            for r in &mut m.rows {
                if !r.file.is_empty() {
                    r.file = relative_to(&dir.join(&r.file), out)
                        .to_string_lossy()
                        .into_owned();
                }
            }
            let mtime = std::fs::metadata(&path)
                .and_then(|md| md.modified())
                .unwrap_or(std::time::UNIX_EPOCH);
            inputs.push((mtime, path, m));
        }
    }
    if inputs.is_empty() {
        return Err(SweepError::Manifest {
            path: first.clone(),
            message: format!(
                "no manifest*.csv in {}: expected the output folder(s) of `railvti sweep`",
                dirs.iter()
                    .map(|d| d.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    }
    inputs.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    let named: Vec<(String, Manifest)> = inputs
        .iter()
        .map(|(_, p, m)| (p.display().to_string(), m.clone()))
        .collect();
    let mut merged = manifest::merge(&named).map_err(|message| SweepError::Manifest {
        path: out.to_path_buf(),
        message,
    })?;
    let mut missing = 0;
    if let Some((study_path, s)) = &study {
        let plan = Plan::new(s);
        if merged.parameters != plan.parameters {
            return Err(SweepError::Manifest {
                path: study_path.clone(),
                message: format!(
                    "plans the parameters [{}] but the manifests have [{}]",
                    plan.parameters.join(", "),
                    merged.parameters.join(", ")
                ),
            });
        }
        for r in &merged.rows {
            match plan.runs.get(r.index) {
                Some(p) if p.name == r.run => {}
                Some(p) => {
                    return Err(SweepError::Manifest {
                        path: study_path.clone(),
                        message: format!(
                            "plans run {} as `{}` but a manifest has `{}` there: different studies",
                            r.index, p.name, r.run
                        ),
                    });
                }
                None => {
                    return Err(SweepError::Manifest {
                        path: study_path.clone(),
                        message: format!(
                            "plans {} runs but a manifest has run {} (`{}`)",
                            plan.runs.len(),
                            r.index,
                            r.run
                        ),
                    });
                }
            }
        }
        for p in &plan.runs {
            if merged
                .rows
                .binary_search_by_key(&p.index, |r| r.index)
                .is_err()
            {
                missing += 1;
                let params = p.params.iter().map(|(_, v)| value_text(v)).collect();
                merged.put(Row::new(
                    p.index,
                    &p.name,
                    params,
                    RunState::Missing,
                    "no manifest has this run",
                ));
            }
        }
        let target = out.join(STUDY_FILE);
        if !target.exists() {
            write_atomic(&target, &s.to_resolved_toml())?;
        }
    }
    let manifest_file = out.join(MANIFEST);
    merged.write(&manifest_file)?;
    let (ok, failed, interrupted, _) = merged.counts();
    Ok(MergeReport {
        manifest: manifest_file,
        inputs: inputs.into_iter().map(|(_, p, _)| p).collect(),
        ok,
        failed,
        interrupted,
        missing,
        checked_against_study: study.is_some(),
    })
}
