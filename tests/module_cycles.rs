//! No cycle between the modules of a crate: for every `crate::` or `super::`
//! path in a module's code (comments and its `#[cfg(test)] mod tests` left
//! out), the edge between the two sibling modules under their common parent
//! (`model::rail -> model::track`, `observer -> solver`) must not close a
//! loop. Checked for the core and the log crates.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

type Module = Vec<String>;

/// Every module of the crate whose sources are in `src`, with its code.
fn modules(src: &Path) -> BTreeMap<Module, String> {
    let mut out = BTreeMap::new();
    let mut dirs = vec![src.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        for e in fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
                continue;
            }
            if p.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = p.strip_prefix(src).unwrap().with_extension("");
            let mut m: Module = rel
                .iter()
                .map(|s| s.to_string_lossy().into_owned())
                .collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib")) {
                m.pop();
            }
            out.insert(m, code_of(&fs::read_to_string(&p).unwrap()));
        }
    }
    out
}

/// The text without comments and without the unit tests at its end.
fn code_of(text: &str) -> String {
    let text = text
        .find("#[cfg(test)]\nmod tests")
        .map_or(text, |i| &text[..i]);
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The edges between sibling modules that the paths in each module make.
fn edges(mods: &BTreeMap<Module, String>) -> BTreeSet<(Module, Module)> {
    let mut out = BTreeSet::new();
    for (m, code) in mods {
        for (at, _) in code
            .match_indices("crate::")
            .chain(code.match_indices("super::"))
        {
            let is_super = code[at..].starts_with("super::");
            // a whole word: not `railvti_core::` or `my_super::`
            if at > 0 {
                let before = code.as_bytes()[at - 1];
                if before.is_ascii_alphanumeric() || before == b'_' {
                    continue;
                }
            }
            let rest = &code[at + "crate::".len()..];
            let mut path: Module = if is_super {
                m[..m.len().saturating_sub(1)].to_vec()
            } else {
                Vec::new()
            };
            for seg in rest.split("::") {
                let word: String = seg
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                match word.as_str() {
                    "" => break,
                    "super" => {
                        path.pop();
                    }
                    _ => path.push(word.clone()),
                }
                if word.len() != seg.len() {
                    break;
                }
            }
            // the longest prefix of the path that is a module
            let Some(target) = (1..=path.len())
                .rev()
                .map(|k| path[..k].to_vec())
                .find(|p| mods.contains_key(p))
            else {
                continue;
            };
            let common = m.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common < m.len() && common < target.len() {
                out.insert((m[..=common].to_vec(), target[..=common].to_vec()));
            }
        }
    }
    out
}

/// A cycle among the edges, as the modules along it, if there is one.
fn cycle(edges: &BTreeSet<(Module, Module)>) -> Option<Vec<Module>> {
    let mut next: BTreeMap<&Module, Vec<&Module>> = BTreeMap::new();
    for (a, b) in edges {
        next.entry(a).or_default().push(b);
    }
    // depth-first search with an explicit stack (bounded by the edges)
    let mut done: BTreeSet<&Module> = BTreeSet::new();
    for start in next.keys() {
        if done.contains(start) {
            continue;
        }
        let mut path: Vec<&Module> = vec![start];
        let mut iters = vec![0usize];
        while let Some(&node) = path.last() {
            let i = *iters.last().unwrap();
            let succ = next.get(node).map_or(&[][..], Vec::as_slice);
            if i < succ.len() {
                *iters.last_mut().unwrap() += 1;
                let s = succ[i];
                if let Some(pos) = path.iter().position(|p| *p == s) {
                    return Some(path[pos..].iter().map(|m| (*m).clone()).collect());
                }
                if !done.contains(s) {
                    path.push(s);
                    iters.push(0);
                }
            } else {
                done.insert(node);
                path.pop();
                iters.pop();
            }
        }
    }
    None
}

fn show(c: &[Module]) -> String {
    let mut names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
    names.push(names[0].clone());
    names.join(" -> ")
}

#[test]
fn the_checker_finds_a_cycle_and_the_edges_it_is_made_of() {
    let m = |s: &str| -> Module { s.split("::").map(String::from).collect() };
    let mut mods = BTreeMap::new();
    mods.insert(Vec::new(), "pub mod a;\npub mod b;".to_string());
    mods.insert(m("a"), "use crate::b::X; // crate::c".to_string());
    mods.insert(m("b"), "fn f() { super::a::g() }".to_string());
    mods.insert(m("a::x"), "use super::super::b;".to_string());
    let e = edges(&mods);
    assert!(
        e.contains(&(m("a"), m("b"))) && e.contains(&(m("b"), m("a"))),
        "{e:?}"
    );
    assert_eq!(e.len(), 2, "{e:?}");
    assert!(cycle(&e).is_some());
    let one_way: BTreeSet<_> = e.into_iter().filter(|(a, _)| a == &m("a")).collect();
    assert_eq!(cycle(&one_way), None);
}

#[test]
fn the_modules_of_the_core_crate_form_no_cycle() {
    no_cycle_in("crates/core/src", "railvti-core", 40, ("solver", "model"));
}

#[test]
fn the_modules_of_the_log_crate_form_no_cycle() {
    no_cycle_in("crates/log/src", "railvti-log", 40, ("capture", "channels"));
}

/// Fails naming the loop if the modules of the crate in `dir` form one;
/// `at_least` modules must be read and the edge `seen` must be found, so
/// the check cannot pass by reading nothing.
fn no_cycle_in(dir: &str, name: &str, at_least: usize, seen: (&str, &str)) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mods = modules(&src);
    assert!(
        mods.len() > at_least,
        "read {} modules of {}",
        mods.len(),
        src.display()
    );
    let e = edges(&mods);
    assert!(
        e.contains(&(vec![seen.0.into()], vec![seen.1.into()])),
        "the checker sees {} use {}",
        seen.0,
        seen.1
    );
    if let Some(c) = cycle(&e) {
        let along: Vec<String> = e
            .iter()
            .filter(|(a, b)| c.contains(a) && c.contains(b))
            .map(|(a, b)| format!("{} -> {}", a.join("::"), b.join("::")))
            .collect();
        panic!(
            "a module cycle in {name}: {}\nedges among them:\n  {}",
            show(&c),
            along.join("\n  ")
        );
    }
}
