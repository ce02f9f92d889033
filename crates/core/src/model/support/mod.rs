//! Rail support along the line: a continuous Winkler foundation (eq. 1, 3)
//! varying by chainage ([`FoundationLine`]: sections, ramps, CSV rows) and/or
//! discrete pad - sleeper - ballast supports at the sleeper spacing (Table 1),
//! each sleeper with its own values, missing or hanging over a void
//! ([`SleeperLine`]). Discrete stretches and foundation stretches may follow
//! each other on one line (ballasted track onto a slab or a bridge deck).
//!
//! The support owns its force laws: [`SupportModel::forces_at`] gives the
//! forces it carries at a point for a track state (the log's probes and the
//! envelopes call it), [`SupportModel::add_to`] stamps the linear sleeper
//! springs, dampers and masses into the track matrices,
//! [`SupportModel::foundation_at`] gives the foundation whose consistent matrix
//! the element assembly adds, and [`SupportModel::constraints`] are its
//! unilateral constraints (the ballast under each hanging sleeper,
//! [`constraint`]), which the integrator solves with the wheel contacts.
//! Forces are positive in compression.

pub mod constraint;
mod defects;
mod foundation;
pub mod line_table;
mod random_field;
mod sleepers;

pub use constraint::{
    Constraints, StepUnilateralLaw, UnilateralConstraint, UnilateralLaw, is_closed,
};
pub use foundation::{Foundation, FoundationLine, FoundationPiece, PieceSupport};
pub use sleepers::{SleeperLine, SleeperProps, void_closed};

use super::drawn_defects::DrawnDefect;
use super::layout::TrackLayout;
use crate::linalg::banded::SymBanded;
use crate::scenario::{ScenarioError, SleeperRange, SupportKind, Track};
use crate::state::TrackState;

/// Support in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportModel {
    /// The continuous foundation by chainage (None where sleepers carry).
    pub foundation: FoundationLine,
    /// The sleepers, on a line with sleepers anywhere (None: continuous only).
    pub sleepers: Option<SleeperLine>,
    /// What was chosen for the user while reading the support, one sentence
    /// each naming the field: a chainage taken to the sleeper within half an
    /// element of it, data beyond the line left unused.
    pub notes: Vec<String>,
    /// The defects its populations drew (`track.defects`), already applied
    /// to the sleepers and the foundation above.
    pub defects: Vec<DrawnDefect>,
}

/// Where a support force is evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SupportPoint {
    /// The continuous foundation under the rail at `x_m`.
    Foundation {
        /// Position along the track (m).
        x_m: f64,
    },
    /// A sleeper of a discrete support.
    Sleeper {
        /// Its index into [`TrackLayout::sleepers`].
        index: usize,
    },
}

/// The forces a support carries at one [`SupportPoint`], positive in compression.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SupportForces {
    /// Continuous support: the force per metre of rail between rail and
    /// foundation, `k w + c dw/dt` (eq. 1).
    Foundation {
        /// Foundation pressure (N/m).
        pressure_n_per_m: f64,
    },
    /// Discrete support: the pad above and the ballast below one sleeper.
    Sleeper {
        /// Sleeper displacement, positive downward (m).
        sleeper_w_m: f64,
        /// Pad force `k_p (w_rail - w_s) + c_p d/dt (w_rail - w_s)` (N).
        pad_force_n: f64,
        /// Ballast force `k_b w_s + c_b dw_s/dt` (N); over a void, the
        /// unilateral constraint's force solved in the step ([`UnilateralLaw`]).
        ballast_force_n: f64,
    },
}

fn mpa(v: f64) -> f64 {
    v * 1e6
}
fn kns(v: f64) -> f64 {
    v * 1e3
}

/// The column names of `track.support.sleepers_csv`, after `chainage_m`.
pub const SLEEPER_CSV_COLUMNS: [&str; 8] = [
    "chainage_m",
    "pad_stiffness_mn_per_m",
    "pad_damping_kns_per_m",
    "sleeper_mass_kg",
    "ballast_stiffness_mn_per_m",
    "ballast_damping_kns_per_m",
    "void_mm",
    "missing",
];

impl SleeperRange {
    /// Applies the values this range gives to `p` (SI).
    fn apply(&self, p: &mut SleeperProps) {
        if let Some(v) = self.pad_stiffness_mn_per_m {
            p.pad_stiffness_n_per_m = mpa(v);
        }
        if let Some(v) = self.pad_damping_kns_per_m {
            p.pad_damping_ns_per_m = kns(v);
        }
        if let Some(v) = self.sleeper_mass_kg {
            p.mass_kg = v;
        }
        if let Some(v) = self.ballast_stiffness_mn_per_m {
            p.ballast_stiffness_n_per_m = mpa(v);
        }
        if let Some(v) = self.ballast_damping_kns_per_m {
            p.ballast_damping_ns_per_m = kns(v);
        }
        if let Some(v) = self.void_mm {
            p.void_m = Some(v * 1e-3);
        }
        if let Some(m) = self.missing {
            p.present = !m;
        }
    }
}

