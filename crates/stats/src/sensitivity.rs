//! Sensitivity of each output to each varied input (the `sensitivity`
//! table): Spearman's rank correlation ([`crate::rank`]) and the first-order
//! index from the given runs ([`crate::first_order`]).
//!
//! The design decides what the index can mean:
//! - a **balanced full-factorial grid** (every combination of the inputs'
//!   levels equally often, as `railvti sweep` runs a study's axes): one class
//!   per level, and the index is the main effect's exact share of the grid's
//!   variance (`eta^2`);
//! - **any other set of runs** (a sampling study, hand-made runs): classes of
//!   equal count, Kelley-corrected (`epsilon^2`). Where an input is
//!   correlated with another beyond sampling noise (`|rho| > 3 / sqrt(n)`),
//!   the note says so: the index then mixes both inputs' effects and is no
//!   share of `Var(Y)` of its own.
//!
//! Columns: `output`, `input`, `n` (runs with both values), `spearman`
//! (null for a text input or a constant pair), `classes`, `sobol_first`,
//! `sobol_first_eta2` (uncorrected), `estimator`, `note` (why there is no
//! index, or what limits it).

use std::collections::HashMap;

use railvti_log::tables::{Cell, Table};

use super::first_order::{Estimator, FirstOrder, NoIndex, class_count, classes, first_order};
use super::rank::spearman;
use super::sample::{Column, Sample};

/// One output against one input.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensitivity {
    /// The output.
    pub output: String,
    /// The input.
    pub input: String,
    /// Runs with both values.
    pub n: usize,
    /// Spearman's rho (`None`: a text input, or either is constant).
    pub spearman: Option<f64>,
    /// The first-order index, or why there is none.
    pub first_order: Result<FirstOrder, NoIndex>,
    /// How it was estimated.
    pub estimator: Estimator,
    /// What limits it.
    pub note: Option<String>,
}

/// Whether the runs are a balanced full-factorial grid of the inputs.
pub fn is_grid(inputs: &[Column]) -> bool {
    let Some(n) = inputs.first().map(|c| c.values.len()) else {
        return false;
    };
    if inputs.iter().any(|c| c.values.iter().any(Option::is_none)) {
        return false;
    }
    let mut levels = 1usize;
    for c in inputs {
        let mut v: Vec<u64> = c.values.iter().flatten().map(|v| v.to_bits()).collect();
        v.sort_unstable();
        v.dedup();
        levels = levels.saturating_mul(v.len());
    }
    let mut combos: HashMap<Vec<u64>, usize> = HashMap::new();
    for r in 0..n {
        let key: Vec<u64> = inputs
            .iter()
            .map(|c| c.values[r].unwrap_or(f64::NAN).to_bits())
            .collect();
        *combos.entry(key).or_default() += 1;
    }
    let mut counts = combos.values();
    let first = counts.next().copied().unwrap_or(0);
    combos.len() == levels && counts.all(|&c| c == first)
}

/// Per input: the input it is most correlated with beyond `3 / sqrt(n)`, and rho.
fn correlated_inputs(inputs: &[Column]) -> Vec<Option<(String, f64)>> {
    inputs
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let mut worst: Option<(String, f64)> = None;
            for (j, b) in inputs.iter().enumerate() {
                if i == j || a.categories.is_some() || b.categories.is_some() {
                    continue;
                }
                let (x, y): (Vec<f64>, Vec<f64>) = a
                    .values
                    .iter()
                    .zip(&b.values)
                    .filter_map(|(x, y)| Some(((*x)?, (*y)?)))
                    .unzip();
                let Some(rho) = spearman(&x, &y) else {
                    continue;
                };
                let limit = 3.0 / (x.len() as f64).sqrt();
                if rho.abs() > limit && worst.as_ref().is_none_or(|w| rho.abs() > w.1.abs()) {
                    worst = Some((b.name.clone(), rho));
                }
            }
            worst
        })
        .collect()
}

/// Every output against every varied input.
pub fn sensitivities(s: &Sample) -> Vec<Sensitivity> {
    let grid = is_grid(&s.inputs);
    let correlated = if grid {
        vec![None; s.inputs.len()]
    } else {
        correlated_inputs(&s.inputs)
    };
    let mut out = Vec::new();
    for y in &s.outputs {
        for (input, corr) in s.inputs.iter().zip(&correlated) {
            let (xs, ys): (Vec<f64>, Vec<f64>) = input
                .values
                .iter()
                .zip(&y.values)
                .filter_map(|(x, y)| Some(((*x)?, (*y).filter(|v| v.is_finite())?)))
                .unzip();
            let n = xs.len();
            // a grid with a run missing its output is a grid no longer
            let exact = grid && n == y.values.len();
            let m = if exact { usize::MAX } else { class_count(n) };
            let cls = classes(&xs, m);
            let first = first_order(&ys, &cls, exact);
            let rho = if input.categories.is_some() {
                None
            } else {
                spearman(&xs, &ys)
            };
            let mut notes: Vec<String> = Vec::new();
            if let Err(why) = &first {
                notes.push(format!("no first-order index: {why}"));
            }
            if input.categories.is_some() {
                notes.push("text input: no rank correlation".into());
            }
            if let Some((other, r)) = corr {
                notes.push(format!(
                    "correlated with {other} (rho = {r:.3}): the index mixes both effects"
                ));
            }
            out.push(Sensitivity {
                output: y.name.clone(),
                input: input.name.clone(),
                n,
                spearman: rho,
                first_order: first,
                estimator: if exact {
                    Estimator::Grid
                } else {
                    Estimator::Sample
                },
                note: (!notes.is_empty()).then(|| notes.join("; ")),
            });
        }
    }
    out
}

