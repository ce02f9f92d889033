//! The track's unknowns: where each DOF of the rail and its sleepers lives
//! ([`TrackLayout`], numbered node by node), and the rail element that
//! interpolates between the nodes. What the DOFs mean is the rail element's
//! ([`RailBeam`]); what the track's matrices hold is [`super::track`]'s.

use super::rail::{RailBeam, RailElement};
use crate::scenario::Boundary;

/// One sleeper of a discrete support.
#[derive(Clone, Debug)]
pub struct Sleeper {
    /// Rail node it supports.
    pub node: usize,
    /// Position along the track.
    pub x_m: f64,
    /// Its vertical DOF in the track system.
    pub dof: usize,
}

/// Where each unknown of the track lives, and the rail element that
/// interpolates between the nodes.
#[derive(Clone, Debug)]
pub struct TrackLayout {
    /// The rail's beam element (`track.rail.beam`).
    pub element: RailBeam,
    /// Element length.
    pub element_length_m: f64,
    /// Line node of node 0: 0 for a whole track; on a moving window
    /// (`solver.window`) the line node where the window starts, which grows by
    /// whole bays as the window travels.
    pub first_node: usize,
    /// Number of beam elements.
    pub elements: usize,
    /// Per node: DOF index of the deflection `w` and rotation `theta` (None where
    /// the boundary condition fixes it).
    pub node_dofs: Vec<[Option<usize>; 2]>,
    /// Sleepers (discrete support only), in track order.
    pub sleepers: Vec<Sleeper>,
    /// Total number of track DOFs.
    pub dofs: usize,
}

impl TrackLayout {
    /// Numbers the DOFs node by node (w, theta, then the sleeper under the node),
    /// which keeps the half-bandwidth at 3 (continuous) or 4 (discrete).
    pub fn new(
        element: RailBeam,
        length_m: f64,
        element_length_m: f64,
        boundary: Boundary,
        sleeper_nodes: &[usize],
    ) -> Self {
        let end = match boundary {
            Boundary::Pinned => [true, false],
            Boundary::Clamped => [true, true],
            Boundary::Free => [false, false],
        };
        Self::with_ends(element, length_m, element_length_m, end, end, sleeper_nodes)
    }

    /// Like [`Self::new`] with each end's fixed DOFs given (`[w, theta]`, true
    /// where fixed) for the first and the last node.
    pub fn with_ends(
        element: RailBeam,
        length_m: f64,
        element_length_m: f64,
        first_fixed: [bool; 2],
        last_fixed: [bool; 2],
        sleeper_nodes: &[usize],
    ) -> Self {
        let elements = (length_m / element_length_m).round() as usize;
        let mut node_dofs = Vec::with_capacity(elements + 1);
        let mut sleepers = Vec::with_capacity(sleeper_nodes.len());
        let mut next = 0usize;
        let mut sleeper_iter = sleeper_nodes.iter().peekable();
        for node in 0..=elements {
            let [fix_w, fix_theta] = if node == 0 {
                first_fixed
            } else if node == elements {
                last_fixed
            } else {
                [false, false]
            };
            let mut take = |fixed: bool| {
                if fixed {
                    None
                } else {
                    next += 1;
                    Some(next - 1)
                }
            };
            let w = take(fix_w);
            let theta = take(fix_theta);
            node_dofs.push([w, theta]);
            while sleeper_iter.peek() == Some(&&node) {
                sleeper_iter.next();
                sleepers.push(Sleeper {
                    node,
                    x_m: node as f64 * element_length_m,
                    dof: next,
                });
                next += 1;
            }
        }
        Self {
            element,
            element_length_m,
            first_node: 0,
            elements,
            node_dofs,
            sleepers,
            dofs: next,
        }
    }

    /// Length of the simulated rail (the whole track, or the window).
    pub fn length_m(&self) -> f64 {
        self.elements as f64 * self.element_length_m
    }

    /// Chainage of node 0: `first_node` element lengths.
    pub fn origin_m(&self) -> f64 {
        self.first_node as f64 * self.element_length_m
    }

    /// Chainage of node `i`.
    pub fn node_x_m(&self, i: usize) -> f64 {
        self.origin_m() + i as f64 * self.element_length_m
    }

    /// Whether chainage `x_m` lies on the simulated rail.
    pub fn covers(&self, x_m: f64) -> bool {
        let local = x_m - self.origin_m();
        (0.0..=self.length_m()).contains(&local)
    }