impl SupportModel {
    /// Converts the track's support to SI (reads the line-data CSV files).
    pub fn from_scenario(t: &Track) -> Result<Self, ScenarioError> {
        let s = &t.support;
        let l = t.element_length_m;
        let track_foundation = Foundation {
            modulus_n_per_m2: mpa(s.modulus_mpa),
            damping_ns_per_m2: kns(s.damping_kns_per_m2),
        };
        let damping = |c: Option<f64>| c.map_or(track_foundation.damping_ns_per_m2, kns);
        let mut pieces = Vec::new();
        for sec in &s.sections {
            let support = match sec.kind.unwrap_or(SupportKind::Continuous) {
                SupportKind::Continuous => {
                    let f = Foundation {
                        modulus_n_per_m2: mpa(sec.modulus_mpa),
                        damping_ns_per_m2: damping(sec.damping_kns_per_m2),
                    };
                    PieceSupport::Foundation { start: f, end: f }
                }
                SupportKind::Discrete => PieceSupport::Sleepers,
            };
            pieces.push(FoundationPiece {
                from_m: sec.from_m,
                to_m: sec.to_m,
                support,
            });
        }
        for r in &s.ramps {
            let c = damping(r.damping_kns_per_m2);
            pieces.push(FoundationPiece {
                from_m: r.from_m,
                to_m: r.to_m,
                support: PieceSupport::Foundation {
                    start: Foundation {
                        modulus_n_per_m2: mpa(r.from_modulus_mpa),
                        damping_ns_per_m2: c,
                    },
                    end: Foundation {
                        modulus_n_per_m2: mpa(r.to_modulus_mpa),
                        damping_ns_per_m2: c,
                    },
                },
            });
        }
        let mut notes = Vec::new();
        if let Some(path) = &s.modulus_csv {
            let rows = modulus_pieces(path, track_foundation.damping_ns_per_m2)?;
            if let (Some(first), Some(last)) = (rows.first(), rows.last()) {
                let (from, to) = (first.from_m, last.to_m);
                if from >= t.length_m || to <= 0.0 {
                    return Err(ScenarioError::invalid(
                        "track.support.modulus_csv",
                        path,
                        format!(
                            "rows on the line, 0 to track.length_m = {} m (its rows run from {from} to {to} m)",
                            t.length_m
                        ),
                    ));
                }
                if to > t.length_m {
                    notes.push(format!(
                        "track.support.modulus_csv ({path}): its rows run from {from} to {to} m; beyond the line's end at {} m they are not used",
                        t.length_m
                    ));
                }
            }
            pieces.extend(rows);
        }
        pieces.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
        for w in pieces.windows(2) {
            if w[1].from_m < w[0].to_m {
                return Err(ScenarioError::invalid(
                    "track.support",
                    format!(
                        "a stretch from {} m overlapping one to {} m",
                        w[1].from_m, w[0].to_m
                    ),
                    "sections, ramps and modulus_csv rows that do not overlap",
                ));
            }
        }
        let foundation = FoundationLine {
            base: (s.kind == SupportKind::Continuous).then_some(track_foundation),
            pieces,
            modulus_factors: Vec::new(),
            element_length_m: l,
        };
        let sleepers = foundation.has_sleepers().then(|| {
            let line_elements = (t.length_m / l).round() as usize;
            let props = SleeperProps {
                pad_stiffness_n_per_m: mpa(s.pad_stiffness_mn_per_m),
                pad_damping_ns_per_m: kns(s.pad_damping_kns_per_m),
                mass_kg: s.sleeper_mass_kg,
                ballast_stiffness_n_per_m: mpa(s.ballast_stiffness_mn_per_m),
                ballast_damping_ns_per_m: kns(s.ballast_damping_kns_per_m),
                void_m: None,
                present: true,
            };
            SleeperLine::uniform(
                s.sleeper_spacing_m,
                s.first_sleeper_m,
                l,
                line_elements,
                props,
            )
        });
        let mut model = Self {
            foundation,
            sleepers,
            notes,
            defects: Vec::new(),
        };
        if let Some(line) = &mut model.sleepers {
            // each range's sleepers by index: O(ranges + sleepers they cover)
            let (x0, step_m) = (line.first_node as f64 * l, line.step_elements as f64 * l);
            let count = line.props.len();
            for (n, r) in s.sleepers.iter().enumerate() {
                // the sleepers whose chainage lies in the range, within half
                // an element (the rule of sleepers_csv's rows too)
                let lo = ((r.from_m - 0.5 * l - x0) / step_m).ceil().max(0.0);
                let hi = ((r.to_m + 0.5 * l - x0) / step_m).floor();
                if hi < lo || lo >= count as f64 {
                    return Err(ScenarioError::invalid(
                        format!("track.support.sleepers.{n}"),
                        format!("from {} m to {} m", r.from_m, r.to_m),
                        format!(
                            "a range that holds a sleeper's chainage, within half an element ({} m): {}",
                            0.5 * l,
                            nearest_sleepers(line, r.from_m, l)
                        ),
                    ));
                }
                let hi = (hi as usize).min(count - 1);
                for props in &mut line.props[lo as usize..=hi] {
                    r.apply(props);
                }
                let (first, last) = (line.x_m(lo as usize, l), line.x_m(hi, l));
                let field = format!("track.support.sleepers.{n}");
                if r.to_m > t.length_m {
                    model.notes.push(format!(
                        "{field} (from {} to {} m) runs beyond the line's end at {} m: it applies to the sleepers from {first} to {last} m",
                        r.from_m, r.to_m, t.length_m
                    ));
                } else if first < r.from_m - 1e-9 || last > r.to_m + 1e-9 {
                    model.notes.push(format!(
                        "{field} (from {} to {} m) applies to the sleepers from {first} to {last} m: sleepers within half an element ({} m) of the range are in it",
                        r.from_m,
                        r.to_m,
                        0.5 * l
                    ));
                }
            }
            if let Some(path) = &s.sleepers_csv
                && let Some(note) = apply_sleeper_csv(path, line, l)?
            {
                model.notes.push(note);
            }
        }
        random_field::apply(t, &mut model)?;
        if let Some(line) = &mut model.sleepers {
            let nodes: Vec<usize> = line.nodes().collect();
            // no sleeper where a foundation carries the rail
            for (props, &node) in line.props.iter_mut().zip(&nodes) {
                if model.foundation.at(node as f64 * l).is_some() {
                    props.present = false;
                }
            }
        }
        defects::apply(t, &mut model)?;
        if let (Some(path), Some(line)) = (&s.voids_csv, &mut model.sleepers)
            && let Some(note) = apply_voids_csv(path, line, l)?
        {
            model.notes.push(note);
        }
        Ok(model)
    }

