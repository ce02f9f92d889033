//! The load cycles one passage puts on the support, as the settlement laws
//! count them (Varandas et al. 2014: one cycle per axle): for every support
//! point of the line and every wheel, the largest force the point carries
//! while that wheel is the nearest to it.
//!
//! Support points are the line's sleepers on discrete support (the ballast
//! force under each, compression positive) and the line's elements on
//! continuous support (the foundation's force over the element, its
//! pressure at the middle times the element's length). A wheel's turn at a
//! point runs from the middle between it and the wheel ahead to the middle
//! between it and the wheel behind, so the bogie's two peaks are two cycles
//! even where the force between them does not fall to zero.
//!
//! Memory is O(points x wheels); a step touches the points the simulated
//! rail covers (on a moving window, O(window)), with one merge walk over
//! points and wheels, both in chainage order.

use crate::model::Model;
use crate::model::rail::RailElement;
use crate::model::support::{SupportForces, SupportPoint};
use crate::observer::{Observer, ObserverError, StepView};

/// The cycles of one passage, per support point and wheel.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleAmplitudes {
    /// Chainage of each support point: a sleeper, or an element's middle (m).
    pub x_m: Vec<f64>,
    /// Per point, per wheel (from the front): the largest force while that
    /// wheel was the nearest, at least 0 (N).
    pub force_n: Vec<Vec<f64>>,
}

impl CycleAmplitudes {
    /// The wheels' cycles at point `i`, in the order they occur (the front
    /// wheel first).
    pub fn cycles_n(&self, i: usize) -> &[f64] {
        &self.force_n[i]
    }
}

/// Where the observer reads the support.
#[derive(Clone, Debug)]
enum Points {
    /// Line sleeper nodes, ascending.
    Sleepers(Vec<usize>),
    /// Every line element, with its foundation's modulus and damping at its
    /// middle (N/m^2, N s/m^2; None where sleepers carry the rail), looked
    /// up once rather than every step.
    Elements(Vec<Option<(f64, f64)>>),
}

/// Keeps the [`CycleAmplitudes`] of a run.
#[derive(Clone, Debug)]
pub struct CycleAmplitudeObserver {
    amplitudes: CycleAmplitudes,
    points: Points,
    element_length_m: f64,
    /// The wheels' positions this step, in chainage order (rear first), and
    /// their indices from the front.
    by_x: Vec<(f64, usize)>,
}

impl CycleAmplitudeObserver {
    /// Observer of a run of `model`.
    pub fn new(model: &Model) -> Self {
        let t = &model.scenario.track;
        let l = t.element_length_m;
        let line_elements = (t.length_m / l).round() as usize;
        let wheels = model.vehicle.wheels.len();
        let (points, x_m): (Points, Vec<f64>) = if model.support.is_discrete() {
            let nodes = model.support.sleeper_nodes(line_elements);
            let x = nodes.iter().map(|&n| n as f64 * l).collect();
            (Points::Sleepers(nodes), x)
        } else {
            let x: Vec<f64> = (0..line_elements).map(|e| (e as f64 + 0.5) * l).collect();
            let foundation = x
                .iter()
                .map(|&x| {
                    model
                        .support
                        .foundation_at(x)
                        .map(|f| (f.modulus_n_per_m2, f.damping_ns_per_m2))
                })
                .collect();
            (Points::Elements(foundation), x)
        };
        Self {
            amplitudes: CycleAmplitudes {
                force_n: vec![vec![0.0; wheels]; x_m.len()],
                x_m,
            },
            points,
            element_length_m: l,
            by_x: Vec::with_capacity(wheels),
        }
    }

    /// The cycles so far.
    pub fn amplitudes(&self) -> &CycleAmplitudes {
        &self.amplitudes
    }

    /// The cycles, taking them.
    pub fn into_amplitudes(self) -> CycleAmplitudes {
        self.amplitudes
    }

    /// Takes step `v`.
    pub fn observe_step(&mut self, v: &StepView<'_>) {
        if v.wheels.is_empty() {
            return;
        }
        self.by_x.clear();
        self.by_x
            .extend(v.wheels.iter().enumerate().map(|(j, w)| (w.x_m, j)));
        self.by_x.sort_by(|a, b| a.0.total_cmp(&b.0));
        let layout = v.layout;
        let support = &v.model.support;
        // the merge walk: `k` is the nearest wheel of the current point
        let mut k = 0;
        let mut take = |x_m: f64, point: usize, force_n: f64, by_x: &[(f64, usize)]| {
            while k + 1 < by_x.len() && (by_x[k + 1].0 - x_m).abs() < (by_x[k].0 - x_m).abs() {
                k += 1;
            }
            let slot = &mut self.amplitudes.force_n[point][by_x[k].1];
            if force_n > *slot {
                *slot = force_n;
            }
        };
        match &self.points {
            Points::Sleepers(nodes) => {
                for (index, s) in layout.sleepers.iter().enumerate() {
                    let Ok(point) = nodes.binary_search(&(layout.first_node + s.node)) else {
                        continue;
                    };
                    let at = SupportPoint::Sleeper { index };
                    if let Some(SupportForces::Sleeper {
                        ballast_force_n, ..
                    }) = support.forces_at(layout, v.track, at)
                    {
                        take(
                            self.amplitudes.x_m[point],
                            point,
                            ballast_force_n,
                            &self.by_x,
                        );
                    }
                }
            }
            Points::Elements(foundation) => {
                // the pressure at each element's middle, `k w + c dw/dt`,
                // with the element's shape functions there (eq. 2)
                let l = self.element_length_m;
                let shape = layout.element.shape(0.5 * l, l);
                let (u, rate) = (&v.track.u, &v.track.v);
                let last = self.amplitudes.x_m.len();
                for e in 0..layout.elements {
                    let point = layout.first_node + e;
                    if point >= last {
                        break;
                    }
                    let Some((k, c)) = foundation[point] else {
                        continue;
                    };
                    let (mut w, mut wv) = (0.0, 0.0);
                    for (d, n) in layout.element_dofs(e).iter().zip(shape) {
                        if let Some(i) = d {
                            w += u[*i] * n;
                            wv += rate[*i] * n;
                        }
                    }
                    let x_m = self.amplitudes.x_m[point];
                    take(x_m, point, (k * w + c * wv) * l, &self.by_x);
                }
            }
        }
    }
}

impl Observer for CycleAmplitudeObserver {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        self.observe_step(view);
        Ok(())
    }
}
