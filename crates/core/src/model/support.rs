//! Rail support: a continuous Winkler foundation (eq. 1, 3) or discrete
//! pad - sleeper - ballast supports at the sleeper spacing (Table 1).
//!
//! The support owns its force law: [`SupportModel::forces_at`] gives the
//! force it carries at a point for a track state (the log's probes call it),
//! [`SupportModel::add_to`] stamps the discrete springs, dampers and sleeper
//! masses into the track matrices, and [`SupportModel::foundation_at`] gives the
//! continuous foundation's modulus and damping, whose consistent matrix the
//! element assembly adds. A support that varies along the line changes these
//! methods, not their callers. Forces are positive in compression.

use super::track::TrackLayout;
use crate::linalg::banded::SymBanded;
use crate::scenario::{Support, SupportKind};

/// Support in SI units.
#[derive(Clone, Debug, PartialEq)]
pub enum SupportModel {
    /// Winkler foundation: modulus k (N/m per m of rail = Pa) and damping per m.
    Continuous {
        /// Support modulus k = b K_f (eq. 3).
        modulus_n_per_m2: f64,
        /// Viscous damping per m of rail.
        damping_ns_per_m2: f64,
        /// Stretches of line with their own foundation, in chainage order
        /// (`track.support.sections`); the fields above hold elsewhere.
        sections: Vec<FoundationSection>,
    },
    /// Sleepers at a spacing, each on a pad above and ballast below.
    Discrete {
        /// Sleeper spacing.
        spacing_m: f64,
        /// Position of the first sleeper.
        first_m: f64,
        /// Pad stiffness per rail seat.
        pad_stiffness_n_per_m: f64,
        /// Pad damping per rail seat.
        pad_damping_ns_per_m: f64,
        /// Sleeper mass per rail seat.
        sleeper_mass_kg: f64,
        /// Ballast stiffness per rail seat.
        ballast_stiffness_n_per_m: f64,
        /// Ballast damping per rail seat.
        ballast_damping_ns_per_m: f64,
    },
}

/// A continuous foundation's modulus and damping per metre of rail (eq. 1, 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foundation {
    /// Support modulus k = b K_f (N/m per m of rail = Pa, eq. 3).
    pub modulus_n_per_m2: f64,
    /// Viscous damping per m of rail (N s/m per m).
    pub damping_ns_per_m2: f64,
}

/// A stretch `from_m..to_m` of the line on its own continuous foundation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FoundationSection {
    /// Start chainage.
    pub from_m: f64,
    /// End chainage.
    pub to_m: f64,
    /// The foundation there.
    pub foundation: Foundation,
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
        /// Ballast force `k_b w_s + c_b dw_s/dt` (N).
        ballast_force_n: f64,
    },
}

impl SupportModel {
    /// Converts the scenario's support to SI.
    pub fn from_scenario(s: &Support) -> Self {
        match s.kind {
            SupportKind::Continuous => Self::Continuous {
                modulus_n_per_m2: s.modulus_mpa * 1e6,
                damping_ns_per_m2: s.damping_kns_per_m2 * 1e3,
                sections: s
                    .sections
                    .iter()
                    .map(|sec| FoundationSection {
                        from_m: sec.from_m,
                        to_m: sec.to_m,
                        foundation: Foundation {
                            modulus_n_per_m2: sec.modulus_mpa * 1e6,
                            damping_ns_per_m2: sec
                                .damping_kns_per_m2
                                .unwrap_or(s.damping_kns_per_m2)
                                * 1e3,
                        },
                    })
                    .collect(),
            },
            SupportKind::Discrete => Self::Discrete {
                spacing_m: s.sleeper_spacing_m,
                first_m: s.first_sleeper_m,
                pad_stiffness_n_per_m: s.pad_stiffness_mn_per_m * 1e6,
                pad_damping_ns_per_m: s.pad_damping_kns_per_m * 1e3,
                sleeper_mass_kg: s.sleeper_mass_kg,
                ballast_stiffness_n_per_m: s.ballast_stiffness_mn_per_m * 1e6,
                ballast_damping_ns_per_m: s.ballast_damping_kns_per_m * 1e3,
            },
        }
    }

    /// The support modulus a continuous foundation would need to match: the
    /// series stiffness of pad and ballast per sleeper spacing for discrete support
    /// ((200*46/246)/0.6 = 62.3 MPa with Table 1).
    pub fn equivalent_modulus_n_per_m2(&self) -> f64 {
        match self {
            Self::Continuous {
                modulus_n_per_m2, ..
            } => *modulus_n_per_m2,
            Self::Discrete {
                spacing_m,
                pad_stiffness_n_per_m: kp,
                ballast_stiffness_n_per_m: kb,
                ..
            } => kp * kb / (kp + kb) / spacing_m,
        }
    }