    /// Whether the line has sleepers (a discrete support anywhere).
    pub fn is_discrete(&self) -> bool {
        self.sleepers.is_some()
    }

    /// Line nodes carrying a sleeper, for a track of `elements` elements.
    pub fn sleeper_nodes(&self, elements: usize) -> Vec<usize> {
        self.sleepers
            .as_ref()
            .map_or_else(Vec::new, |s| s.nodes().filter(|&n| n <= elements).collect())
    }

    /// The continuous foundation's modulus and damping under the rail at
    /// chainage `x_m`; None where sleepers carry the rail.
    pub fn foundation_at(&self, x_m: f64) -> Option<Foundation> {
        self.foundation.at(x_m)
    }

    /// The values of sleeper `index` of `layout` (its line sleeper).
    pub fn sleeper(&self, layout: &TrackLayout, index: usize) -> Option<&SleeperProps> {
        let line = self.sleepers.as_ref()?;
        let s = layout.sleepers.get(index)?;
        line.props
            .get(line.index_of_node(layout.first_node + s.node)?)
    }

    /// The softest support anywhere on the line, as a foundation modulus
    /// (sleepers by their equivalent modulus; missing and hanging sleepers
    /// left out): it decays slowest, so it sizes the moving window.
    pub fn softest_modulus_n_per_m2(&self) -> f64 {
        let sleepers = self.sleepers.iter().flat_map(|line| {
            line.props
                .iter()
                .map(|p| p.equivalent_modulus_n_per_m2(line.spacing_m))
                .filter(|&k| k > 0.0)
        });
        self.foundation
            .softest_modulus_n_per_m2()
            .into_iter()
            .chain(sleepers)
            .reduce(f64::min)
            .unwrap_or(f64::MIN_POSITIVE)
    }

    /// The support modulus under each of the line's `elements` elements of
    /// `l` (N/m per m of rail): the foundation's at the element's middle, or
    /// the equivalent modulus of the sleeper whose bay it lies in (0 for a
    /// missing or hanging sleeper, or where nothing carries the rail).
    pub fn modulus_under_elements(&self, elements: usize, l: f64) -> Vec<f64> {
        (0..elements)
            .map(|e| {
                let x = (e as f64 + 0.5) * l;
                if let Some(f) = self.foundation_at(x) {
                    return f.modulus_n_per_m2;
                }
                self.sleepers
                    .as_ref()
                    .and_then(|line| {
                        let (i, d) = line.nearest(x, l)?;
                        (d <= 0.5 * line.spacing_m)
                            .then(|| line.props[i].equivalent_modulus_n_per_m2(line.spacing_m))
                    })
                    .unwrap_or(0.0)
            })
            .collect()
    }