/// The `sensitivity` table.
pub fn sensitivity_table(rows: &[Sensitivity]) -> Table {
    let mut t = crate::builder(&[
        "output",
        "input",
        "n",
        "spearman",
        "classes",
        "sobol_first",
        "sobol_first_eta2",
        "estimator",
        "note",
    ]);
    let num = |v: Option<f64>| v.map_or(Cell::Null, Cell::Float);
    for r in rows {
        let f = r.first_order.as_ref().ok();
        t.set("output", Cell::Str(r.output.as_str().into()));
        t.set("input", Cell::Str(r.input.as_str().into()));
        t.set("n", Cell::Int(r.n as i64));
        t.set("spearman", num(r.spearman));
        t.set(
            "classes",
            f.map_or(Cell::Null, |f| Cell::Int(f.classes as i64)),
        );
        t.set("sobol_first", num(f.map(|f| f.index)));
        t.set("sobol_first_eta2", num(f.map(|f| f.eta2)));
        t.set("estimator", Cell::Str(r.estimator.name().into()));
        t.set(
            "note",
            r.note
                .as_deref()
                .map_or(Cell::Null, |n| Cell::Str(n.into())),
        );
        t.end_row();
    }
    t.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::random::Uniforms;

    fn column(name: &str, values: Vec<f64>) -> Column {
        Column {
            name: name.into(),
            values: values.into_iter().map(Some).collect(),
            categories: None,
        }
    }

    #[test]
    fn a_grid_is_recognised_and_gives_exact_main_effects() {
        let (mut a, mut b, mut y) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..3 {
            for j in 0..2 {
                a.push(f64::from(i));
                b.push(f64::from(j) * 10.0);
                y.push(f64::from(i) + 3.0 * f64::from(j));
            }
        }
        let inputs = vec![column("a", a.clone()), column("b", b.clone())];
        assert!(is_grid(&inputs));
        // drop a run: no longer balanced
        let short: Vec<Column> = inputs
            .iter()
            .map(|c| Column {
                values: c.values[..5].to_vec(),
                ..c.clone()
            })
            .collect();
        assert!(!is_grid(&short));
        let s = Sample {
            files: vec![String::new(); 6],
            inputs,
            outputs: vec![column("y", y)],
            ..Default::default()
        };
        let r = sensitivities(&s);
        assert_eq!(r.len(), 2);
        // Var over the grid: a in {0,1,2}: 2/3; 3 b in {0,3}: 9/4
        let (va, vb) = (2.0 / 3.0, 9.0 / 4.0);
        let fa = r[0].first_order.as_ref().unwrap();
        let fb = r[1].first_order.as_ref().unwrap();
        assert_eq!(r[0].estimator, Estimator::Grid);
        assert!((fa.index - va / (va + vb)).abs() < 1e-12, "{fa:?}");
        assert!((fb.index - vb / (va + vb)).abs() < 1e-12, "{fb:?}");
        assert_eq!((fa.classes, fb.classes), (3, 2));
        assert!(r[0].spearman.unwrap() > 0.0 && r[0].note.is_none());
    }

    #[test]
    fn correlated_inputs_are_noted() {
        let mut u = Uniforms::new(5);
        let a: Vec<f64> = (0..200).map(|_| u.next_open01()).collect();
        let b: Vec<f64> = a.iter().map(|v| v + 0.3 * u.next_open01()).collect();
        let c: Vec<f64> = (0..200).map(|_| u.next_open01()).collect();
        let y: Vec<f64> = a.iter().zip(&c).map(|(a, c)| a + c).collect();
        let s = Sample {
            files: vec![String::new(); 200],
            inputs: vec![column("a", a), column("b", b), column("c", c)],
            outputs: vec![column("y", y)],
            ..Default::default()
        };
        let r = sensitivities(&s);
        assert!(r[0].note.as_deref().unwrap().contains("correlated with b"));
        assert!(r[1].note.as_deref().unwrap().contains("correlated with a"));
        assert_eq!(r[2].note, None, "{:?}", r[2].note);
        assert_eq!(r[0].estimator, Estimator::Sample);
    }
}
