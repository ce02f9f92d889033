//! Stage 3 of a step, the corrector: with the forces of the condensed
//! solve, superpose and back-solve once, `u_t = L^-T (y* + sum_j y_j F_j)`,
//! `u_v = u_v* - K^_v^-1 E F`, and update the velocities and accelerations
//! by Newmark's relations, the constraints' forces and the wheels.

use multiversion::multiversion;
use nalgebra::DVector;

use super::condensed::Condensed;
use super::newmark::Newmark;
use super::step_failure::StepFailure;
use crate::linalg::banded::{BandedCholesky, flush_tiny};
use crate::linalg::spans::SpanMatrix;
use crate::model::Model;
use crate::model::support::Constraints;
use crate::state::{TrackState, VehicleMotion, WheelState};

/// The corrector's work buffers: the new displacements.
pub(super) struct Corrector {
    u_new: Vec<f64>,
    uv_new: DVector<f64>,
}

impl Corrector {
    /// Buffers for `n` track DOFs and `nv` vehicle DOFs.
    pub(super) fn new(n: usize, nv: usize) -> Self {
        Self {
            u_new: vec![0.0; n],
            uv_new: DVector::zeros(nv),
        }
    }

    /// The work vectors, for diagnostics.
    pub(super) fn work_vectors(&self) -> [&[f64]; 2] {
        [&self.u_new, self.uv_new.as_slice()]
    }

    /// The new track state from the predictor's `y_star` and the first `nc`
    /// forces of `sys`.
    pub(super) fn track(
        &mut self,
        chol: &BandedCholesky,
        nm: &Newmark,
        y_star: &[f64],
        sys: &Condensed,
        nc: usize,
        track: &mut TrackState,
    ) -> Result<(), StepFailure> {
        self.u_new.copy_from_slice(y_star);
        add_forces(sys, nc, &mut self.u_new, 1, 0);
        chol.backward(&mut self.u_new);
        self.update(nm, track)
    }

    /// The track's velocities and accelerations by Newmark's relations from
    /// the new displacements (after the backward solve), then those.
    pub(super) fn update(&self, nm: &Newmark, track: &mut TrackState) -> Result<(), StepFailure> {
        let n = self.u_new.len();
        // a NaN anywhere reaches every entry through the forward and backward
        // solves, so the two ends tell whether the whole vector is finite
        if !(self.u_new[0].is_finite() && self.u_new[n - 1].is_finite()) {
            return Err(StepFailure::NonFinite("the rail displacement"));
        }
        for (((u, v), a), &un) in track
            .u
            .iter_mut()
            .zip(track.v.iter_mut())
            .zip(track.a.iter_mut())
            .zip(&self.u_new)
        {
            newmark_dof(nm, un, u, v, a);
        }
        finite_acceleration(track)
    }

    /// [`Self::update`] of a batch lane from its new displacements, lane
    /// `lane` of the interleaved `u_new` (read in place, the same
    /// operations for each DOF; compiled for AVX2 too).
    pub(super) fn update_lane<const L: usize>(
        nm: &Newmark,
        u_new: &[[f64; L]],
        lane: usize,
        track: &mut TrackState,
    ) -> Result<(), StepFailure> {
        let n = track.u.len();
        if !(u_new[0][lane].is_finite() && u_new[n - 1][lane].is_finite()) {
            return Err(StepFailure::NonFinite("the rail displacement"));
        }
        let TrackState { u, v, a, .. } = track;
        update_rows_lane(nm, &u_new[..n], lane, u, v, a);
        finite_acceleration(track)
    }

    /// Stores the constraints' new forces of `sys` (after the `nw` wheels')
    /// in `track`, recording in `constraints` those that closed and opened.
    pub(super) fn constraints(
        sys: &Condensed,
        nw: usize,
        constraints: &mut Constraints,
        track: &mut TrackState,
    ) {
        for k in 0..constraints.len() {
            let slot = constraints.as_slice()[k].slot;
            let (was, now) = (track.constraint_force_n[slot], sys.f[nw + k]);
            constraints.record(was, now);
            track.constraint_force_n[slot] = now;
        }
    }

    /// The new vehicle state from the predictor's `uv_star` and the wheel
    /// forces of `sys` (`hv` is `K^_v^-1`, by its spans).
    pub(super) fn vehicle(
        &mut self,
        model: &Model,
        nm: &Newmark,
        hv: &SpanMatrix,
        uv_star: &DVector<f64>,
        sys: &Condensed,
        vehicle: &mut VehicleMotion,
    ) -> Result<(), StepFailure> {
        let veh = &model.vehicle;
        let nv = veh.dof_names.len();
        if nv == 0 {
            return Ok(());
        }
        self.uv_new.copy_from(uv_star);
        let forces = veh.wheels.iter().enumerate();
        let columns = forces.filter_map(|(j, w)| Some((-sys.f[j], w.dof?)));
        hv.add_columns(&mut self.uv_new, columns);
        for i in 0..nv {
            let un = self.uv_new[i];
            let an = nm.a0 * (un - vehicle.u[i]) - nm.a2 * vehicle.v[i] - nm.a3 * vehicle.a[i];
            vehicle.v[i] += nm.a6 * vehicle.a[i] + nm.a7 * an;
            vehicle.a[i] = an;
            vehicle.u[i] = un;
        }
        if !vehicle.a.iter().all(|x| x.is_finite()) {
            return Err(StepFailure::NonFinite("the vehicle acceleration"));
        }
        Ok(())
    }

