//! The track as a finite-element system: the rail beam (eq. 2-6, 22) on its
//! supports, assembled into banded `M`, `C`, `K` (eq. 8, 24). The beam theory is
//! the layout's [`RailBeam`](super::rail::RailBeam); everything here goes through [`RailElement`].

use super::layout::TrackLayout;
use super::rail::{ElementMatrix, RailElement, RailProperties};
use super::support::SupportModel;
use crate::linalg::banded::SymBanded;

/// Assembled track matrices.
#[derive(Clone, Debug)]
pub struct TrackMatrices {
    /// Mass (eq. 6 + sleeper masses).
    pub mass: SymBanded,
    /// Stiffness `K_B + K_F + K_G` (eq. 24) or, discrete, `K_B + K_G` + pads and ballast.
    pub stiffness: SymBanded,
    /// Damping: Rayleigh on the rail (eq. 7) + support dampers.
    pub damping: SymBanded,
}

/// Adds a 4x4 element matrix at DOFs that may be fixed (None entries are skipped).
pub(crate) fn add_element(m: &mut SymBanded, dofs: &[Option<usize>; 4], ke: &ElementMatrix) {
    for a in 0..4 {
        let Some(i) = dofs[a] else { continue };
        for b in 0..=a {
            let Some(j) = dofs[b] else { continue };
            m.add(i, j, ke[a][b]);
        }
    }
}

/// Assembles `M`, `C`, `K` of the rail on its support.
///
/// Rayleigh damping (eq. 7) is applied to the rail itself: `alpha M_R + beta K_R`
/// with `K_R = K_B + K_F` for continuous support and `K_B` for discrete support
/// (whose pads and ballast carry their own dampers); the geometric stiffness is
/// left out of `C` so the axial force does not change the damping.
pub fn assemble(
    layout: &TrackLayout,
    rail: &RailProperties,
    support: &SupportModel,
) -> TrackMatrices {
    let n = layout.dofs;
    let hb = layout.half_bandwidth();
    let mut mass = SymBanded::zeros(n, hb);
    let mut stiffness = SymBanded::zeros(n, hb);
    let mut damping = SymBanded::zeros(n, hb);
    let l = layout.element_length_m;
    let element = &layout.element;
    let me = element.mass(l);
    let kb_rail = element.bending_stiffness(l);
    let kg = element.geometric_stiffness(rail.axial_force_n, l);
    let (alpha, beta) = (rail.rayleigh_alpha_per_s, rail.rayleigh_beta_s);
    for e in 0..layout.elements {
        let dofs = layout.element_dofs(e);
        // the foundation and the joints under the element's middle (eq. 3)
        let middle_m = layout.origin_m() + (e as f64 + 0.5) * l;
        let factor = rail.joints.bending_factor_at(middle_m);
        let kb = if factor == 1.0 {
            kb_rail
        } else {
            element.bending_stiffness_with_factor(factor, l)
        };
        let (kf, cf) = match support.foundation_at(middle_m) {
            Some(f) => (
                Some(element.foundation(f.modulus_n_per_m2, l)),
                Some(element.foundation(f.damping_ns_per_m2, l)),
            ),
            None => (None, None),
        };
        let mut k_rail = kb;
        if let Some(kf) = &kf {
            for a in 0..4 {
                for b in 0..4 {
                    k_rail[a][b] += kf[a][b];
                }
            }
        }
        let mut k_total = k_rail;
        let mut c = [[0.0; 4]; 4];
        for a in 0..4 {
            for b in 0..4 {
                k_total[a][b] += kg[a][b];
                c[a][b] =
                    alpha * me[a][b] + beta * k_rail[a][b] + cf.as_ref().map_or(0.0, |cf| cf[a][b]);
            }
        }
        add_element(&mut mass, &dofs, &me);
        add_element(&mut stiffness, &dofs, &k_total);
        add_element(&mut damping, &dofs, &c);
    }
    support.add_to(layout, &mut mass, &mut stiffness, &mut damping);
    TrackMatrices {
        mass,
        stiffness,
        damping,
    }
}