    /// The point of this support that carries the rail at `x_m`: the
    /// foundation there, or the nearest sleeper (the first of two equally
    /// near); None where neither is.
    pub fn point_near(&self, layout: &TrackLayout, x_m: f64) -> Option<SupportPoint> {
        if self.foundation_at(x_m).is_some() {
            return Some(SupportPoint::Foundation { x_m });
        }
        layout
            .sleepers
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1.x_m - x_m).abs().total_cmp(&(b.1.x_m - x_m).abs()))
            .map(|(index, _)| SupportPoint::Sleeper { index })
    }

    /// The force laws: what the support carries at `at` for the track state
    /// `track` (eq. 1 for the foundation; pad and ballast in series for a
    /// sleeper, the ballast over a void as the step solved it). None if `at`
    /// is not a point of this support.
    pub fn forces_at(
        &self,
        layout: &TrackLayout,
        track: &TrackState,
        at: SupportPoint,
    ) -> Option<SupportForces> {
        let (u, v) = (&track.u, &track.v);
        match at {
            SupportPoint::Foundation { x_m } => {
                let f = self.foundation_at(x_m)?;
                let (w, wv) = (layout.rail_value_at(u, x_m), layout.rail_value_at(v, x_m));
                Some(SupportForces::Foundation {
                    pressure_n_per_m: f.modulus_n_per_m2 * w + f.damping_ns_per_m2 * wv,
                })
            }
            SupportPoint::Sleeper { index } => {
                Some(self.sleeper(layout, index)?.forces(layout, track, index))
            }
        }
    }

    /// How sleeper `index` of `layout` follows its rail seat statically: its
    /// share `k_p r / (k_p + k_b)` of a rail-seat displacement or rate `r`,
    /// with `k_b` 0 over an open void (`closed` false); 0 without a sleeper.
    pub fn sleeper_static_share(
        &self,
        layout: &TrackLayout,
        index: usize,
        rail: f64,
        closed: bool,
    ) -> f64 {
        match self.sleeper(layout, index) {
            Some(p) if p.present => {
                let kp = p.pad_stiffness_n_per_m;
                let kb = match p.void_law() {
                    Some(law) if closed => law.stiffness_n_per_m,
                    Some(_) => 0.0,
                    None => p.ballast_stiffness_n_per_m,
                };
                rail * kp / (kp + kb)
            }
            _ => 0.0,
        }
    }

    /// Sets the DOFs of `layout`'s support that follow their rail seat
    /// statically (the sleepers) in `x` (displacements or rates) from the
    /// rail's DOFs in it: each sleeper's [`Self::sleeper_static_share`],
    /// with `closed` the constraints closed, by slot.
    pub fn follow_statically(&self, layout: &TrackLayout, x: &mut [f64], closed: &[bool]) {
        for (index, s) in layout.sleepers.iter().enumerate() {
            if let Some(w) = layout.node_dofs[s.node][0] {
                x[s.dof] = self.sleeper_static_share(layout, index, x[w], closed[index]);
            }
        }
    }

    /// Stamps the sleepers into the track matrices: per sleeper its mass,
    /// the linear ballast from sleeper to ground (none over a void) and the
    /// pad from rail node to sleeper (none where the sleeper is missing;
    /// skipped at a rail node the boundary fixes). The foundation adds
    /// nothing here: its consistent matrix (eq. 3) is part of the element
    /// assembly, from [`Self::foundation_at`].
    pub fn add_to(
        &self,
        layout: &TrackLayout,
        mass: &mut SymBanded,
        stiffness: &mut SymBanded,
        damping: &mut SymBanded,
    ) {
        for (i, s) in layout.sleepers.iter().enumerate() {
            let Some(p) = self.sleeper(layout, i) else {
                continue;
            };
            mass.add(s.dof, s.dof, p.mass_kg);
            let (kb, cb) = p.linear_ballast();
            stiffness.add(s.dof, s.dof, kb);
            damping.add(s.dof, s.dof, cb);
            let (kp, cp) = p.pad();
            stiffness.add(s.dof, s.dof, kp);
            damping.add(s.dof, s.dof, cp);
            if let Some(w) = layout.node_dofs[s.node][0] {
                stiffness.add(w, w, kp);
                stiffness.add(w, s.dof, -kp);
                damping.add(w, w, cp);
                damping.add(w, s.dof, -cp);
            }
        }
    }

    /// The support under `layout` as numbers (the foundation under each
    /// element's middle, then every sleeper's values) into `out` (cleared
    /// first, its allocation reused): equal signatures, equal matrices.
    pub fn signature(&self, layout: &TrackLayout, out: &mut Vec<f64>) {
        let l = layout.element_length_m;
        out.clear();
        for e in 0..layout.elements {
            let f = self.foundation_at(layout.origin_m() + (e as f64 + 0.5) * l);
            let [k, c] = f.map_or([0.0; 2], |f| [f.modulus_n_per_m2, f.damping_ns_per_m2]);
            out.extend([k, c]);
        }
        for i in 0..layout.sleepers.len() {
            match self.sleeper(layout, i) {
                Some(p) => out.extend([
                    p.pad_stiffness_n_per_m,
                    p.pad_damping_ns_per_m,
                    p.mass_kg,
                    p.ballast_stiffness_n_per_m,
                    p.ballast_damping_ns_per_m,
                    p.void_m.unwrap_or(-1.0),
                    f64::from(u8::from(p.present)),
                ]),
                // (not reached: every window sleeper has a slot of the line)
                None => out.extend([-2.0; 7]),
            }
        }
    }
}