    /// The wheels after the step: forces, rail under them (from the first
    /// `nc` forces of `sys`), positions of the wheels on `vehicle`, contact;
    /// a penetration beyond the limit fails the step.
    pub(super) fn wheels(
        model: &Model,
        sys: &Condensed,
        nc: usize,
        vehicle: &VehicleMotion,
        wheels: &mut [WheelState],
    ) -> Result<(), StepFailure> {
        let max_pen = model.solver.max_penetration_m;
        for (i, (w, wheel)) in wheels.iter_mut().zip(&model.vehicle.wheels).enumerate() {
            w.force_n = sys.f[i];
            w.rail_w_m = sys.w_star[i] + (0..nc).map(|j| sys.g[(i, j)] * sys.f[j]).sum::<f64>();
            match wheel.dof {
                Some(d) => {
                    w.wheel_z_m = vehicle.u[d];
                    w.penetration_m = sys.d[i];
                    w.in_contact = sys.d[i] > 0.0;
                    if sys.d[i] > max_pen {
                        return Err(StepFailure::Penetration {
                            wheel: wheel.name.clone(),
                            penetration_m: sys.d[i],
                        });
                    }
                }
                None => {
                    w.wheel_z_m = w.rail_w_m + w.irregularity_m;
                    w.penetration_m = 0.0;
                    w.in_contact = true;
                }
            }
        }
        Ok(())
    }
}

/// One DOF's Newmark update: acceleration and velocity from the new
/// displacement `un`, then the displacement.
#[inline(always)]
fn newmark_dof(nm: &Newmark, un: f64, u: &mut f64, v: &mut f64, a: &mut f64) {
    // flushed like the solves, so the far field stays exactly zero
    let an = flush_tiny(nm.a0 * (un - *u) - nm.a2 * *v - nm.a3 * *a);
    *v = flush_tiny(*v + (nm.a6 * *a + nm.a7 * an));
    *a = an;
    *u = un;
}

/// [`newmark_dof`] of every DOF, the new displacements lane `lane` of
/// `u_new`.
#[multiversion(targets("x86_64+avx2"))]
fn update_rows_lane<const L: usize>(
    nm: &Newmark,
    u_new: &[[f64; L]],
    lane: usize,
    u: &mut [f64],
    v: &mut [f64],
    a: &mut [f64],
) {
    let rows = u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut());
    for (((u, v), a), un) in rows.zip(u_new) {
        newmark_dof(nm, un[lane], u, v, a);
    }
}

/// Whether the new accelerations are finite (a NaN reaches both ends).
fn finite_acceleration(track: &TrackState) -> Result<(), StepFailure> {
    let n = track.a.len();
    if !(track.a[0].is_finite() && track.a[n - 1].is_finite()) {
        return Err(StepFailure::NonFinite("the track acceleration"));
    }
    Ok(())
}

/// Adds the first `nc` forces' loads of `sys`, `sum_j y_j F_j` (each over
/// the range its forward solve kept), to `out`, entry `i` at
/// `out[i * stride + lane]`: the right-hand side of the backward solve.
pub(super) fn add_forces(sys: &Condensed, nc: usize, out: &mut [f64], stride: usize, lane: usize) {
    for (j, lv) in sys.local.iter().enumerate().take(nc) {
        let fj = sys.f[j];
        let (start, values) = lv.range();
        if stride == 1 {
            for (a, b) in out[start..start + values.len()].iter_mut().zip(values) {
                *a += fj * b;
            }
        } else {
            for (k, b) in values.iter().enumerate() {
                out[(start + k) * stride + lane] += fj * b;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::banded::FLUSH_BELOW;

    /// Values across many orders of magnitude, some at the flush threshold,
    /// zeros of both signs.
    fn value(i: usize, seed: f64) -> f64 {
        match i % 7 {
            0 => 0.0,
            1 => -0.0,
            2 => FLUSH_BELOW * (1.0 + seed),
            _ => ((i as f64 + seed) * 1.7).sin() * 10f64.powi((i % 11) as i32 - 5),
        }
    }

    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    /// A batch lane's update, its new displacements read in place from the
    /// lanes, is the run's alone to the bit, whichever lane it is.
    #[test]
    fn lane_update_equals_the_update_alone_to_the_bit() {
        const L: usize = 4;
        let n = 50;
        let nm = Newmark::new(1e-4, 0.6, 0.3);
        let track = |seed: f64| TrackState {
            u: (0..n).map(|i| value(i, seed)).collect(),
            v: (0..n).map(|i| value(i + 3, seed) * 1e3).collect(),
            a: (0..n).map(|i| value(i + 5, seed) * 1e6).collect(),
            constraint_force_n: Vec::new(),
        };
        let u_new: Vec<[f64; L]> = (0..n)
            .map(|i| std::array::from_fn(|l| value(i + 1, l as f64) * 1.01))
            .collect();
        for lane in 0..L {
            let mut alone = track(lane as f64);
            let mut corrector = Corrector::new(n, 0);
            corrector.u_new = u_new.iter().map(|u| u[lane]).collect();
            corrector.update(&nm, &mut alone).unwrap();
            let mut in_lane = track(lane as f64);
            Corrector::update_lane(&nm, &u_new, lane, &mut in_lane).unwrap();
            assert_eq!(bits(&in_lane.u), bits(&alone.u), "lane {lane}: u");
            assert_eq!(bits(&in_lane.v), bits(&alone.v), "lane {lane}: v");
            assert_eq!(bits(&in_lane.a), bits(&alone.a), "lane {lane}: a");
        }
    }
}
