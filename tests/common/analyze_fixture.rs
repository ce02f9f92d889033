//! Synthetic railvti logs for the analyze tests and benchmark: the channels,
//! encodings and metadata records of a real log (issue 3), with peaks planted
//! at known steps so a test can check what analyze finds.
#![allow(dead_code)] // shared with crates/bench/benches/analyze.rs, which uses a part

use std::collections::BTreeMap;
use std::io::Cursor;

use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use railvti::Scenario;
use railvti::scenario::Irregularity;
use serde_json::json;

/// The wheels of the half car, and their distances behind the leading wheel.
pub(crate) const WHEELS: [(&str, f64); 4] = [
    ("car1.wheel1", 0.0),
    ("car1.wheel2", 2.5),
    ("car1.wheel3", 17.5),
    ("car1.wheel4", 20.0),
];
/// Vehicle speed, m/s (160 km/h).
pub(crate) const SPEED_M_S: f64 = 160.0 / 3.6;
/// Leading wheel at t = 0.
pub(crate) const START_M: f64 = 25.5;
/// The probe.
pub(crate) const PROBE: (&str, f64) = ("mid_track", 19.5);

/// What to write.
#[derive(Clone, Debug)]
pub(crate) struct FixtureRun {
    /// Scenario: support modulus.
    pub modulus_mpa: f64,
    /// Scenario: target axle load.
    pub axle_load_t: f64,
    /// Scenario: V-dip depth (0: no irregularity).
    pub depth_mm: f64,
    /// Time steps (messages per per-step channel).
    pub steps: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// The planted maximum rail deflection (under wheel 2 at step `peak_step`), mm.
    pub peak_w_mm: f64,
    /// Write `railvti.summary` at the end.
    pub with_summary: bool,
    /// Write `railvti.scenario` at the start.
    pub with_scenario: bool,
    /// Write `/contact/wheel_rail`.
    pub with_contact: bool,
    /// Chunk size of the writer, bytes.
    pub chunk_size: u64,
    /// Rail nodes in `/rail/deflection`.
    pub nodes: usize,
    /// `/rail/deflection` every this many steps.
    pub deflection_every: usize,
    /// `/foxglove/scene` (and the non-JSON `/extra/raw`) every this many steps.
    pub scene_every: usize,
}

impl Default for FixtureRun {
    fn default() -> Self {
        Self {
            modulus_mpa: 62.3,
            axle_load_t: 20.0,
            depth_mm: 0.0,
            steps: 200,
            dt_s: 1e-3,
            peak_w_mm: 1.6,
            with_summary: true,
            with_scenario: true,
            with_contact: true,
            chunk_size: 64 * 1024,
            nodes: 79,
            deflection_every: 10,
            scene_every: 20,
        }
    }
}

/// The values planted in a fixture.
#[derive(Clone, Debug)]
pub(crate) struct Planted {
    /// Static wheel load, kN.
    pub static_wheel_load_kn: f64,
    /// Step of the maximum contact force and rail deflection (wheel 2).
    pub peak_step: usize,
    /// Maximum contact force, kN.
    pub max_force_kn: f64,
    /// First step out of contact of wheel 3 (5 steps), force 0.
    pub loss_step: usize,
    /// Step of the probe's maximum pad force.
    pub pad_step: usize,
    /// The probe's maximum pad force, kN.
    pub max_pad_kn: f64,
    /// Step of the carbody's largest bounce acceleration (-0.8 m/s^2).
    pub carbody_step: usize,
    /// Axial force, kN (compression, negative).
    pub axial_kn: f64,
}

impl FixtureRun {
    /// The planted values.
    pub(crate) fn planted(&self) -> Planted {
        let w0 = self.axle_load_t * 1000.0 * 9.81 / 2.0;
        Planted {
            static_wheel_load_kn: w0 / 1e3,
            peak_step: self.steps * 6 / 10,
            max_force_kn: 1.35 * w0 / 1e3,
            loss_step: self.steps * 4 / 10,
            pad_step: self.steps * 3 / 4,
            max_pad_kn: 0.9 * w0 / 1e3,
            carbody_step: self.steps * 45 / 100,
            axial_kn: -509.0,
        }
    }

    /// Time of a step.
    pub(crate) fn t(&self, step: usize) -> f64 {
        step as f64 * self.dt_s
    }

    /// Position of wheel `k` at a step.
    pub(crate) fn wheel_x(&self, k: usize, step: usize) -> f64 {
        START_M + SPEED_M_S * self.t(step) - WHEELS[k].1
    }