/// The pieces between the rows of `track.support.modulus_csv`.
fn modulus_pieces(
    path: &str,
    damping_ns_per_m2: f64,
) -> Result<Vec<FoundationPiece>, ScenarioError> {
    let field = "track.support.modulus_csv";
    let t = line_table::read(
        path,
        field,
        &["chainage_m", "modulus_mpa", "damping_kns_per_m2"],
        true,
        2,
        2,
        false,
    )?;
    let (Some(k), c) = (t.column("modulus_mpa"), t.column("damping_kns_per_m2")) else {
        return Err(ScenarioError::invalid(field, path, "a column modulus_mpa"));
    };
    let mut found = Vec::with_capacity(t.rows.len());
    for (n, row) in t.rows.iter().enumerate() {
        let f = Foundation {
            modulus_n_per_m2: mpa(row[k]),
            damping_ns_per_m2: c.map_or(damping_ns_per_m2, |c| kns(row[c])),
        };
        if !(f.modulus_n_per_m2 > 0.0 && f.damping_ns_per_m2 >= 0.0 && row[0] >= 0.0) {
            return Err(ScenarioError::invalid(
                field,
                path,
                format!(
                    "chainages >= 0, moduli > 0 and dampings >= 0 (row {} has {:?})",
                    n + 1,
                    row
                ),
            ));
        }
        found.push((row[0], f));
    }
    Ok(found
        .windows(2)
        .map(|w| FoundationPiece {
            from_m: w[0].0,
            to_m: w[1].0,
            support: PieceSupport::Foundation {
                start: w[0].1,
                end: w[1].1,
            },
        })
        .collect())
}

/// Where the sleepers nearest chainage `x_m` are, for an error message.
fn nearest_sleepers(line: &SleeperLine, x_m: f64, l: f64) -> String {
    let Some((i, _)) = line.nearest(x_m, l) else {
        return "the line has no sleeper".into();
    };
    let x = |i: usize| line.x_m(i, l);
    let last = line.props.len() - 1;
    let (a, b) = if x(i) <= x_m {
        (i, (i + 1).min(last))
    } else {
        (i.saturating_sub(1), i)
    };
    if a == b {
        format!("the nearest sleeper is at {} m", x(a))
    } else {
        format!("the nearest sleepers are at {} and {} m", x(a), x(b))
    }
}

/// Applies the rows of `track.support.sleepers_csv` to the line's sleepers;
/// says how many rows were taken to a sleeper off their chainage, if any.
fn apply_sleeper_csv(
    path: &str,
    line: &mut SleeperLine,
    l: f64,
) -> Result<Option<String>, ScenarioError> {
    let field = "track.support.sleepers_csv";
    let t = line_table::read(path, field, &SLEEPER_CSV_COLUMNS, false, 2, 1, true)?;
    if t.columns.len() < 2 {
        return Err(ScenarioError::invalid(
            field,
            path,
            format!(
                "a header naming chainage_m and some of {}",
                SLEEPER_CSV_COLUMNS[1..].join(", ")
            ),
        ));
    }
    let mut moved = Vec::new();
    for (n, row) in t.rows.iter().enumerate() {
        let x = row[0];
        let (i, off) = row_sleeper(line, x, l, field, path, n)?;
        let mut range = SleeperRange::default();
        // `none`: that column is not given for this sleeper
        for (col, &v) in t
            .columns
            .iter()
            .zip(row)
            .skip(1)
            .filter(|(_, v)| !v.is_nan())
        {
            let bad = |what: &str| {
                ScenarioError::invalid(field, path, format!("{col} {what} (row {} has {v})", n + 1))
            };
            let non_negative = |v: f64| if v >= 0.0 { Ok(v) } else { Err(bad(">= 0")) };
            match col.as_str() {
                "pad_stiffness_mn_per_m" if v > 0.0 => range.pad_stiffness_mn_per_m = Some(v),
                "pad_stiffness_mn_per_m" => return Err(bad("> 0")),
                "sleeper_mass_kg" if v > 0.0 => range.sleeper_mass_kg = Some(v),
                "sleeper_mass_kg" => return Err(bad("> 0")),
                "pad_damping_kns_per_m" => range.pad_damping_kns_per_m = Some(non_negative(v)?),
                "ballast_stiffness_mn_per_m" => {
                    range.ballast_stiffness_mn_per_m = Some(non_negative(v)?)
                }
                "ballast_damping_kns_per_m" => {
                    range.ballast_damping_kns_per_m = Some(non_negative(v)?)
                }
                // 0: no void, as in a TOML range
                "void_mm" if (0.0..=crate::scenario::MAX_VOID_MM).contains(&v) => {
                    range.void_mm = Some(v)
                }
                "void_mm" => {
                    return Err(bad(&format!(
                        "in [0, {}] mm, 0 for no void",
                        crate::scenario::MAX_VOID_MM
                    )));
                }
                "missing" if v == 0.0 || v == 1.0 => range.missing = Some(v == 1.0),
                "missing" => return Err(bad("0 or 1")),
                _ => {}
            }
        }
        range.apply(&mut line.props[i]);
        if off > 1e-9 {
            moved.push((n + 1, x, off, i));
        }
    }
    Ok(moved.first().map(|&(row, x, _, i)| {
        let largest = (moved.iter().map(|m| m.2).fold(0.0, f64::max) * 1e6).round() / 1e6;
        format!(
            "track.support.sleepers_csv ({path}): {} of its rows are off a sleeper's chainage and apply to the nearest sleeper, at most {largest} m away (row {row}, chainage_m = {x}: the sleeper at {} m)",
            moved.len(),
            line.x_m(i, l)
        )
    }))
}