    /// Moves the layout `elements` elements along the line: node `i` becomes
    /// the rail at the chainage of node `i + elements` before (the DOF
    /// numbering is unchanged, the sleepers' chainages follow).
    pub fn advance(&mut self, elements: usize) {
        self.first_node += elements;
        let origin_m = self.origin_m();
        for s in &mut self.sleepers {
            s.x_m = origin_m + s.node as f64 * self.element_length_m;
        }
    }

    /// DOFs of element `e`: `[w_i, theta_i, w_i+1, theta_i+1]`.
    pub fn element_dofs(&self, e: usize) -> [Option<usize>; 4] {
        let [a, b] = self.node_dofs[e];
        let [c, d] = self.node_dofs[e + 1];
        [a, b, c, d]
    }

    /// Element holding position `x` and the local coordinate in it (clamped to the track).
    pub fn locate(&self, x_m: f64) -> (usize, f64) {
        let l = self.element_length_m;
        let x = x_m - self.origin_m();
        let e = ((x / l).floor().max(0.0) as usize).min(self.elements - 1);
        let local = (x - e as f64 * l).clamp(0.0, l);
        (e, local)
    }

    /// The element's load/interpolation vector at `x` (eq. 2): the DOFs and
    /// weights such that `w(x) = sum N_k u[dof_k]`; a unit downward force at `x`
    /// loads the same DOFs with the same weights.
    #[inline]
    pub fn interpolation(&self, x_m: f64) -> ([Option<usize>; 4], [f64; 4]) {
        let (e, local) = self.locate(x_m);
        (
            self.element_dofs(e),
            self.element.shape(local, self.element_length_m),
        )
    }

    /// Rail deflection at `x` from the track displacement vector `u`.
    pub fn rail_value_at(&self, u: &[f64], x_m: f64) -> f64 {
        let (dofs, n) = self.interpolation(x_m);
        dofs.iter()
            .zip(n)
            .map(|(d, w)| d.map_or(0.0, |i| u[i] * w))
            .sum()
    }

    /// Rail slope `dw/dx` at `x`.
    pub fn rail_slope_at(&self, u: &[f64], x_m: f64) -> f64 {
        let (e, local) = self.locate(x_m);
        let dofs = self.element_dofs(e);
        let n = self.element.slope(local, self.element_length_m);
        dofs.iter()
            .zip(n)
            .map(|(d, w)| d.map_or(0.0, |i| u[i] * w))
            .sum()
    }

    /// Rail slope `dw/dx` at node `i`, the mean of the two adjacent elements (for
    /// Euler-Bernoulli exactly the nodal rotation `theta`).
    pub fn node_slope(&self, u: &[f64], i: usize) -> f64 {
        self.node_mean(u, i, RailElement::slope)
    }

    /// Bending curvature `dtheta/dx` (Euler-Bernoulli: `d2w/dx2`) at node `i`, the
    /// mean of the two adjacent elements.
    pub fn node_curvature(&self, u: &[f64], i: usize) -> f64 {
        self.node_mean(u, i, RailElement::curvature)
    }

    /// Mean over the elements next to node `i` of the field whose weights at a local
    /// coordinate `field` gives.
    fn node_mean(&self, u: &[f64], i: usize, field: fn(&RailBeam, f64, f64) -> [f64; 4]) -> f64 {
        let l = self.element_length_m;
        let mut sum = 0.0;
        let mut count = 0.0;
        for (e, local) in [(i.wrapping_sub(1), l), (i, 0.0)] {
            if e < self.elements {
                let n = field(&self.element, local, l);
                sum += self
                    .element_dofs(e)
                    .iter()
                    .zip(n)
                    .map(|(d, w)| d.map_or(0.0, |k| u[k] * w))
                    .sum::<f64>();
                count += 1.0;
            }
        }
        sum / count
    }

    /// Nodal rail deflection of node `i` (0 where fixed).
    pub fn node_w(&self, u: &[f64], i: usize) -> f64 {
        self.node_dofs[i][0].map_or(0.0, |d| u[d])
    }

    /// Nodal rail rotation of node `i` (0 where fixed).
    pub fn node_theta(&self, u: &[f64], i: usize) -> f64 {
        self.node_dofs[i][1].map_or(0.0, |d| u[d])
    }

    /// Half-bandwidth of the assembled matrices.
    pub(crate) fn half_bandwidth(&self) -> usize {
        let mut b = 0;
        for e in 0..self.elements {
            let d: Vec<usize> = self.element_dofs(e).iter().flatten().copied().collect();
            if let (Some(lo), Some(hi)) = (d.iter().min(), d.iter().max()) {
                b = b.max(hi - lo);
            }
        }
        for s in &self.sleepers {
            if let Some(w) = self.node_dofs[s.node][0] {
                b = b.max(s.dof.abs_diff(w));
            }
        }
        b.max(1)
    }
}
