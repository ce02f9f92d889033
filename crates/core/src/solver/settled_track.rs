//! The track after its ballast or its ground has settled: a settlement
//! profile turned into the track's new state for the dynamic model (issue
//! 32's loop: passage, ballast forces, settlement law, this, next passage).
//!
//! Coordinates are the dynamic model's: displacements down positive from
//! the initial unloaded state, whose voids are the scenario's. The track's
//! own weight (the rail's mass per metre, the sleepers' masses,
//! [`GRAVITY_M_PER_S2`]) preloads every bonded ballast contact there:
//! `P_i = k_b,i u_g,s,i` with `K u_g = M g` the linear static solve of the
//! initial track (its matrices as the dynamic model has them: a hanging
//! sleeper without ballast, carrying nothing, `P_i = 0`).
//!
//! A settlement lowers the ballast surface under line sleeper `i` by
//! `s_i >= 0` and the foundation's ground under line element `e` by
//! `s_e >= 0`, both counted from the initial track. The new equilibrium,
//! incremental from the initial one, is
//!
//! `K_0 u + sum_i (F_i(u) - P_i) e_i = K_f s`,
//! `F_i = max(0, P_i + k_b,i (u_s,i - v_i - s_i))`,
//!
//! with `K_0` the track's stiffness without the ballast of the sleepers that
//! have one (rail, pads, foundation, axial force), `v_i` sleeper `i`'s
//! initial void (0 if bonded), `e_i` its DOF, and `K_f s` the consistent
//! load of the foundation pressure `k s_e` on each element (the continuous
//! support stays a bilateral Winkler foundation: the rail follows the
//! ground, smoothed by the beam). The ballast is unilateral, solved by an
//! active set as the static start solves its voids (every contact open or
//! closed, flipped until each closed one is compressed and each open one
//! open; a repeated set flips only the worst; bounded rounds).
//!
//! The result, for the dynamic model of the next passage: the rail's
//! displacement per line node (the settled longitudinal level, an
//! irregularity lowering the rail top where positive), per sleeper its new
//! void (None where its ballast stays compressed; else the gap
//! `v_i + s_i - u_s,i - P_i / k_b,i` the sleeper must travel before its
//! ballast, relaxed of its preload, carries force again) and its new
//! preload. Zero settlement gives `u = 0` and the initial voids and
//! preloads to the bit. Left out: a fastening preload, the pads' and the
//! ballast's nonlinearity (both linear), and a foundation that lets go of
//! the rail (it stays bilateral, pulling the rail down where the ground
//! sinks faster than the beam follows). Each step of a loop settles the
//! initial track by the whole settlement so far: the preloads are a memory
//! no scenario written from the result holds.

use std::collections::HashSet;

use crate::linalg::banded::{BandedCholesky, SymBanded};
use crate::model::WholeTrack;
use crate::model::rail::RailElement;

/// The acceleration of gravity the track's own weight is computed with (m/s^2).
pub const GRAVITY_M_PER_S2: f64 = 9.81;

/// How far (m) a contact may be on the wrong side of its state before the
/// active set flips it: a picometre, far below a settlement and above the
/// solves' rounding.
const ACTIVE_SET_TOLERANCE_M: f64 = 1e-12;

/// Most active-set rounds (plus ten per ballast contact).
const MAX_ACTIVE_SET_ROUNDS: usize = 100;

/// Why a settled track could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettleError {
    /// The track stiffness (with the contacts of a round) is not positive definite.
    #[error(
        "the track stiffness is not positive definite ({0}); a rail whose ballast has all let go, without foundation or fixed ends, does this"
    )]
    Track(String),
    /// A settlement list of the wrong length.
    #[error(
        "settlement.{field} has {len} values: expected {expected} (one per line {per}) or none"
    )]
    Length {
        /// `sleeper_m` or `element_m`.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The line's sleepers or elements.
        expected: usize,
        /// `sleeper` or `element`.
        per: &'static str,
    },
    /// A settlement that is negative or not finite.
    #[error("settlement.{field}[{index}] = {value}: expected a finite settlement >= 0 m")]
    Value {
        /// `sleeper_m` or `element_m`.
        field: &'static str,
        /// Its index.
        index: usize,
        /// Its value (m).
        value: f64,
    },
    /// A bonded sleeper whose ballast pulls it down under the track's own
    /// weight: the initial track is no unilateral equilibrium.
    #[error(
        "the bonded sleeper at {x_m} m is in tension under the track's own weight (ballast force {force_n:.3e} N): the initial track is not an equilibrium of unilateral ballast"
    )]
    Tension {
        /// Its chainage (m).
        x_m: f64,
        /// Its ballast force (N, negative).
        force_n: f64,
    },
    /// The active set found no state in its bound.
    #[error("the {contacts} ballast contacts did not settle open or closed in {rounds} rounds")]
    ActiveSet {
        /// Ballast contacts.
        contacts: usize,
        /// Rounds tried.
        rounds: usize,
    },
}