/// The sleeper of row `n` (from 0) of the line-data file `path` (scenario
/// field `field`) at chainage `x_m`, and its distance from it: the nearest
/// one, within half an element (the rule of the `[[track.support.sleepers]]`
/// ranges too); Err names the row.
fn row_sleeper(
    line: &SleeperLine,
    x_m: f64,
    l: f64,
    field: &str,
    path: &str,
    n: usize,
) -> Result<(usize, f64), ScenarioError> {
    line.nearest(x_m, l)
        .filter(|(_, off)| *off <= 0.5 * l + 1e-9)
        .ok_or_else(|| {
            ScenarioError::invalid(
                field,
                path,
                format!(
                    "chainages of sleepers, within half an element ({} m) (row {} has chainage_m = {x_m}: {})",
                    0.5 * l,
                    n + 1,
                    nearest_sleepers(line, x_m, l)
                ),
            )
        })
}

/// Applies `track.support.voids_csv` to `line`: each row's sleeper (the
/// nearest, within half an element) gets the row's void, `none` bonds it.
/// Returns a note if a row is off its sleeper's chainage.
fn apply_voids_csv(
    path: &str,
    line: &mut SleeperLine,
    l: f64,
) -> Result<Option<String>, ScenarioError> {
    let field = "track.support.voids_csv";
    let t = line_table::read(path, field, &["chainage_m", "void_mm"], false, 2, 1, true)?;
    let Some(col) = t.column("void_mm") else {
        return Err(ScenarioError::invalid(
            field,
            path,
            "a header naming chainage_m and void_mm",
        ));
    };
    let mut off_rows = 0usize;
    for (n, row) in t.rows.iter().enumerate() {
        let (i, off) = row_sleeper(line, row[0], l, field, path, n)?;
        let v = row[col];
        line.props[i].void_m = if v.is_nan() {
            None
        } else if (0.0..=crate::scenario::MAX_VOID_MM).contains(&v) {
            Some(v * 1e-3)
        } else {
            return Err(ScenarioError::invalid(
                field,
                path,
                format!(
                    "void_mm in [0, {}] mm, or none for a bonded sleeper (row {} has {v})",
                    crate::scenario::MAX_VOID_MM,
                    n + 1
                ),
            ));
        };
        off_rows += usize::from(off > 1e-9);
    }
    Ok((off_rows > 0).then(|| {
        format!("{field} ({path}): {off_rows} of its rows are off a sleeper's chainage and apply to the nearest sleeper")
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rail::{EulerBernoulli, RailBeam};
    use crate::scenario::{Boundary, SupportRamp, SupportSection};

    fn track(kind: SupportKind) -> Track {
        let mut t = Track {
            length_m: 3.0,
            ..Track::default()
        };
        t.support.kind = kind;
        t
    }

    fn discrete() -> SupportModel {
        SupportModel::from_scenario(&track(SupportKind::Discrete)).unwrap()
    }

    /// A UIC60-like Euler-Bernoulli rail (the element does not matter here).
    fn rail() -> RailBeam {
        RailBeam::EulerBernoulli(EulerBernoulli {
            ei_n_m2: 6.4e6,
            mass_kg_per_m: 60.3,
        })
    }

    fn layout(s: &SupportModel) -> TrackLayout {
        let nodes = s.sleeper_nodes(30);
        TrackLayout::new(rail(), 3.0, 0.1, Boundary::Pinned, &nodes)
    }

    /// Some state with every DOF different.
    fn state(n: usize, sleepers: usize) -> TrackState {
        TrackState {
            u: (0..n).map(|i| 1e-4 * ((i as f64) * 0.37).sin()).collect(),
            v: (0..n).map(|i| 1e-2 * ((i as f64) * 0.91).cos()).collect(),
            a: vec![0.0; n],
            constraint_force_n: (0..sleepers).map(|i| 1e3 * i as f64).collect(),
        }
    }

    #[test]
    fn sleeper_forces_are_pad_and_ballast_in_series() {
        let s = discrete();
        let l = layout(&s);
        let tr = state(l.dofs, l.sleepers.len());
        let (u, v) = (&tr.u, &tr.v);
        let (kp, cp, kb, cb) = (200e6, 50e3, 46e6, 60e3);
        for (i, sl) in l.sleepers.iter().enumerate() {
            let at = SupportPoint::Sleeper { index: i };
            let (ws, vs) = (u[sl.dof], v[sl.dof]);
            let (wr, vr) = (l.node_w(u, sl.node), l.node_w(v, sl.node));
            assert_eq!(
                s.forces_at(&l, &tr, at),
                Some(SupportForces::Sleeper {
                    sleeper_w_m: ws,
                    pad_force_n: kp * (wr - ws) + cp * (vr - vs),
                    ballast_force_n: kb * ws + cb * vs,
                })
            );
        }
        let past = SupportPoint::Sleeper {
            index: l.sleepers.len(),
        };
        assert_eq!(s.forces_at(&l, &tr, past), None);
        assert_eq!(
            s.forces_at(&l, &tr, SupportPoint::Foundation { x_m: 1.0 }),
            None
        );
    }

    #[test]
    fn foundation_pressure_is_k_w_plus_c_v() {
        let mut t = track(SupportKind::Continuous);
        t.support.damping_kns_per_m2 = 30.0;
        let s = SupportModel::from_scenario(&t).unwrap();
        let l = layout(&s);
        assert!(l.sleepers.is_empty() && !s.is_discrete());
        let tr = state(l.dofs, 0);
        let at = s.point_near(&l, 1.234).unwrap();
        assert_eq!(at, SupportPoint::Foundation { x_m: 1.234 });
        let (w, wv) = (l.rail_value_at(&tr.u, 1.234), l.rail_value_at(&tr.v, 1.234));
        assert_eq!(
            s.forces_at(&l, &tr, at),
            Some(SupportForces::Foundation {
                pressure_n_per_m: 62.3e6 * w + 30e3 * wv
            })
        );
        assert_eq!(discrete().foundation_at(1.0), None);
    }

    #[test]
    fn a_probe_point_is_the_nearest_sleeper() {
        let s = discrete();
        let l = layout(&s);
        // sleepers at 0.3, 0.9, 1.5, ...: 0.6 lies halfway between the first two
        let index = |x: f64| match s.point_near(&l, x) {
            Some(SupportPoint::Sleeper { index }) => index,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            (index(0.0), index(0.6), index(0.95), index(99.0)),
            (0, 0, 1, 4)
        );
        let bare = TrackLayout::new(rail(), 3.0, 0.1, Boundary::Pinned, &[]);
        assert_eq!(s.point_near(&bare, 1.0), None);
    }

    #[test]
    fn the_stamped_springs_carry_the_force_law() {
        // K u on a sleeper's row is what the ballast pushes up minus what the
        // pad pushes down (C v likewise), so statics, the solver and the probes
        // see one support; also with sleepers of their own values
        let mut t = track(SupportKind::Discrete);
        t.support.sleepers = vec![SleeperRange {
            from_m: 0.9,
            to_m: 1.5,
            pad_stiffness_mn_per_m: Some(120.0),
            ballast_damping_kns_per_m: Some(10.0),
            sleeper_mass_kg: Some(90.0),
            ..SleeperRange::default()
        }];
        let s = SupportModel::from_scenario(&t).unwrap();
        let l = layout(&s);
        let n = l.dofs;
        let (mut m, mut k, mut c) = (
            SymBanded::zeros(n, 6),
            SymBanded::zeros(n, 6),
            SymBanded::zeros(n, 6),
        );
        s.add_to(&l, &mut m, &mut k, &mut c);
        let tr = state(n, l.sleepers.len());
        let (mut ku, mut cv) = (vec![0.0; n], vec![0.0; n]);
        k.mul_vec(&tr.u, &mut ku);
        c.mul_vec(&tr.v, &mut cv);
        let zero = vec![0.0; n];
        let only_u = TrackState {
            v: zero.clone(),
            ..tr.clone()
        };
        let only_v = TrackState {
            u: zero,
            ..tr.clone()
        };
        for (i, sl) in l.sleepers.iter().enumerate() {
            let at = SupportPoint::Sleeper { index: i };
            for (st, kx) in [(&only_u, &ku), (&only_v, &cv)] {
                let Some(SupportForces::Sleeper {
                    pad_force_n,
                    ballast_force_n,
                    ..
                }) = s.forces_at(&l, st, at)
                else {
                    panic!("sleeper {i}");
                };
                let tol = 1e-6 * (pad_force_n.abs() + ballast_force_n.abs());
                assert!((kx[sl.dof] - (ballast_force_n - pad_force_n)).abs() <= tol);
                if let Some(w) = l.node_dofs[sl.node][0] {
                    assert!((kx[w] - pad_force_n).abs() <= tol);
                }
            }
            let own = (0.85..=1.55).contains(&sl.x_m);
            assert_eq!(m.get(sl.dof, sl.dof), if own { 90.0 } else { 150.0 });
        }
        assert_eq!(s.sleeper(&l, 1).unwrap().pad_stiffness_n_per_m, 120e6);
        assert_eq!(s.sleeper(&l, 0).unwrap().pad_stiffness_n_per_m, 200e6);
        assert!(l.sleepers.len() >= 4);
    }

    #[test]
    fn a_hanging_sleeper_has_no_linear_ballast_and_reports_the_solved_force() {
        let mut t = track(SupportKind::Discrete);
        t.support.sleepers = vec![SleeperRange {
            from_m: 1.5,
            to_m: 1.5,
            void_mm: Some(1.0),
            ..SleeperRange::default()
        }];
        let s = SupportModel::from_scenario(&t).unwrap();
        let l = layout(&s);
        let constraints: Vec<_> = s.constraints(&l).collect();
        assert_eq!(constraints.len(), 1);
        assert_eq!(
            (constraints[0].slot, constraints[0].dof),
            (2, l.sleepers[2].dof)
        );
        assert_eq!(constraints[0].law.gap_m, 1e-3);
        let mut k = SymBanded::zeros(l.dofs, 6);
        let (mut m, mut c) = (k.clone(), k.clone());
        s.add_to(&l, &mut m, &mut k, &mut c);
        let dof = l.sleepers[2].dof;
        assert_eq!(k.get(dof, dof), 200e6);
        assert_eq!(c.get(dof, dof), 50e3);
        let tr = state(l.dofs, l.sleepers.len());
        let Some(SupportForces::Sleeper {
            ballast_force_n, ..
        }) = s.forces_at(&l, &tr, SupportPoint::Sleeper { index: 2 })
        else {
            panic!()
        };
        assert_eq!(ballast_force_n, 2e3);
        // open: the sleeper follows the rail entirely; closed: shared with the ballast
        assert_eq!(s.sleeper_static_share(&l, 2, 1.0, false), 1.0);
        assert_eq!(
            s.sleeper_static_share(&l, 2, 2.46, true),
            2.46 * 200e6 / 246e6
        );
        assert_eq!(
            s.sleeper_static_share(&l, 1, 2.46, false),
            2.46 * 200e6 / 246e6
        );
    }

    #[test]
    fn sections_ramps_and_mixed_kinds_by_chainage() {
        let mut t = track(SupportKind::Continuous);
        t.length_m = 300.0;
        t.support.sections = vec![
            SupportSection {
                from_m: 100.0,
                to_m: 200.0,
                modulus_mpa: 30.0,
                damping_kns_per_m2: None,
                kind: None,
            },
            SupportSection {
                from_m: 250.0,
                to_m: 260.0,
                modulus_mpa: 0.0,
                damping_kns_per_m2: None,
                kind: Some(SupportKind::Discrete),
            },
        ];
        t.support.ramps = vec![SupportRamp {
            from_m: 200.0,
            to_m: 220.0,
            from_modulus_mpa: 30.0,
            to_modulus_mpa: 150.0,
            damping_kns_per_m2: None,
        }];
        let s = SupportModel::from_scenario(&t).unwrap();
        let k = |x: f64| s.foundation_at(x).map(|f| f.modulus_n_per_m2);
        assert_eq!(k(99.999), Some(62.3e6));
        assert_eq!(k(100.0), Some(30e6));
        assert_eq!(k(210.0), Some(90e6));
        assert_eq!(k(230.0), Some(62.3e6));
        assert_eq!(k(255.0), None);
        assert_eq!(s.softest_modulus_n_per_m2(), 30e6);
        // sleepers only in the discrete section
        let line = s.sleepers.as_ref().unwrap();
        let present: Vec<f64> = line
            .nodes()
            .zip(&line.props)
            .filter(|(_, p)| p.present)
            .map(|(n, _)| n as f64 * 0.1)
            .collect();
        assert!(present.len() == 16, "{present:?}");
        assert!(present.iter().all(|x| (250.0..260.0).contains(x)));
        // overlapping stretches are refused
        t.support.ramps[0].from_m = 190.0;
        let e = SupportModel::from_scenario(&t).unwrap_err().to_string();
        assert!(e.contains("overlapping"), "{e}");
    }
}
