//! Which files to analyze: the files given, and every `*.mcap` under the
//! folders given (recursively), in a stable sorted order.

use std::path::{Path, PathBuf};

use super::error::AnalyzeError;

/// Expands `paths` into log files. A file given by name is taken whatever
/// its extension (so a mis-named log is still read, and a non-MCAP file is
/// reported as such); folders contribute their `*.mcap` files.
pub fn discover(paths: &[PathBuf]) -> Result<Vec<PathBuf>, AnalyzeError> {
    let mut out = Vec::new();
    for p in paths {
        let meta = std::fs::metadata(p).map_err(|e| AnalyzeError::Path {
            path: p.clone(),
            message: e.to_string(),
        })?;
        if meta.is_dir() {
            let mut found = Vec::new();
            walk(p, &mut found)?;
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(p.clone()));
    if out.is_empty() {
        let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        return Err(AnalyzeError::NoFiles(names.join(", ")));
    }
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), AnalyzeError> {
    let entries = std::fs::read_dir(dir).map_err(|e| AnalyzeError::Path {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    for entry in entries {
        let entry = entry.map_err(|e| AnalyzeError::Path {
            path: dir.to_path_buf(),
            message: e.to_string(),
        })?;
        let path = entry.path();
        let kind = entry.file_type().map_err(|e| AnalyzeError::Path {
            path: path.clone(),
            message: e.to_string(),
        })?;
        if kind.is_dir() {
            walk(&path, out)?;
        } else if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
        {
            out.push(path);
        }
    }
    Ok(())
}
