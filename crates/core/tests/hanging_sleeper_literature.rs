//! A hanging sleeper beside the published result (issue 14).
//!
//! Lundqvist and Dahlberg (2005), "Load impact on railway track due to
//! unsupported sleepers", Proc. IMechE Part F 219(2): "one single hanging
//! sleeper with a 1 mm gap between sleeper and ballast can cause the
//! sleeper/ballast contact force at the sleeper adjacent to the hanging one
//! to increase by 70 %" and "an increase in speed will give higher contact
//! forces between the sleepers and the ballast" (abstract, TRID 01003989).
//! Their track and vehicle parameters were not available here, so this test
//! uses Table 1 of the source paper (ballast 46 MN/m per rail seat) and a
//! stiffer ballast (120 MN/m), and checks what the published result says
//! that does not depend on them: the neighbours take tens of per cent more
//! force, more for a deeper void and at a higher speed. docs/model.md puts the
//! numbers beside the published 70 % and explains the difference.

use railvti_core::model::Model;
use railvti_core::scenario::{Scenario, SleeperRange, SupportKind};
use railvti_core::solver::{RunStatus, simulate};
use railvti_core::{EnvelopeObserver, LineEnvelope};

/// Chainage of the hanging sleeper (sleepers at 0.3 + 0.6 k m).
const VOID_X_M: f64 = 35.1;

/// The Table 1 car over a 60 m discrete track, every wheel passing the
/// sleeper at [`VOID_X_M`], which hangs over `void_mm` (None: bonded).
fn scenario(void_mm: Option<f64>, speed_kmh: f64, ballast_mn_per_m: f64) -> Scenario {
    let mut s = Scenario::default();
    s.track.length_m = 60.0;
    s.track.support.kind = SupportKind::Discrete;
    s.track.support.ballast_stiffness_mn_per_m = ballast_mn_per_m;
    s.probes.clear();
    s.vehicle.speed_kmh = speed_kmh;
    s.vehicle.start_m = 28.0;
    s.vehicle.end_m = 42.0;
    if let Some(v) = void_mm {
        s.track.support.sleepers = vec![SleeperRange {
            from_m: VOID_X_M,
            to_m: VOID_X_M,
            void_mm: Some(v),
            ..SleeperRange::default()
        }];
    }
    s
}

fn envelope(s: &Scenario) -> LineEnvelope {
    let model = Model::build(s).unwrap();
    let mut e = EnvelopeObserver::new(&model, s.support_step_m());
    let out = simulate(&model, &mut [&mut e], None).unwrap();
    assert_eq!(out.status, RunStatus::Complete);
    e.envelope
}

/// The larger of the two neighbours' largest ballast forces, and the hanging
/// sleeper's own (N).
fn neighbour_and_own(e: &LineEnvelope) -> (f64, f64) {
    let at = |x: f64| {
        let j = e
            .sleeper_x_m
            .iter()
            .position(|s| (s - x).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no sleeper at {x} m"));
        e.max_ballast_force_n[j]
    };
    (at(VOID_X_M - 0.6).max(at(VOID_X_M + 0.6)), at(VOID_X_M))
}

/// The neighbours' force increase over the bonded sleeper (fraction), and
/// the hanging sleeper's largest force over its bonded value.
fn increase(void_mm: f64, speed_kmh: f64, ballast: f64) -> (f64, f64) {
    let (n0, own0) = neighbour_and_own(&envelope(&scenario(None, speed_kmh, ballast)));
    let (n, own) = neighbour_and_own(&envelope(&scenario(Some(void_mm), speed_kmh, ballast)));
    (n / n0 - 1.0, own / own0)
}

#[test]
fn a_hanging_sleeper_loads_its_neighbours_as_published() {
    let mut rows = Vec::new();
    for (void_mm, speed, ballast) in [
        (0.5, 160.0, 46.0),
        (1.0, 160.0, 46.0),
        (2.0, 160.0, 46.0),
        (1.0, 80.0, 120.0),
        (1.0, 250.0, 120.0),
    ] {
        let (up, own) = increase(void_mm, speed, ballast);
        eprintln!(
            "void {void_mm} mm, {speed} km/h, ballast {ballast} MN/m: neighbour +{:.1} %, hanging sleeper {:.1} % of its bonded force",
            100.0 * up,
            100.0 * own
        );
        rows.push(up);
    }
    // tens of per cent more on the neighbours (published: +70 % at 1 mm)
    for (i, up) in rows.iter().enumerate() {
        assert!((0.1..1.5).contains(up), "case {i}: +{:.1} %", 100.0 * up);
    }
    // deeper voids load the neighbours more (Table 1 ballast, 160 km/h) ...
    assert!(rows[0] < rows[1] && rows[1] < rows[2], "{rows:?}");
    // ... and so does a higher speed (published: "an increase in speed will
    // give higher contact forces between the sleepers and the ballast")
    assert!(rows[3] < rows[4], "{rows:?}");
}