    /// Rail nodes carrying a sleeper, for a track of `elements` elements of length `l`.
    pub fn sleeper_nodes(&self, elements: usize, l: f64) -> Vec<usize> {
        match self {
            Self::Continuous { .. } => Vec::new(),
            Self::Discrete {
                spacing_m, first_m, ..
            } => {
                let step = (spacing_m / l).round() as usize;
                let first = (first_m / l).round() as usize;
                (first..=elements).step_by(step.max(1)).collect()
            }
        }
    }

    /// The continuous foundation's modulus and damping under the rail at
    /// chainage `x_m` (None for discrete support): that of the section holding
    /// `x_m` (a section holds `from_m <= x < to_m`), else the track's.
    pub fn foundation_at(&self, x_m: f64) -> Option<Foundation> {
        match self {
            Self::Continuous {
                modulus_n_per_m2,
                damping_ns_per_m2,
                sections,
            } => {
                let after = sections.partition_point(|sec| sec.from_m <= x_m);
                match after.checked_sub(1).map(|i| &sections[i]) {
                    Some(sec) if x_m < sec.to_m => Some(sec.foundation),
                    _ => Some(Foundation {
                        modulus_n_per_m2: *modulus_n_per_m2,
                        damping_ns_per_m2: *damping_ns_per_m2,
                    }),
                }
            }
            Self::Discrete { .. } => None,
        }
    }

    /// The softest foundation anywhere on the line (the equivalent modulus for
    /// discrete support): it decays slowest, so it sizes the moving window.
    pub fn softest_modulus_n_per_m2(&self) -> f64 {
        match self {
            Self::Continuous { sections, .. } => sections
                .iter()
                .map(|s| s.foundation.modulus_n_per_m2)
                .fold(self.equivalent_modulus_n_per_m2(), f64::min),
            Self::Discrete { .. } => self.equivalent_modulus_n_per_m2(),
        }
    }

