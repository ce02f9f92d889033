//! The crate graph is the architecture: these tests read the workspace's
//! manifests and check that the design section of docs/architecture.md shows exactly their
//! internal dependencies, and that the core crate stays free of logging and
//! analysis dependencies.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// The crates of the workspace, by package name, and the `railvti-*` crates
/// each depends on (normal dependencies), plus all their normal dependencies.
fn manifests() -> BTreeMap<String, (BTreeSet<String>, BTreeSet<String>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths = vec![root.join("Cargo.toml")];
    for e in fs::read_dir(root.join("crates")).unwrap() {
        let p = e.unwrap().path().join("Cargo.toml");
        if p.exists() {
            paths.push(p);
        }
    }
    let mut out = BTreeMap::new();
    for p in paths {
        let text = fs::read_to_string(&p).unwrap();
        let t: toml::Table = text.parse().unwrap();
        let name = t["package"]["name"].as_str().unwrap().to_string();
        let deps: BTreeSet<String> = t
            .get("dependencies")
            .and_then(|d| d.as_table())
            .map(|d| d.keys().cloned().collect())
            .unwrap_or_default();
        let internal = deps
            .iter()
            .filter(|d| d.starts_with("railvti"))
            .cloned()
            .collect();
        out.insert(name, (internal, deps));
    }
    out
}

/// Where the crate graph is drawn.
const DOC: &str = "docs/architecture.md";

/// The edges the design section of [`DOC`] lists: lines `A -> B, C` in the
/// block after the `crate-graph` marker.
fn documented_graph() -> BTreeMap<String, BTreeSet<String>> {
    let doc = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(DOC)).unwrap();
    let start = doc.find("<!-- crate-graph").unwrap_or_else(|| {
        panic!("{DOC} has a `<!-- crate-graph -->` block in its design section")
    });
    let after = &doc[start..];
    let open = after.find("```").expect("a ``` block after the marker");
    let body = &after[open..];
    let body = &body[body.find('\n').unwrap() + 1..];
    let block = &body[..body.find("```").expect("the block is closed")];
    let mut g = BTreeMap::new();
    for line in block.lines().filter(|l| l.contains("->")) {
        let (from, to) = line.split_once("->").unwrap();
        let to = to.split('#').next().unwrap();
        let deps = to
            .split(',')
            .map(str::trim)
            .filter(|d| !d.is_empty() && *d != "(none)")
            .map(String::from)
            .collect();
        g.insert(from.trim().to_string(), deps);
    }
    g
}

#[test]
fn the_documented_crate_graph_is_the_manifests_graph() {
    let m = manifests();
    let from_manifests: BTreeMap<String, BTreeSet<String>> =
        m.iter().map(|(k, (i, _))| (k.clone(), i.clone())).collect();
    assert_eq!(
        documented_graph(),
        from_manifests,
        "the crate graph of {DOC} (left) differs from the manifests (right): update {DOC}"
    );
}

#[test]
fn the_core_crate_needs_only_the_physics_dependencies() {
    let m = manifests();
    let (_, core) = &m["railvti-core"];
    let allowed: BTreeSet<String> = [
        // the lane kernels' baseline and AVX2 builds, chosen at run time
        "multiversion",
        "nalgebra",
        "rand_pcg",
        "rayon",
        "rustfft",
        "serde",
        "statrs",
        "thiserror",
        "toml",
    ]
    .map(String::from)
    .into();
    assert!(
        core.is_subset(&allowed),
        "railvti-core depends on {:?}; only {allowed:?} are allowed (no polars, no mcap)",
        core.difference(&allowed).collect::<Vec<_>>()
    );
    for (name, (_, deps)) in &m {
        if deps.contains("polars") {
            assert_eq!(
                name, "railvti-analyze",
                "only the analysis crate uses polars"
            );
        }
    }
}