    /// The scenario, as the real program flattens it.
    pub(crate) fn scenario(&self) -> Scenario {
        let mut s = Scenario {
            name: format!(
                "M{}-L{}-D{}",
                self.modulus_mpa, self.axle_load_t, self.depth_mm
            ),
            ..Scenario::default()
        };
        s.track.support.modulus_mpa = self.modulus_mpa;
        s.vehicle.car.target_axle_load_t = Some(self.axle_load_t);
        if self.depth_mm > 0.0 {
            s.irregularity = vec![Irregularity::VDip {
                x_m: 30.0,
                depth_mm: self.depth_mm,
                length_m: 1.0,
            }];
        }
        s
    }

    /// Writes the log.
    pub(crate) fn write(&self) -> Vec<u8> {
        let p = self.planted();
        let w0 = p.static_wheel_load_kn * 1e3;
        let peak_w = self.peak_w_mm / 1e3;
        let opts = WriteOptions::new()
            .chunk_size(Some(self.chunk_size))
            .profile("railvti");
        let mut w = Writer::with_options(Cursor::new(Vec::new()), opts).expect("writer");
        if self.with_scenario {
            let metadata: BTreeMap<String, String> =
                self.scenario().flatten().into_iter().collect();
            w.write_metadata(&Metadata {
                name: "railvti.scenario".into(),
                metadata,
            })
            .expect("metadata");
        }
        let run: BTreeMap<String, String> = [
            ("program".to_string(), "railvti".to_string()),
            ("version".to_string(), "0.1.0".to_string()),
        ]
        .into_iter()
        .collect();
        w.write_metadata(&Metadata {
            name: "railvti.run".into(),
            metadata: run,
        })
        .expect("metadata");

        let mut channel = |topic: &str, schema: &str, encoding: &str| {
            let sid = w
                .add_schema(schema, "jsonschema", br#"{"type":"object"}"#)
                .expect("schema");
            w.add_channel(sid, topic, encoding, &BTreeMap::new())
                .expect("channel")
        };
        let vehicle = channel("/vehicle/state", "railvti.VehicleState", "json");
        let contact = channel("/contact/wheel_rail", "railvti.WheelRailContact", "json");
        let axial = channel("/rail/axial_force", "railvti.AxialForce", "json");
        let deflection = channel("/rail/deflection", "railvti.RailDeflection", "json");
        let probes = channel("/track/probes", "railvti.TrackProbes", "json");
        let solver = channel("/solver/step", "railvti.SolverStep", "json");
        let scene = channel("/foxglove/scene", "foxglove.SceneUpdate", "json");
        let raw = channel("/extra/raw", "some.Proto", "protobuf");

        let mut seq = 0u32;
        let mut put = |w: &mut Writer<Cursor<Vec<u8>>>, ch: u16, t: f64, data: &[u8]| {
            seq += 1;
            let ns = (t * 1e9).round() as u64;
            w.write_to_known_channel(
                &MessageHeader {
                    channel_id: ch,
                    sequence: seq,
                    log_time: ns,
                    publish_time: ns,
                },
                data,
            )
            .expect("message");
        };
        put(&mut w, axial, 0.0, json!({"timestamp": {"sec": 0, "nsec": 0}, "t_s": 0.0, "step": 0, "force_n": p.axial_kn * 1e3,
            "origin": "temperature_change", "temperature_change_c": 30.0, "sign_convention": "tension positive"}).to_string().as_bytes());
        let mut separations = 0;
        for i in 0..self.steps {
            let t = self.t(i);
            let front = START_M + SPEED_M_S * t;
            let s = |phase: f64| (0.05 * i as f64 + phase).sin();
            // Vehicle: cars[].bodies[] with accelerations (railvti.VehicleState).
            let ts = json!({"sec": (t as u64), "nsec": ((t.fract() * 1e9).round() as u64)});
            let carbody_acc = if i == p.carbody_step {
                -0.8
            } else {
                0.1 * s(0.3)
            };
            let centre = front - 10.0;
            let bodies: Vec<_> = [("car1.carbody", centre, carbody_acc), ("car1.bogie1", front - 1.25, 0.3 * s(1.0)), ("car1.bogie2", front - 18.75, 0.3 * s(2.0))]
                .iter()
                .map(|(n, x, a)| {
                    json!({"name": n, "x_m": x, "bounce_m": 0.01 + 1e-4 * s(0.1), "bounce_m_per_s": 1e-3 * s(0.2), "bounce_m_per_s2": a,
                        "pitch_rad": 1e-5, "pitch_rad_per_s": 1e-4, "pitch_rad_per_s2": 0.01 * s(0.7)})
                })
                .collect();
            let cars = json!([{"car": "car1", "x_m": front, "bodies": bodies}]);
            put(
                &mut w,
                vehicle,
                t,
                json!({"timestamp": ts, "t_s": t, "step": i, "cars": cars})
                    .to_string()
                    .as_bytes(),
            );
            // Contact: forces, rail deflection under the wheels, contact loss.
            if self.with_contact {
                let mut wheels = Vec::new();
                for (k, (name, _)) in WHEELS.iter().enumerate() {
                    let lost = k == 2 && (p.loss_step..p.loss_step + 5).contains(&i);
                    if lost && i == p.loss_step {
                        separations += 1;
                    }
                    let force = if i == 0 {
                        w0
                    } else if lost {
                        0.0
                    } else if k == 1 && i == p.peak_step {
                        p.max_force_kn * 1e3
                    } else {
                        w0 * (1.0 + 0.02 * s(k as f64))
                    };
                    let rail_w = if k == 1 && i == p.peak_step {
                        peak_w
                    } else {
                        0.5 * peak_w * (1.0 + 0.01 * s(k as f64))
                    };
                    wheels.push(json!({
                        "wheel": name, "x_m": self.wheel_x(k, i), "force_n": force, "penetration_m": 1e-4,
                        "rail_w_m": rail_w, "irregularity_m": 0.0, "wheel_z_m": rail_w, "in_contact": !lost
                    }));
                }
                put(
                    &mut w,
                    contact,
                    t,
                    json!({"timestamp": ts, "t_s": t, "step": i, "wheels": wheels})
                        .to_string()
                        .as_bytes(),
                );
            }
            // Probe: displacement, velocity, acceleration, support forces.
            let pad = if i == p.pad_step {
                p.max_pad_kn * 1e3
            } else {
                0.4 * w0 * (1.0 + 0.01 * s(0.5))
            };
            let probe = json!({"name": PROBE.0, "x_m": PROBE.1, "displacement_m": 0.3 * peak_w * (1.0 + 0.1 * s(0.2)),
                "velocity_m_per_s": 0.01 * s(1.5), "acceleration_m_per_s2": 2.0 * s(2.5), "sleeper_x_m": 19.2,
                "sleeper_displacement_m": 0.2 * peak_w, "pad_force_n": pad, "ballast_force_n": 0.8 * pad});
            put(
                &mut w,
                probes,
                t,
                json!({"timestamp": ts, "t_s": t, "step": i, "probes": [probe]})
                    .to_string()
                    .as_bytes(),
            );
            let solver_step = json!({"timestamp": ts, "t_s": t, "step": i, "front_x_m": front, "newton_iterations": 2,
                "newton_residual_n": 1e-9, "separations": separations, "wheels_in_contact": 4});
            put(&mut w, solver, t, solver_step.to_string().as_bytes());
            if i % self.deflection_every == 0 {
                let length = 39.0;
                let xs: Vec<f64> = (0..self.nodes)
                    .map(|j| length * j as f64 / (self.nodes - 1) as f64)
                    .collect();
                let ws: Vec<f64> = xs
                    .iter()
                    .map(|x| 0.4 * peak_w * (-((x - front) / 3.0).powi(2)).exp())
                    .collect();
                put(&mut w, deflection, t, json!({"timestamp": ts, "t_s": t, "step": i, "x_m": xs, "w_m": ws, "theta_rad": vec![0.0; xs.len()]}).to_string().as_bytes());
            }
            if i % self.scene_every == 0 {
                put(&mut w, scene, t, json!({"entities": [{"id": "rail", "frame_id": "track", "lines": [{"points": [{"x": 0, "y": 0, "z": 0}]}]}]}).to_string().as_bytes());
                put(&mut w, raw, t, &[0xde, 0xad, 0xbe, 0xef]);
            }
        }
        if self.with_summary {
            let max_w = self.peak_w_mm;
            let summary: BTreeMap<String, String> = [
                ("name", self.scenario().name),
                ("status", "complete".into()),
                ("max_rail_deflection_mm", max_w.to_string()),
                ("max_contact_force_kn", p.max_force_kn.to_string()),
                ("static_wheel_load_kn", p.static_wheel_load_kn.to_string()),
                ("axle_load_t", self.axle_load_t.to_string()),
                ("separations", separations.to_string()),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
            w.write_metadata(&Metadata {
                name: "railvti.summary".into(),
                metadata: summary,
            })
            .expect("metadata");
        }
        w.finish().expect("finish");
        w.into_inner().into_inner()
    }

    /// The size of a paper-baseline run: 160 km/h over 9.5 m at dt = 5e-5 s,
    /// a 39 m rail of 0.1 m elements, deflection at 500 Hz, scene at 100 Hz.
    pub(crate) fn paper_baseline_size() -> Self {
        Self {
            steps: 4275,
            dt_s: 5e-5,
            nodes: 391,
            deflection_every: 40,
            scene_every: 200,
            chunk_size: 1 << 20,
            ..Self::default()
        }
    }

    /// Messages written (all channels).
    pub(crate) fn message_count(&self) -> usize {
        let per_step = if self.with_contact { 4 } else { 3 };
        1 + self.steps * per_step
            + self.steps.div_ceil(self.deflection_every)
            + 2 * self.steps.div_ceil(self.scene_every)
    }
}