    /// The point of this support that carries the rail at `x_m`: the
    /// foundation there, or the nearest sleeper (the first of two equally
    /// near); None for a discrete support without sleepers.
    pub fn point_near(&self, layout: &TrackLayout, x_m: f64) -> Option<SupportPoint> {
        match self {
            Self::Continuous { .. } => Some(SupportPoint::Foundation { x_m }),
            Self::Discrete { .. } => layout
                .sleepers
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1.x_m - x_m).abs().total_cmp(&(b.1.x_m - x_m).abs()))
                .map(|(index, _)| SupportPoint::Sleeper { index }),
        }
    }

    /// The force law: what the support carries at `at` for track displacements
    /// `u` and velocities `v` (eq. 1 for the foundation; pad and ballast
    /// springs and dampers in series for a sleeper). None if `at` is not a
    /// point of this kind of support.
    pub fn forces_at(
        &self,
        layout: &TrackLayout,
        u: &[f64],
        v: &[f64],
        at: SupportPoint,
    ) -> Option<SupportForces> {
        match (self, at) {
            (Self::Continuous { .. }, SupportPoint::Foundation { x_m }) => {
                let f = self.foundation_at(x_m)?;
                let (w, wv) = (layout.rail_value_at(u, x_m), layout.rail_value_at(v, x_m));
                Some(SupportForces::Foundation {
                    pressure_n_per_m: f.modulus_n_per_m2 * w + f.damping_ns_per_m2 * wv,
                })
            }
            (
                Self::Discrete {
                    pad_stiffness_n_per_m: kp,
                    pad_damping_ns_per_m: cp,
                    ballast_stiffness_n_per_m: kb,
                    ballast_damping_ns_per_m: cb,
                    ..
                },
                SupportPoint::Sleeper { index },
            ) => {
                let s = layout.sleepers.get(index)?;
                let (ws, vs) = (u[s.dof], v[s.dof]);
                let (wr, vr) = (layout.node_w(u, s.node), layout.node_w(v, s.node));
                Some(SupportForces::Sleeper {
                    sleeper_w_m: ws,
                    pad_force_n: kp * (wr - ws) + cp * (vr - vs),
                    ballast_force_n: kb * ws + cb * vs,
                })
            }
            _ => None,
        }
    }

    /// How sleeper `index` follows its rail seat statically: the sleeper's
    /// share `k_p r / (k_p + k_b)` of a rail-seat displacement or rate `r`
    /// (0 for continuous support, which has no sleepers).
    pub fn sleeper_static_share(&self, _index: usize, rail: f64) -> f64 {
        match self {
            Self::Continuous { .. } => 0.0,
            Self::Discrete {
                pad_stiffness_n_per_m: kp,
                ballast_stiffness_n_per_m: kb,
                ..
            } => rail * kp / (kp + kb),
        }
    }

    /// Stamps the discrete support into the track matrices: per sleeper its
    /// mass, the ballast from sleeper to ground and the pad from rail node to
    /// sleeper (skipped at a rail node the boundary fixes). Continuous support
    /// adds nothing here: its consistent matrix (eq. 3) is part of the element
    /// assembly, from [`Self::foundation_at`].
    pub fn add_to(
        &self,
        layout: &TrackLayout,
        mass: &mut SymBanded,
        stiffness: &mut SymBanded,
        damping: &mut SymBanded,
    ) {
        if let Self::Discrete {
            pad_stiffness_n_per_m,
            pad_damping_ns_per_m,
            sleeper_mass_kg,
            ballast_stiffness_n_per_m,
            ballast_damping_ns_per_m,
            ..
        } = self
        {
            for s in &layout.sleepers {
                mass.add(s.dof, s.dof, *sleeper_mass_kg);
                // ballast: sleeper to ground
                stiffness.add(s.dof, s.dof, *ballast_stiffness_n_per_m);
                damping.add(s.dof, s.dof, *ballast_damping_ns_per_m);
                // pad: rail node to sleeper (the rail node may be fixed by the boundary)
                stiffness.add(s.dof, s.dof, *pad_stiffness_n_per_m);
                damping.add(s.dof, s.dof, *pad_damping_ns_per_m);
                if let Some(w) = layout.node_dofs[s.node][0] {
                    stiffness.add(w, w, *pad_stiffness_n_per_m);
                    stiffness.add(w, s.dof, -pad_stiffness_n_per_m);
                    damping.add(w, w, *pad_damping_ns_per_m);
                    damping.add(w, s.dof, -pad_damping_ns_per_m);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rail::{EulerBernoulli, RailBeam};
    use crate::scenario::Boundary;

    fn discrete() -> SupportModel {
        SupportModel::Discrete {
            spacing_m: 0.6,
            first_m: 0.3,
            pad_stiffness_n_per_m: 200e6,
            pad_damping_ns_per_m: 50e3,
            sleeper_mass_kg: 150.0,
            ballast_stiffness_n_per_m: 46e6,
            ballast_damping_ns_per_m: 60e3,
        }
    }

    /// A UIC60-like Euler-Bernoulli rail (the element does not matter here).
    fn rail() -> RailBeam {
        RailBeam::EulerBernoulli(EulerBernoulli {
            ei_n_m2: 6.4e6,
            mass_kg_per_m: 60.3,
        })
    }

    fn layout(s: &SupportModel) -> TrackLayout {
        let nodes = s.sleeper_nodes(30, 0.1);
        TrackLayout::new(rail(), 3.0, 0.1, Boundary::Pinned, &nodes)
    }

    /// Some state with every DOF different.
    fn state(n: usize) -> (Vec<f64>, Vec<f64>) {
        let u = (0..n).map(|i| 1e-4 * ((i as f64) * 0.37).sin()).collect();
        let v = (0..n).map(|i| 1e-2 * ((i as f64) * 0.91).cos()).collect();
        (u, v)
    }

    #[test]
    fn sleeper_forces_are_pad_and_ballast_in_series() {
        let s = discrete();
        let l = layout(&s);
        let (u, v) = state(l.dofs);
        let (kp, cp, kb, cb) = (200e6, 50e3, 46e6, 60e3);
        for (i, sl) in l.sleepers.iter().enumerate() {
            let at = SupportPoint::Sleeper { index: i };
            let (ws, vs) = (u[sl.dof], v[sl.dof]);
            let (wr, vr) = (l.node_w(&u, sl.node), l.node_w(&v, sl.node));
            assert_eq!(
                s.forces_at(&l, &u, &v, at),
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
        assert_eq!(s.forces_at(&l, &u, &v, past), None);
        assert_eq!(
            s.forces_at(&l, &u, &v, SupportPoint::Foundation { x_m: 1.0 }),
            None
        );
    }

    #[test]
    fn foundation_pressure_is_k_w_plus_c_v() {
        let s = SupportModel::Continuous {
            modulus_n_per_m2: 62.3e6,
            damping_ns_per_m2: 30e3,
            sections: Vec::new(),
        };
        let l = layout(&s);
        assert!(l.sleepers.is_empty());
        let (u, v) = state(l.dofs);
        let at = s.point_near(&l, 1.234).unwrap();
        assert_eq!(at, SupportPoint::Foundation { x_m: 1.234 });
        let (w, wv) = (l.rail_value_at(&u, 1.234), l.rail_value_at(&v, 1.234));
        assert_eq!(
            s.forces_at(&l, &u, &v, at),
            Some(SupportForces::Foundation {
                pressure_n_per_m: 62.3e6 * w + 30e3 * wv
            })
        );
        assert_eq!(
            s.foundation_at(1.0),
            Some(Foundation {
                modulus_n_per_m2: 62.3e6,
                damping_ns_per_m2: 30e3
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
        // see one support.
        let s = discrete();
        let l = layout(&s);
        let n = l.dofs;
        let (mut m, mut k, mut c) = (
            SymBanded::zeros(n, 6),
            SymBanded::zeros(n, 6),
            SymBanded::zeros(n, 6),
        );
        s.add_to(&l, &mut m, &mut k, &mut c);
        let (u, v) = state(n);
        let (mut ku, mut cv) = (vec![0.0; n], vec![0.0; n]);
        k.mul_vec(&u, &mut ku);
        c.mul_vec(&v, &mut cv);
        let zero = vec![0.0; n];
        for (i, sl) in l.sleepers.iter().enumerate() {
            let at = SupportPoint::Sleeper { index: i };
            let Some(SupportForces::Sleeper {
                pad_force_n,
                ballast_force_n,
                ..
            }) = s.forces_at(&l, &u, &zero, at)
            else {
                panic!("sleeper {i}");
            };
            let tol = 1e-6 * (pad_force_n.abs() + ballast_force_n.abs());
            assert!((ku[sl.dof] - (ballast_force_n - pad_force_n)).abs() <= tol);
            if let Some(w) = l.node_dofs[sl.node][0] {
                assert!((ku[w] - pad_force_n).abs() <= tol);
            }
            let Some(SupportForces::Sleeper {
                pad_force_n,
                ballast_force_n,
                ..
            }) = s.forces_at(&l, &zero, &v, at)
            else {
                panic!("sleeper {i}");
            };
            let tol = 1e-6 * (pad_force_n.abs() + ballast_force_n.abs());
            assert!((cv[sl.dof] - (ballast_force_n - pad_force_n)).abs() <= tol);
            assert_eq!(m.get(sl.dof, sl.dof), 150.0);
        }
        assert!(l.sleepers.len() >= 4);
    }

    #[test]
    fn a_continuous_support_stamps_nothing_and_sleepers_follow_statically() {
        let s = SupportModel::Continuous {
            modulus_n_per_m2: 1e6,
            damping_ns_per_m2: 0.0,
            sections: Vec::new(),
        };
        let l = layout(&s);
        let mut k = SymBanded::zeros(l.dofs, 3);
        let (mut m, mut c) = (k.clone(), k.clone());
        s.add_to(&l, &mut m, &mut k, &mut c);
        assert!((0..l.dofs).all(|i| k.get(i, i) == 0.0 && m.get(i, i) == 0.0));
        assert_eq!(s.sleeper_static_share(0, 1.0), 0.0);
        assert_eq!(
            discrete().sleeper_static_share(0, 2.46),
            2.46 * 200e6 / 246e6
        );
    }

    #[test]
    fn sections_give_their_own_foundation_by_chainage() {
        let found = |k: f64| Foundation {
            modulus_n_per_m2: k,
            damping_ns_per_m2: 5.0,
        };
        let s = SupportModel::Continuous {
            modulus_n_per_m2: 60e6,
            damping_ns_per_m2: 5.0,
            sections: vec![
                FoundationSection {
                    from_m: 100.0,
                    to_m: 200.0,
                    foundation: found(30e6),
                },
                FoundationSection {
                    from_m: 200.0,
                    to_m: 250.0,
                    foundation: found(150e6),
                },
            ],
        };
        let k = |x: f64| s.foundation_at(x).unwrap().modulus_n_per_m2;
        assert_eq!(k(0.0), 60e6);
        assert_eq!(k(99.999), 60e6);
        assert_eq!(k(100.0), 30e6);
        assert_eq!(k(199.999), 30e6);
        assert_eq!(k(200.0), 150e6);
        assert_eq!(k(250.0), 60e6);
        assert_eq!(k(1e6), 60e6);
        assert_eq!(s.softest_modulus_n_per_m2(), 30e6);
    }
}
