//! Helpers shared by the core crate's integration tests (each test file
//! uses some of them).

use nalgebra::{DMatrix, SymmetricEigen};
use railvti_core::SummaryObserver;
use railvti_core::WheelState;
use railvti_core::solver::RunStatus;
use railvti_core::{Model, Scenario, simulate};
use railvti_core::{Observer, ObserverError, StepView};

/// Records every wheel at every step.
#[derive(Default)]
pub(crate) struct Wheels(pub Vec<Vec<WheelState>>);

impl Observer for Wheels {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), ObserverError> {
        self.0.push(view.wheels.to_vec());
        Ok(())
    }
}

/// Every wheel at every step of a complete run of `model`.
pub(crate) fn wheel_history(model: &Model) -> Vec<Vec<WheelState>> {
    let mut w = Wheels::default();
    let outcome = simulate(model, &mut [&mut w], None).unwrap();
    assert_eq!(outcome.status.label(), "complete");
    w.0
}

/// Peaks of a complete run: max rail deflection (mm), max contact force (kN).
pub(crate) fn peaks(s: &Scenario) -> (f64, f64) {
    let model = Model::build(s).unwrap();
    let mut summary = SummaryObserver::new();
    let out = simulate(&model, &mut [&mut summary], None).unwrap();
    assert_eq!(out.status, RunStatus::Complete);
    (
        summary.summary.max_rail_deflection_mm,
        summary.summary.max_contact_force_kn,
    )
}

/// The eigenproblem `K x = w^2 M x` of the assembled track as a symmetric
/// one, `L^-1 K L^-T` with `M = L L^T`: its eigen decomposition and `L^-1`.
pub(crate) fn track_modes(model: &Model) -> (SymmetricEigen<f64, nalgebra::Dyn>, DMatrix<f64>) {
    let m = model.track.mass.to_dense();
    let k = model.track.stiffness.to_dense();
    let l_inv = m.cholesky().unwrap().l().try_inverse().unwrap();
    let a: DMatrix<f64> = &l_inv * k * l_inv.transpose();
    (SymmetricEigen::new((&a + a.transpose()) * 0.5), l_inv)
}

/// The `count` lowest natural frequencies of the track (rad/s).
pub(crate) fn lowest_omegas(model: &Model, count: usize) -> Vec<f64> {
    let mut ev: Vec<f64> = track_modes(model)
        .0
        .eigenvalues
        .iter()
        .map(|x| x.sqrt())
        .collect();
    ev.sort_by(|a, b| a.total_cmp(b));
    ev.truncate(count);
    ev
}