/// How far the ground under the track has settled since the initial track
/// (m, down positive, each `>= 0`). An empty list is no settlement.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settlement {
    /// The ballast surface under each line sleeper (`SleeperLine::props`
    /// order, the whole track's `layout.sleepers`); ignored under a missing
    /// sleeper or one without ballast.
    pub sleeper_m: Vec<f64>,
    /// The foundation's ground under each line element; ignored where no
    /// foundation carries the rail.
    pub element_m: Vec<f64>,
}

impl Settlement {
    /// No settlement, as full lists for `track`.
    pub fn zero(track: &WholeTrack) -> Self {
        Self {
            sleeper_m: vec![0.0; track.layout.sleepers.len()],
            element_m: vec![0.0; track.layout.elements],
        }
    }

    /// Sleeper `i`'s settlement (0 from an empty list).
    fn sleeper(&self, i: usize) -> f64 {
        self.sleeper_m.get(i).copied().unwrap_or(0.0)
    }

    /// Checks the lengths and the values against `track`.
    fn check(&self, track: &WholeTrack) -> Result<(), SettleError> {
        for (field, list, expected, per) in [
            (
                "sleeper_m",
                &self.sleeper_m,
                track.layout.sleepers.len(),
                "sleeper",
            ),
            (
                "element_m",
                &self.element_m,
                track.layout.elements,
                "element",
            ),
        ] {
            if !list.is_empty() && list.len() != expected {
                return Err(SettleError::Length {
                    field,
                    len: list.len(),
                    expected,
                    per,
                });
            }
            if let Some((index, &value)) = list
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(SettleError::Value {
                    field,
                    index,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// A present sleeper with ballast: one unilateral contact.
#[derive(Clone, Copy, Debug, PartialEq)]
struct BallastContact {
    /// Its line sleeper.
    sleeper: usize,
    /// Its DOF.
    dof: usize,
    /// Ballast stiffness `k_b` (N/m).
    stiffness_n_per_m: f64,
    /// The initial void (None: bonded, its spring in the track matrix).
    void_m: Option<f64>,
    /// The initial preload under the track's own weight (N; 0 over a void).
    preload_n: f64,
}

impl BallastContact {
    /// The ballast force `P + k_b (u_s - v - s)` for the sleeper at `w_m`
    /// over a ballast settled by `s_m` (negative: it would pull).
    fn trial_force_n(&self, w_m: f64, s_m: f64) -> f64 {
        self.preload_n + self.stiffness_n_per_m * ((w_m - self.void_m.unwrap_or(0.0)) - s_m)
    }
}

/// The initial whole track under its own weight: what every settled state
/// is counted from (built once, settled at each step of a degradation loop
/// with the settlement so far).
#[derive(Clone, Debug)]
pub struct PreloadedTrack {
    track: WholeTrack,
    contacts: Vec<BallastContact>,
    /// Per line sleeper, the initial preload (N).
    preload_n: Vec<f64>,
}

/// The settled track for the dynamic model, per line node and per line sleeper.
#[derive(Clone, Debug, PartialEq)]
pub struct SettledTrack {
    /// Chainage of each line node (m).
    pub node_x_m: Vec<f64>,
    /// The rail's displacement at each line node (m, down positive; 0 where
    /// the boundary fixes it): the settled longitudinal level.
    pub rail_w_m: Vec<f64>,
    /// Chainage of each line sleeper (m).
    pub sleeper_x_m: Vec<f64>,
    /// Each sleeper's displacement (m, down positive).
    pub sleeper_w_m: Vec<f64>,
    /// Each sleeper's void as the scenario had it.
    pub initial_void_m: Vec<Option<f64>>,
    /// Each sleeper's void for the dynamic model: None where its ballast is
    /// compressed, else the gap before it carries force (m). Sleepers without
    /// a ballast contact keep their initial value.
    pub void_m: Vec<Option<f64>>,
    /// Each sleeper's ballast force under the track's own weight (N), the
    /// new preload (0 where open or without ballast).
    pub ballast_force_n: Vec<f64>,
    /// Active-set rounds used (1: the initial state held).
    pub rounds: usize,
}

impl PreloadedTrack {
    /// The initial `track` under its own weight: its ballast contacts and
    /// their preloads.
    pub fn new(track: &WholeTrack) -> Result<Self, SettleError> {
        let layout = &track.layout;
        let n = layout.dofs;
        // gravity on every rail deflection and every present sleeper (a
        // missing one rests on its own ballast, apart from the rail)
        let mut g = vec![0.0; n];
        for w in layout.node_dofs.iter().filter_map(|d| d[0]) {
            g[w] = GRAVITY_M_PER_S2;
        }
        let mut contacts = Vec::new();
        for (i, s) in layout.sleepers.iter().enumerate() {
            let Some(p) = track.support.sleeper(layout, i).filter(|p| p.present) else {
                continue;
            };
            g[s.dof] = GRAVITY_M_PER_S2;
            if p.ballast_stiffness_n_per_m > 0.0 {
                contacts.push(BallastContact {
                    sleeper: i,
                    dof: s.dof,
                    stiffness_n_per_m: p.ballast_stiffness_n_per_m,
                    void_m: p.void_m,
                    preload_n: 0.0,
                });
            }
        }
        // the consistent mass times a uniform g: the weight as consistent loads
        let mut u = vec![0.0; n];
        track.matrices.mass.mul_vec(&g, &mut u);
        let chol = BandedCholesky::factor(&track.matrices.stiffness)
            .map_err(|e| SettleError::Track(e.to_string()))?;
        chol.solve(&mut u);
        let mut preload_n = vec![0.0; layout.sleepers.len()];
        for c in contacts.iter_mut().filter(|c| c.void_m.is_none()) {
            let f = c.stiffness_n_per_m * u[c.dof];
            if f < 0.0 {
                return Err(SettleError::Tension {
                    x_m: layout.sleepers[c.sleeper].x_m,
                    force_n: f,
                });
            }
            c.preload_n = f;
            preload_n[c.sleeper] = f;
        }
        Ok(Self {
            track: track.clone(),
            contacts,
            preload_n,
        })
    }

    /// The initial whole track.
    pub fn track(&self) -> &WholeTrack {
        &self.track
    }

    /// Each line sleeper's initial ballast force under the track's own
    /// weight (N; 0 over a void or without ballast).
    pub fn preload_n(&self) -> &[f64] {
        &self.preload_n
    }

    /// The track after `settlement` (counted from the initial track).
    pub fn settle(&self, settlement: &Settlement) -> Result<SettledTrack, SettleError> {
        settlement.check(&self.track)?;
        let ground = self.ground_load(settlement);
        // every contact starts as the initial track has it: bonded closed,
        // hanging open (so no settlement is solved in one round, exactly)
        let mut closed: Vec<bool> = self.contacts.iter().map(|c| c.void_m.is_none()).collect();
        let rounds = MAX_ACTIVE_SET_ROUNDS + 10 * self.contacts.len();
        let mut seen = HashSet::new();
        for round in 1..=rounds {
            let u = self.solve_with(&closed, &ground, settlement)?;
            seen.insert(closed.clone());
            // how far each contact is on the wrong side (0: right side)
            let wrong: Vec<f64> = self
                .contacts
                .iter()
                .zip(&closed)
                .map(|(c, &is_closed)| {
                    let d = c.trial_force_n(u[c.dof], settlement.sleeper(c.sleeper))
                        / c.stiffness_n_per_m;
                    match is_closed {
                        true if d < -ACTIVE_SET_TOLERANCE_M => -d,
                        false if d > ACTIVE_SET_TOLERANCE_M => d,
                        _ => 0.0,
                    }
                })
                .collect();
            if wrong.iter().all(|&w| w == 0.0) {
                return Ok(self.finish(&u, &closed, settlement, round));
            }
            let all: Vec<bool> = closed
                .iter()
                .zip(&wrong)
                .map(|(&c, &w)| c != (w > 0.0))
                .collect();
            if seen.contains(&all) {
                let worst = (0..wrong.len())
                    .max_by(|&a, &b| wrong[a].total_cmp(&wrong[b]))
                    .unwrap_or(0);
                closed[worst] = !closed[worst];
            } else {
                closed = all;
            }
        }
        Err(SettleError::ActiveSet {
            contacts: self.contacts.len(),
            rounds,
        })
    }

    /// `K_f s`: the consistent load of the foundation pressure `k s_e` of each
    /// settled element (the modulus under its middle, as the assembly has it).
    fn ground_load(&self, settlement: &Settlement) -> Vec<f64> {
        let layout = &self.track.layout;
        let l = layout.element_length_m;
        let mut load = vec![0.0; layout.dofs];
        for (e, &s) in settlement.element_m.iter().enumerate() {
            let middle_m = layout.origin_m() + (e as f64 + 0.5) * l;
            let Some(f) = self
                .track
                .support
                .foundation_at(middle_m)
                .filter(|_| s != 0.0)
            else {
                continue;
            };
            let kf = layout.element.foundation(f.modulus_n_per_m2, l);
            // the ground's field on the element: w = s at both nodes, no rotation
            for (a, dof) in layout.element_dofs(e).iter().enumerate() {
                if let Some(i) = dof {
                    load[*i] += s * (kf[a][0] + kf[a][2]);
                }
            }
        }
        load
    }

    /// The displacements with the contacts closed as `closed`: a closed one
    /// is its spring `k_b (u_s - v - s)` (already in the matrix if bonded), an
    /// open one gives its preload back as a load.
    fn solve_with(
        &self,
        closed: &[bool],
        ground: &[f64],
        settlement: &Settlement,
    ) -> Result<Vec<f64>, SettleError> {
        let mut k: SymBanded = self.track.matrices.stiffness.clone();
        let mut u = ground.to_vec();
        for (c, &is_closed) in self.contacts.iter().zip(closed) {
            let kb = c.stiffness_n_per_m;
            match (c.void_m, is_closed) {
                (None, true) => u[c.dof] += kb * settlement.sleeper(c.sleeper),
                (None, false) => {
                    k.add(c.dof, c.dof, -kb);
                    u[c.dof] += c.preload_n;
                }
                (Some(v), true) => {
                    k.add(c.dof, c.dof, kb);
                    u[c.dof] += kb * (v + settlement.sleeper(c.sleeper));
                }
                (Some(_), false) => {}
            }
        }
        let chol = BandedCholesky::factor(&k).map_err(|e| SettleError::Track(e.to_string()))?;
        chol.solve(&mut u);
        Ok(u)
    }

    /// The settled track from the solved displacements `u`.
    fn finish(
        &self,
        u: &[f64],
        closed: &[bool],
        settlement: &Settlement,
        rounds: usize,
    ) -> SettledTrack {
        let layout = &self.track.layout;
        let sleepers = &layout.sleepers;
        let initial_void_m: Vec<Option<f64>> = (0..sleepers.len())
            .map(|i| self.track.support.sleeper(layout, i).and_then(|p| p.void_m))
            .collect();
        let mut void_m = initial_void_m.clone();
        let mut ballast_force_n = vec![0.0; sleepers.len()];
        for (c, &is_closed) in self.contacts.iter().zip(closed) {
            let s = settlement.sleeper(c.sleeper);
            let w = u[c.dof];
            let f = c.trial_force_n(w, s);
            if is_closed && f > 0.0 {
                ballast_force_n[c.sleeper] = f;
                void_m[c.sleeper] = None;
            } else {
                let v = c.void_m.unwrap_or(0.0);
                let gap = (v + s) - w - c.preload_n / c.stiffness_n_per_m;
                void_m[c.sleeper] = Some(gap.max(0.0));
            }
        }
        SettledTrack {
            node_x_m: (0..=layout.elements).map(|i| layout.node_x_m(i)).collect(),
            rail_w_m: (0..=layout.elements).map(|i| layout.node_w(u, i)).collect(),
            sleeper_x_m: sleepers.iter().map(|s| s.x_m).collect(),
            sleeper_w_m: sleepers.iter().map(|s| u[s.dof]).collect(),
            initial_void_m,
            void_m,
            ballast_force_n,
            rounds,
        }
    }
}

impl SettledTrack {
    /// Whether any sleeper's void differs from the initial track's.
    pub fn voids_changed(&self) -> bool {
        self.void_m
            .iter()
            .zip(&self.initial_void_m)
            .any(|(now, was)| now.map(f64::to_bits) != was.map(f64::to_bits))
    }

    /// Every line sleeper's void as the rows `(chainage_m, void_mm)` of a
    /// `track.support.voids_csv` (None: its ballast is bonded), which sets
    /// them after all other sleeper data.
    pub fn void_rows_mm(&self) -> Vec<(f64, Option<f64>)> {
        self.sleeper_x_m
            .iter()
            .zip(&self.void_m)
            .map(|(&x, v)| (x, v.map(|v| v * 1e3)))
            .collect()
    }

    /// The settled level as the rows `(x_m, r_mm)` of a `measured`
    /// irregularity, one per line node (positive lowers the rail top).
    pub fn level_rows_mm(&self) -> Vec<(f64, f64)> {
        self.node_x_m
            .iter()
            .zip(&self.rail_w_m)
            .map(|(&x, &w)| (x, w * 1e3))
            .collect()
    }
}

/// The initial `track` settled by `settlement` ([`PreloadedTrack::settle`];
/// a loop of many steps builds the [`PreloadedTrack`] once).
pub fn settled_track(
    track: &WholeTrack,
    settlement: &Settlement,
) -> Result<SettledTrack, SettleError> {
    PreloadedTrack::new(track)?.settle(settlement)
}
