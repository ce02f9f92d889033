//! The MCAP log: round trip against the in-memory run, schemas, file-level
//! content, the committed sample, overwrite protection, divergence, SIGINT,
//! SIGKILL + `recover`, and bounded memory.
//!
//! The sample log is made with [`SAMPLE_ARGS`] (see `docs/mcap.md`):
//! `railvti simulate samples/paper-baseline.toml -o samples/paper-baseline.mcap --force <SAMPLE_ARGS>`.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::Path;
use std::process::{Child, Stdio};

use railvti::ObserverError;
use railvti::log::Rates;
use railvti::log::channels::envelope::PART_BINS;
use railvti::log::messages::{
    AxialForce, LineEnvelope, RailDeflection, SolverStep, TrackProbes, VehicleState,
    WheelRailContact,
};
use railvti::log::metadata::{RECOVERY, RUN, SCENARIO, SCENARIO_GIVEN, SCENARIO_RESOLVED, SUMMARY};
use railvti::log::scene::SceneUpdate;
use railvti::log::schemas::*;
use railvti::log::{
    LogOptions, LogStatus, McapObserver, OutputSettings, ScenarioSource, read_info, read_messages,
};
use railvti::{Model, Observer, Scenario, StepView, simulate};

use crate::common::schema_subset;

/// Overrides that make the committed sample log (under 2 MB).
const SAMPLE_ARGS: &[&str] = &[
    "--set",
    "output.vehicle_every_n_steps=4",
    "--set",
    "output.contact_every_n_steps=2",
    "--set",
    "output.probes_every_n_steps=2",
    "--set",
    "output.solver_every_n_steps=10",
    "--set",
    "output.deflection_rate_hz=250",
];
const SAMPLE: &str = "samples/paper-baseline.mcap";
const SAMPLE_SCENARIO: &str = "samples/paper-baseline.toml";

use crate::common::run::{command as bin, railvti, s, temp_dir, text};

/// Every message of a file: (topic, log_time, JSON).
fn all_messages(path: &Path) -> Vec<(String, u64, serde_json::Value)> {
    let bytes = fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (
                m.channel.topic.clone(),
                m.log_time,
                serde_json::from_slice(&m.data).unwrap(),
            )
        })
        .collect()
}

fn messages<T: serde::de::DeserializeOwned>(path: &Path, topic: &str) -> Vec<T> {
    read_messages::<T>(path, topic)
        .unwrap()
        .map(|m| m.unwrap().1)
        .collect()
}

/// What the run looked like in memory, recorded beside the log.
#[derive(Default)]
struct Recorder {
    steps: Vec<usize>,
    t_s: Vec<f64>,
    forces_n: Vec<Vec<f64>>,
    rail_w_m: Vec<Vec<f64>>,
    vehicle_u: Vec<Vec<f64>>,
    probe_w_m: Vec<f64>,
    newton_iterations: Vec<usize>,
    deflection: Vec<(usize, Vec<f64>)>,
    deflection_every: usize,
}

impl Observer for Recorder {
    fn observe(&mut self, v: &StepView<'_>) -> Result<(), ObserverError> {
        self.steps.push(v.step);
        self.t_s.push(v.t_s);
        self.forces_n
            .push(v.wheels.iter().map(|w| w.force_n).collect());
        self.rail_w_m
            .push(v.wheels.iter().map(|w| w.rail_w_m).collect());
        self.vehicle_u.push(v.vehicle.u.iter().copied().collect());
        let x = v.model.scenario.probes[0].x_m;
        self.probe_w_m
            .push(v.model.layout.rail_value_at(&v.track.u, x));
        self.newton_iterations.push(v.newton_iterations);
        if v.step.is_multiple_of(self.deflection_every) {
            let l = &v.model.layout;
            let w = (0..l.node_dofs.len())
                .map(|i| l.node_w(&v.track.u, i))
                .collect();
            self.deflection.push((v.step, w));
        }
        Ok(())
    }
}

fn short_scenario() -> Scenario {
    let mut sc = Scenario::default();
    sc.vehicle.end_m = sc.vehicle.start_m + 1.0;
    sc.irregularity = vec![railvti::scenario::Irregularity::VDip {
        x_m: sc.vehicle.start_m + 0.6,
        depth_mm: 0.5,
        length_m: 1.0,
    }];
    sc.output = OutputSettings {
        contact_every_n_steps: 1,
        vehicle_every_n_steps: 2,
        probes_every_n_steps: 3,
        deflection_rate_hz: 1000.0,
        ..OutputSettings::default()
    }
    .to_table();
    sc
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-14 * a.abs().max(b.abs())
}

#[test]
fn round_trip_every_channel_matches_the_in_memory_run() {
    let dir = temp_dir("mcap", "roundtrip");
    let path = dir.join("run.mcap");
    let model = Model::build(&short_scenario()).unwrap();
    let output = OutputSettings::of(&model.scenario, "<test>").unwrap();
    let rates = Rates::new(&output, model.dt_s);
    let mut rec = Recorder {
        deflection_every: rates.deflection,
        ..Recorder::default()
    };
    let sink = BufWriter::new(File::create(&path).unwrap());
    let mut log = McapObserver::new(
        sink,
        &path,
        &model,
        &ScenarioSource::default(),
        &LogOptions::default(),
    )
    .unwrap();
    let outcome = simulate(&model, &mut [&mut rec, &mut log], None).unwrap();
    let summary = log.summary().clone();
    drop(log.into_inner().unwrap().into_inner().unwrap());
    assert_eq!(outcome.steps, model.steps);
    let n = model.steps + 1;
    let expect = |every: usize| (0..n).filter(|s| s % every == 0).count();

    // contact, every step: counts, first/last values, peak
    let contact: Vec<WheelRailContact> = messages(&path, WHEEL_RAIL);
    assert_eq!(contact.len(), expect(rates.contact));
    for (m, i) in [(&contact[0], 0), (contact.last().unwrap(), n - 1)] {
        assert_eq!(m.step as usize, rec.steps[i]);
        assert!(close(m.t_s, rec.t_s[i]));
        for (j, w) in m.wheels.iter().enumerate() {
            assert!(
                close(w.force_n, rec.forces_n[i][j]),
                "{} vs {}",
                w.force_n,
                rec.forces_n[i][j]
            );
            assert!(close(w.rail_w_m, rec.rail_w_m[i][j]));
        }
    }
    let peak_file = contact
        .iter()
        .flat_map(|m| m.wheels.iter().map(|w| w.force_n))
        .fold(f64::MIN, f64::max);
    let peak_mem = rec
        .forces_n
        .iter()
        .flatten()
        .copied()
        .fold(f64::MIN, f64::max);
    assert!(close(peak_file, peak_mem));
    assert!(
        close(peak_file / 1e3, summary.max_contact_force_kn),
        "{peak_file} vs {}",
        summary.max_contact_force_kn
    );
    assert_eq!(contact[0].wheels.len(), 4);
    assert_eq!(contact[0].wheels[0].wheel, "car1.wheel1");

    // vehicle, every 2nd step: every DOF in dof_names order, by body
    let vehicle: Vec<VehicleState> = messages(&path, VEHICLE_STATE);
    assert_eq!(vehicle.len(), expect(rates.vehicle));
    let names = &model.vehicle.dof_names;
    for m in [&vehicle[0], vehicle.last().unwrap()] {
        let i = m.step as usize;
        let mut got = BTreeMap::new();
        for b in &m.cars[0].bodies {
            got.insert(format!("{}.bounce_m", b.name), b.bounce_m);
            if let Some(p) = b.pitch_rad {
                got.insert(format!("{}.pitch_rad", b.name), p);
            }
        }
        assert_eq!(got.len(), names.len());
        for (d, name) in names.iter().enumerate() {
            assert!(close(got[name], rec.vehicle_u[i][d]), "{name}");
        }
    }
    let peak_file = vehicle
        .iter()
        .map(|m| m.cars[0].bodies[0].bounce_m)
        .fold(f64::MIN, f64::max);
    let peak_mem = rec
        .vehicle_u
        .iter()
        .step_by(rates.vehicle)
        .map(|u| u[0])
        .fold(f64::MIN, f64::max);
    assert!(close(peak_file, peak_mem));

    // probes, every 3rd step
    let probes: Vec<TrackProbes> = messages(&path, TRACK_PROBES);
    assert_eq!(probes.len(), expect(rates.probes));
    let last = probes.last().unwrap();
    assert!(close(
        last.probes[0].displacement_m,
        rec.probe_w_m[last.step as usize]
    ));
    assert!(
        last.probes[0].foundation_pressure_n_per_m.is_some()
            && last.probes[0].pad_force_n.is_none()
    );

    // solver, every step
    let solver: Vec<SolverStep> = messages(&path, SOLVER_STEP);
    assert_eq!(solver.len(), expect(rates.solver));
    let iters: usize = solver.iter().map(|m| m.newton_iterations as usize).sum();
    assert_eq!(iters, rec.newton_iterations.iter().sum::<usize>());

    // deflection profile at its rate, whole arrays
    let defl: Vec<RailDeflection> = messages(&path, RAIL_DEFLECTION);
    assert_eq!(defl.len(), rec.deflection.len());
    for (m, (step, w)) in defl.iter().zip(&rec.deflection) {
        assert_eq!(m.step as usize, *step);
        assert_eq!(m.x_m.len(), w.len());
        assert!(m.w_m.iter().zip(w).all(|(a, b)| close(*a, *b)));
    }
    assert!((defl[0].x_m[3] - 0.3).abs() < 1e-12);

    // axial force once, scene at its rate
    let axial: Vec<AxialForce> = messages(&path, AXIAL_FORCE);
    assert_eq!(axial.len(), 1);
    assert_eq!(axial[0].sign_convention, "tension positive");
    let scene: Vec<SceneUpdate> = messages(&path, SCENE);
    assert_eq!(scene.len(), expect(rates.scene));
    let rail = &scene[0].entities[0];
    assert_eq!(
        (rail.id.as_str(), rail.lines[0].points.len()),
        ("rail", model.layout.node_dofs.len())
    );
    assert_eq!(scene[0].entities[1].cubes.len(), model.vehicle.bodies.len());
    // the scene moves: the rail line is the exaggerated deflection, the boxes travel
    let ex = OutputSettings::of(&model.scenario, "<test>")
        .unwrap()
        .scene_exaggeration;
    let profiles: BTreeMap<usize, &Vec<f64>> =
        rec.deflection.iter().map(|(s, w)| (*s, w)).collect();
    let mut compared = 0;
    for m in &scene {
        let step = (m.entities[0].timestamp.ns() as f64 / (model.dt_s * 1e9)).round() as usize;
        if let Some(w) = profiles.get(&step) {
            for (p, w) in m.entities[0].lines[0].points.iter().zip(w.iter()) {
                assert!(close(p.z, -ex * w), "rail point z {} vs {}", p.z, -ex * w);
            }
            compared += 1;
        }
        let front = model.front_x_m(step as f64 * model.dt_s);
        let carbody = &m.entities[1].cubes[0];
        assert!(
            (carbody.pose.position.x - (front - model.vehicle.bodies[0].offset_m)).abs() < 1e-9
        );
    }
    assert!(compared >= 2, "scene and deflection share {compared} steps");

    // timestamps: log_time = publish_time = t_s in ns = timestamp, never decreasing
    let bytes = fs::read(&path).unwrap();
    let mut last_t = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.log_time, m.publish_time);
        assert!(
            m.log_time >= last_t,
            "log_time decreases on {}",
            m.channel.topic
        );
        last_t = m.log_time;
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if m.channel.topic != SCENE {
            let ts = &v["timestamp"];
            let ns = ts["sec"].as_u64().unwrap() * 1_000_000_000 + ts["nsec"].as_u64().unwrap();
            assert_eq!(ns, m.log_time);
        }
        // Foxglove's messages (the scene, /tf) have no field of ours
        let foxglove = m
            .channel
            .schema
            .as_ref()
            .is_some_and(|s| s.name.starts_with("foxglove."));
        if !foxglove {
            assert_eq!(
                m.log_time,
                (v["t_s"].as_f64().unwrap() * 1e9).round() as u64
            );
        }
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// Runs `model` into `path` with `options`; returns the file's status.
fn log_run(model: &Model, path: &Path, options: &LogOptions) -> LogStatus {
    let sink = BufWriter::new(File::create(path).unwrap());
    let mut log =
        McapObserver::new(sink, path, model, &ScenarioSource::default(), options).unwrap();
    simulate(model, &mut [&mut log], None).unwrap();
    drop(log.into_inner().unwrap().into_inner().unwrap());
    read_info(path).unwrap().status
}

#[test]
fn the_inline_writer_writes_the_same_messages_as_the_writer_thread() {
    let dir = temp_dir("mcap", "inline");
    let model = Model::build(&short_scenario()).unwrap();
    let (threaded, inline) = (dir.join("thread.mcap"), dir.join("inline.mcap"));
    let small_chunks = LogOptions {
        chunk_size_bytes: Some(64 * 1024),
        ..LogOptions::default()
    };
    let status = log_run(&model, &threaded, &small_chunks);
    assert_eq!(status, LogStatus::Complete);
    let status = log_run(
        &model,
        &inline,
        &LogOptions {
            writer_thread: false,
            ..small_chunks
        },
    );
    assert_eq!(status, LogStatus::Complete);
    let (a, b) = (all_messages(&threaded), all_messages(&inline));
    assert!(a.len() > 1000, "{} messages", a.len());
    assert_eq!(a, b);
    fs::remove_dir_all(&dir).unwrap();
}

/// Checks every schema of `path` and validates every message against its own.
fn validate_all(path: &Path) -> usize {
    let bytes = fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let mut schemas = BTreeMap::new();
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema", "{}", c.topic);
        assert_eq!(c.message_encoding, "json", "{}", c.topic);
        let v: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        if let Err(e) = schema_subset::check_supported(&v, &schema.name) {
            panic!("{}: {e}", path.display());
        }
        schemas.insert(c.topic.clone(), v);
    }
    let mut n = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if let Err(e) = schema_subset::validate(&schemas[&m.channel.topic], &v, "message") {
            panic!(
                "{}: message on {} does not match its schema: {e}\n{v}",
                path.display(),
                m.channel.topic
            );
        }
        n += 1;
    }
    n
}

/// The test validator rejects each kind of mismatch the schemas can express,
/// on a real message of the baseline log, and any keyword it does not know.
#[test]
fn the_schema_validator_rejects_each_kind_of_mismatch() {
    use serde_json::json;
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("../schemas/railvti.WheelRailContact.json")).unwrap();
    schema_subset::check_supported(&schema, "contact").unwrap();
    let bytes = fs::read(SAMPLE).unwrap();
    let m = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == WHEEL_RAIL)
        .unwrap();
    let good: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
    schema_subset::validate(&schema, &good, "m").unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: Vec<(&str, Edit)> = vec![
        ("type", Box::new(|v| v["t_s"] = json!("soon"))),
        (
            "required",
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("wheels");
            }),
        ),
        (
            "items",
            Box::new(|v| v["wheels"][0]["in_contact"] = json!(1)),
        ),
        ("integer", Box::new(|v| v["step"] = json!(1.5))),
        ("minimum", Box::new(|v| v["step"] = json!(-1))),
    ];
    for (what, edit) in &edits {
        let mut bad = good.clone();
        edit(&mut bad);
        assert!(
            schema_subset::validate(&schema, &bad, "m").is_err(),
            "a message with a broken {what} passed: {bad}"
        );
    }
    let strict = json!({"type": "object", "properties": {"a": {"enum": [1, 2]}, "b": {"const": "x"},
        "c": {"oneOf": [{"type": "number"}, {"type": "integer"}]}, "d": {"maximum": 3}},
        "additionalProperties": false});
    schema_subset::validate(&strict, &json!({"a": 1, "b": "x", "c": 0.5, "d": 3}), "s").unwrap();
    for bad in [
        json!({"a": 3}),
        json!({"b": "y"}),
        json!({"c": 1}),
        json!({"d": 4}),
        json!({"e": 0}),
    ] {
        assert!(
            schema_subset::validate(&strict, &bad, "s").is_err(),
            "{bad} passed"
        );
    }
    assert!(schema_subset::check_supported(&json!({"pattern": "a+"}), "s").is_err());
}

#[test]
fn every_message_validates_against_its_embedded_schema() {
    let dir = temp_dir("mcap", "schemas");
    // the baseline, and the other vehicles and supports (optional fields)
    let cases: &[(&str, &[&str])] = &[
        ("baseline.mcap", &["--set", "vehicle.end_m=26"]),
        (
            "discrete-train.mcap",
            &[
                "--set",
                "track.support.kind=\"discrete\"",
                "--set",
                "vehicle.cars=2",
                "--set",
                "track.length_m=80",
                "--set",
                "vehicle.start_m=60",
                "--set",
                "vehicle.end_m=60.3",
                "--set",
                "track.axial.temperature_change_c=30.0",
                "--set",
                "probes=[{name=\"a\",x_m=40.1},{name=\"b\",x_m=50.0}]",
            ],
        ),
        (
            "forces.mcap",
            &[
                "--set",
                "vehicle.kind=\"moving_forces\"",
                "--set",
                "vehicle.end_m=26",
            ],
        ),
        (
            "quarter.mcap",
            &[
                "--set",
                "vehicle.kind=\"quarter_car\"",
                "--set",
                "vehicle.end_m=26",
                "--set",
                "track.axial.force_kn=-500",
            ],
        ),
    ];
    for (name, extra) in cases {
        let path = dir.join(name);
        let mut args = vec!["simulate", "-o", s(&path)];
        args.extend_from_slice(extra);
        let o = railvti(&args);
        assert!(o.status.success(), "{name}: {}", text(&o));
        let n = validate_all(&path);
        assert!(n > 100, "{name}: {n} messages");
    }
    // the discrete run carries pad and ballast forces and sleepers
    let probes: Vec<TrackProbes> = messages(&dir.join("discrete-train.mcap"), TRACK_PROBES);
    let p = &probes[0].probes[0];
    assert!(
        p.pad_force_n.is_some()
            && p.ballast_force_n.is_some()
            && p.sleeper_displacement_m.is_some()
    );
    assert!(p.foundation_pressure_n_per_m.is_none());
    let d: Vec<RailDeflection> = messages(&dir.join("discrete-train.mcap"), RAIL_DEFLECTION);
    assert!(!d[0].sleeper_x_m.is_empty() && d[0].sleeper_x_m.len() == d[0].sleeper_w_m.len());
    let v: Vec<VehicleState> = messages(&dir.join("discrete-train.mcap"), VEHICLE_STATE);
    assert_eq!(v[0].cars.len(), 2);
    let a: Vec<AxialForce> = messages(&dir.join("discrete-train.mcap"), AXIAL_FORCE);
    assert!(a[0].force_n < 0.0 && a[0].temperature_change_c == Some(30.0));
    let a: Vec<AxialForce> = messages(&dir.join("quarter.mcap"), AXIAL_FORCE);
    assert_eq!(a[0].force_n, -500e3);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_file_explains_itself() {
    let dir = temp_dir("mcap", "content");
    let path = dir.join("run.mcap");
    let o = railvti(&[
        "simulate",
        SAMPLE_SCENARIO,
        "--json",
        "-o",
        s(&path),
        "--set",
        "vehicle.end_m=26",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(!path.with_extension("mcap.partial").exists());

    let info = read_info(&path).unwrap();
    assert_eq!(
        info.library,
        format!("railvti {}", env!("CARGO_PKG_VERSION"))
    );
    assert!(info.finished_file);
    assert_eq!(info.status, LogStatus::Complete);
    let topics: BTreeSet<&str> = info.channels.iter().map(|c| c.topic.as_str()).collect();
    let expected: BTreeSet<&str> = CHANNELS.iter().map(|c| c.topic).collect();
    assert_eq!(topics, expected);
    assert_eq!(
        info.channel(SCENE).unwrap().schema_name,
        "foxglove.SceneUpdate"
    );

    // the summary is what --json printed
    let summary = serde_json::to_value(info.summary.as_ref().unwrap()).unwrap();
    assert_eq!(summary, printed);
    // every resolved parameter, flattened
    let scenario = railvti::log::read_scenario(&path).unwrap();
    let flat: BTreeMap<String, String> = scenario.flatten().into_iter().collect();
    assert_eq!(info.metadata[SCENARIO], flat);
    assert_eq!(
        info.meta(SCENARIO, "track.support.modulus_mpa"),
        Some("62.3")
    );
    assert_eq!(info.meta(SCENARIO, "vehicle.end_m"), Some("26.0"));
    for key in [
        "version",
        "start_time_utc",
        "solver.dt_s",
        "solver.newmark_beta",
        "dofs",
        "steps_planned",
        "scenario_overrides",
    ] {
        assert!(
            info.meta(RUN, key).is_some_and(|v| !v.is_empty()),
            "railvti.run lacks {key}"
        );
    }
    assert_eq!(info.meta(RUN, "dofs"), Some("790"));
    assert_eq!(
        info.meta(RUN, "scenario_overrides"),
        Some("vehicle.end_m=26")
    );
    assert!(info.metadata.contains_key(SUMMARY));
    // the analysis peaks of what was logged
    assert_eq!(info.meta("railvti.peaks", "version"), Some("1"));
    // both scenario files attached
    assert_eq!(
        info.attachments,
        vec![SCENARIO_GIVEN.to_string(), SCENARIO_RESOLVED.to_string()]
    );
    let given = railvti::log::read::read_attachment(&path, SCENARIO_GIVEN).unwrap();
    assert_eq!(given, fs::read(SAMPLE_SCENARIO).unwrap());

    // zstd chunks with indexes by default; metadata and attachments outside chunks
    let bytes = fs::read(&path).unwrap();
    let sum = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(!sum.chunk_indexes.is_empty());
    assert!(sum.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    let chunk_starts: Vec<u64> = sum
        .chunk_indexes
        .iter()
        .map(|c| c.chunk_start_offset)
        .collect();
    let (first_chunk, last_chunk) = (
        *chunk_starts.iter().min().unwrap(),
        *chunk_starts.iter().max().unwrap(),
    );
    // railvti.scenario, railvti.run, then railvti.peaks and railvti.summary after the last chunk
    assert_eq!(sum.metadata_indexes.len(), 4);
    for closing in ["railvti.peaks", SUMMARY] {
        let at = sum
            .metadata_indexes
            .iter()
            .find(|m| m.name == closing)
            .unwrap();
        assert!(at.offset > last_chunk, "{closing}");
    }
    assert_eq!(sum.attachment_indexes.len(), 2);
    assert!(
        sum.attachment_indexes
            .iter()
            .all(|a| a.offset < first_chunk)
    );

    for (c, label) in [("none", ""), ("lz4", "lz4")] {
        let p = dir.join(format!("{c}.mcap"));
        let o = railvti(&[
            "simulate",
            "-o",
            s(&p),
            "--compression",
            c,
            "--set",
            "vehicle.end_m=25.7",
        ]);
        assert!(o.status.success(), "{}", text(&o));
        let bytes = fs::read(&p).unwrap();
        let sum = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(
            sum.chunk_indexes.iter().all(|i| i.compression == label),
            "{c}"
        );
        assert_eq!(read_info(&p).unwrap().meta(RUN, "compression"), Some(c));
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn existing_outputs_are_never_damaged() {
    let dir = temp_dir("mcap", "overwrite");
    let path = dir.join("run.mcap");
    fs::write(&path, b"precious").unwrap();
    let o = railvti(&["simulate", "-o", s(&path), "--set", "vehicle.end_m=25.7"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--force"), "{}", text(&o));
    assert_eq!(fs::read(&path).unwrap(), b"precious");
    assert!(!dir.join("run.mcap.partial").exists());

    let o = railvti(&[
        "simulate",
        "-o",
        s(&path),
        "--force",
        "--set",
        "vehicle.end_m=25.7",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_info(&path).unwrap().status, LogStatus::Complete);

    // a stale .partial of a killed run is not silently thrown away
    let other = dir.join("other.mcap");
    fs::write(dir.join("other.mcap.partial"), b"killed run").unwrap();
    let o = railvti(&["simulate", "-o", s(&other), "--set", "vehicle.end_m=25.7"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("recover"), "{}", text(&o));
    assert_eq!(
        fs::read(dir.join("other.mcap.partial")).unwrap(),
        b"killed run"
    );

    // recover refuses what is not MCAP, and an existing output
    let o = railvti(&[
        "recover",
        s(&dir.join("other.mcap.partial")),
        "-o",
        s(&other),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!other.exists());
    let o = railvti(&["recover", s(&path), "-o", s(&path)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_diverged_run_keeps_its_log() {
    let dir = temp_dir("mcap", "diverged");
    let path = dir.join("run.mcap");
    let o = railvti(&[
        "simulate",
        "-o",
        s(&path),
        "--set",
        "irregularity=[{kind=\"v_dip\",x_m=30.0,depth_mm=2.0}]",
        "--set",
        "solver.max_penetration_mm=0.15",
        "--set",
        "vehicle.end_m=31",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("diverged") && text(&o).contains(s(&path)),
        "{}",
        text(&o)
    );
    let info = read_info(&path).unwrap();
    assert_eq!(info.status, LogStatus::Diverged);
    let summary = info.summary.unwrap();
    assert!(
        summary
            .diverged_reason
            .clone()
            .unwrap()
            .contains("penetrat")
    );
    let contact: Vec<WheelRailContact> = messages(&path, WHEEL_RAIL);
    assert_eq!(contact.len(), summary.steps + 1);
    // the envelopes are written whatever the status, up to the last step
    let parts = envelope_parts(&path, 391);
    assert_eq!(parts[0].step as usize, summary.steps);
    assert_envelope_is_the_summary(&parts, &summary);
    validate_all(&path);
    fs::remove_dir_all(&dir).unwrap();
}

/// The `/line/envelope` messages of `path`: parts in order, `bins` bins in all.
fn envelope_parts(path: &Path, bins: usize) -> Vec<LineEnvelope> {
    let parts: Vec<LineEnvelope> = messages(path, LINE_ENVELOPE);
    assert_eq!(parts.len(), bins.div_ceil(PART_BINS), "{}", path.display());
    let mut next = 0;
    for (i, p) in parts.iter().enumerate() {
        assert_eq!((p.part as usize, p.parts as usize), (i, parts.len()));
        assert_eq!(p.first_bin as usize, next);
        assert!(p.bins.len() <= PART_BINS && p.sleepers.len() <= PART_BINS);
        next += p.bins.len();
    }
    assert_eq!(next, bins);
    parts
}

/// The envelopes' maxima are the summary's peaks, to the bit.
fn assert_envelope_is_the_summary(parts: &[LineEnvelope], summary: &railvti::Summary) {
    let bins = parts.iter().flat_map(|p| &p.bins);
    let w = bins
        .clone()
        .filter_map(|b| b.max_rail_w_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let f = bins
        .filter_map(|b| b.max_force_n)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(
        (w * 1e3).to_bits(),
        summary.max_rail_deflection_mm.to_bits()
    );
    assert_eq!((f / 1e3).to_bits(), summary.max_contact_force_kn.to_bits());
}

#[test]
fn the_envelope_of_a_long_line_comes_in_parts_of_bounded_size() {
    let dir = temp_dir("mcap", "envelope-parts");
    let path = dir.join("run.mcap");
    // 1.2 km at 0.1 m: 12 001 bins, 3 parts; a 100 m window keeps it quick
    let o = railvti(&[
        "simulate",
        "-o",
        s(&path),
        "--set",
        "track.length_m=1200",
        "--set",
        "solver.window=100.0",
        "--set",
        "vehicle.start_m=600",
        "--set",
        "vehicle.end_m=601",
        "--set",
        "probes=[]",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let parts = envelope_parts(&path, 12_001);
    let sizes: Vec<usize> = mcap::MessageStream::new(&fs::read(&path).unwrap())
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == LINE_ENVELOPE)
        .map(|m| m.data.len())
        .collect();
    println!("envelope message sizes (bytes of JSON): {sizes:?}");
    assert!(sizes.iter().all(|&n| n < 1_500_000), "{sizes:?}");
    let summary = read_info(&path).unwrap().summary.unwrap();
    assert_envelope_is_the_summary(&parts, &summary);
    // the window covered only a stretch around the car
    let reached = parts
        .iter()
        .flat_map(|p| &p.bins)
        .filter(|b| b.max_rail_w_m.is_some())
        .count();
    assert!(reached > 500 && reached < 3000, "{reached} bins reached");
    validate_all(&path);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_rail_shape_and_the_scene_follow_a_moving_window() {
    let dir = temp_dir("mcap", "window-follows");
    let path = dir.join("run.mcap");
    // 10 m of travel on a 100 m window of a 1.2 km line: 100 shifts of 0.1 m
    let o = railvti(&[
        "simulate",
        "-o",
        s(&path),
        "--set",
        "track.length_m=1200",
        "--set",
        "solver.window=100.0",
        "--set",
        "vehicle.start_m=600",
        "--set",
        "vehicle.end_m=610",
        "--set",
        "probes=[]",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let messages = all_messages(&path);
    let first_x = |topic: &str, pick: fn(&serde_json::Value) -> f64| -> Vec<f64> {
        messages
            .iter()
            .filter(|(t, _, _)| t == topic)
            .map(|(_, _, v)| pick(v))
            .collect()
    };
    let rail = first_x("/rail/deflection", |v| v["x_m"][0].as_f64().unwrap());
    let scene = first_x("/foxglove/scene", |v| {
        v["entities"][0]["lines"][0]["points"][0]["x"]
            .as_f64()
            .unwrap()
    });
    for (what, xs) in [("rail deflection", &rail), ("scene rail", &scene)] {
        let (start, end) = (xs[0], *xs.last().unwrap());
        // the window's first node moves with the car, 10 m in whole elements
        assert!(
            (end - start - 10.0).abs() <= 0.2,
            "{what}: first node from {start} m to {end} m"
        );
        assert!(xs.windows(2).all(|w| w[1] >= w[0]), "{what}: {xs:?}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// A run long enough to be stopped: the baseline at 4 km/h (~170 000 steps),
/// its log written in chunks of 64 KiB, so that it grows with the steps done.
const LONG: &[&str] = &[
    "--set",
    "vehicle.speed_kmh=4",
    "--set",
    "output.chunk_size_kib=64",
];

fn spawn_long(path: &Path) -> Child {
    bin()
        .args(["simulate", "-o", s(path)])
        .args(LONG)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `child` has written at least `bytes` to `path` (chunks have
/// been flushed); panics if it ends first.
fn wait_for_size(child: &mut Child, path: &Path, bytes: u64) {
    let grown = || (fs::metadata(path).map_or(0, |m| m.len()) >= bytes).then_some(());
    if let Err(status) = crate::common::run::wait_for_event(child, grown) {
        panic!(
            "the run ended ({status:?}) before {} held {bytes} bytes",
            path.display()
        );
    }
}

#[test]
fn sigint_and_sigterm_finish_the_log_as_interrupted() {
    let dir = temp_dir("mcap", "sigint");
    for (sig, name) in [(libc::SIGINT, "int"), (libc::SIGTERM, "term")] {
        let path = dir.join(format!("{name}.mcap"));
        let partial = dir.join(format!("{name}.mcap.partial"));
        let mut child = spawn_long(&path);
        wait_for_size(&mut child, &partial, 200_000);
        assert!(!path.exists(), "written as .partial while running");
        crate::common::run::signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "SIG{name}: {}", text(&o));
        assert!(!partial.exists());
        let info = read_info(&path).unwrap();
        assert_eq!(info.status, LogStatus::Interrupted, "SIG{name}");
        let summary = info.summary.clone().unwrap();
        assert_eq!(summary.status, "interrupted");
        let planned: usize = info.meta(RUN, "steps_planned").unwrap().parse().unwrap();
        assert!(summary.steps > 0 && summary.steps < planned);
        let contact = info.channel(WHEEL_RAIL).unwrap().messages;
        assert_eq!(
            contact as usize,
            summary.steps + 1,
            "every step up to the interrupt"
        );
        let parts = envelope_parts(&path, 391);
        assert_envelope_is_the_summary(&parts, &summary);
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// A run killed after it wrote its summary (its last record before the end
/// of the data) and before the rename leaves a `.partial` that is a whole log:
/// `recover` keeps the summary, and the log reads as complete. A summary that
/// does not read back is left out, and the recovery record says why.
#[test]
fn recover_keeps_a_sound_summary_and_drops_a_damaged_one() {
    let dir = temp_dir("mcap", "recover-summary");
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/paper-baseline.mcap");
    let bytes = fs::read(&sample).unwrap();
    let original = read_info(&sample).unwrap();
    let messages = all_messages(&sample);

    let whole = dir.join("whole.mcap.partial");
    fs::write(&whole, &bytes).unwrap();
    let out = dir.join("whole.mcap");
    let o = railvti(&["recover", s(&whole), "-o", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let info = read_info(&out).unwrap();
    assert_eq!(info.status, LogStatus::Complete);
    assert_eq!(info.summary, original.summary);
    assert!(info.meta(RECOVERY, "dropped_summary").is_none());
    assert_eq!(all_messages(&out), messages);

    // the summary's status value, changed in place (metadata has no CRC)
    let key = b"\x06\x00\x00\x00status\x08\x00\x00\x00complete";
    let at = bytes
        .windows(key.len())
        .position(|w| w == key)
        .expect("the sample's summary states its status");
    let mut damaged = bytes.clone();
    damaged[at + key.len() - 7] = b'x';
    let bad = dir.join("bad.mcap.partial");
    fs::write(&bad, &damaged).unwrap();
    let err = read_info(&bad).unwrap_err().to_string();
    assert!(err.contains("cxmplete"), "{err}");
    let out = dir.join("bad.mcap");
    let o = railvti(&["recover", s(&bad), "-o", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let info = read_info(&out).unwrap();
    assert_eq!(info.status, LogStatus::Recovered);
    assert!(info.summary.is_none() && !info.metadata.contains_key(SUMMARY));
    let why = info.meta(RECOVERY, "dropped_summary").unwrap();
    assert!(why.contains("status `cxmplete`"), "{why}");
    assert_eq!(all_messages(&out), messages);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sigkill_then_recover_keeps_every_flushed_chunk() {
    let dir = temp_dir("mcap", "sigkill");
    let path = dir.join("run.mcap");
    let partial = dir.join("run.mcap.partial");
    let mut child = spawn_long(&path);
    wait_for_size(&mut child, &partial, 500_000);
    // A second run into the same file, even with --force, leaves the live one alone.
    let o = railvti(&["simulate", "-o", s(&path), "--force"]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("being written by another railvti process"),
        "{}",
        text(&o)
    );
    assert!(partial.exists());
    // Nor is a live run's .partial recovered under its feet.
    let o = railvti(&["recover", s(&partial), "-o", s(&path)]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("being written by another railvti process"),
        "{}",
        text(&o)
    );
    assert!(!path.exists());
    child.kill().unwrap();
    let _ = child.wait();
    assert!(!path.exists());
    let killed = fs::read(&partial).unwrap();

    // what an independent reader gets out of the partial file before it breaks off
    let readable: Vec<_> = mcap::io::MessageReader::new_with_options(
        std::io::Cursor::new(&killed),
        mcap::sans_io::LinearReaderOptions::default().with_skip_end_magic(true),
    )
    .map_while(Result::ok)
    .map(|m| (m.channel.topic.clone(), m.log_time))
    .collect();
    assert!(readable.len() > 100, "{} messages readable", readable.len());
    // read_info reads an unfinished file linearly
    let info = read_info(&partial).unwrap();
    assert!(!info.finished_file);
    assert_eq!(info.status, LogStatus::Unfinished);
    assert_eq!(info.messages as usize, readable.len());
    assert!(info.metadata.contains_key(RUN) && !info.metadata.contains_key(SUMMARY));

    let o = railvti(&["recover", s(&partial), "-o", s(&path)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        fs::read(&partial).unwrap(),
        killed,
        "the input is left as it was"
    );
    let info = read_info(&path).unwrap();
    assert!(info.finished_file);
    assert_eq!(info.status, LogStatus::Recovered);
    assert_eq!(info.messages as usize, readable.len());
    let recovered: Vec<_> = all_messages(&path)
        .into_iter()
        .map(|(t, l, _)| (t, l))
        .collect();
    assert_eq!(recovered, readable);
    // no gaps: every step from the start to the last kept one
    let steps: Vec<u64> = messages::<WheelRailContact>(&path, WHEEL_RAIL)
        .iter()
        .map(|m| m.step)
        .collect();
    assert!(steps.iter().enumerate().all(|(i, s)| *s == i as u64));
    assert!(info.metadata.contains_key(SCENARIO) && info.metadata.contains_key(RUN));
    assert_eq!(info.attachments.len(), 2);
    validate_all(&path);

    // and the default output name drops `.partial`
    fs::remove_file(&path).unwrap();
    let o = railvti(&["recover", s(&partial)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(read_info(&path).unwrap().messages as usize, readable.len());
    fs::remove_dir_all(&dir).unwrap();
}

/// Peak resident memory (MB) of a logged run, as `simulate` reports it (Linux
/// `VmHWM` of the process itself; the kernel's rusage of a child would also
/// count the test process it was forked from).
fn peak_rss_mb(args: &[&str]) -> f64 {
    let o = railvti(args);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("peak memory"))
        .expect("a peak memory line");
    line.split_whitespace().nth(2).unwrap().parse().unwrap()
}

#[test]
fn memory_stays_bounded_when_the_run_is_ten_times_longer() {
    let dir = temp_dir("mcap", "memory");
    let (a, b) = (dir.join("n.mcap"), dir.join("10n.mcap"));
    // same model, 10x the steps (a tenth of the speed): 4275 and 42750 steps
    let n = peak_rss_mb(&["simulate", "-o", s(&a)]);
    let n10 = peak_rss_mb(&["simulate", "-o", s(&b), "--set", "vehicle.speed_kmh=16"]);
    let (sa, sb) = (
        fs::metadata(&a).unwrap().len(),
        fs::metadata(&b).unwrap().len(),
    );
    eprintln!(
        "peak RSS {n} MB for {sa} B of log, {n10} MB for {sb} B (ratio {:.3})",
        n10 / n
    );
    assert!(
        sb > 8 * sa,
        "the long run logs ~10x more ({sa} vs {sb} bytes)"
    );
    assert!(n10 < 1.5 * n, "peak RSS {n} MB -> {n10} MB");
    fs::remove_dir_all(&dir).unwrap();
}

/// topic -> (schema name, schema encoding, schema text, message encoding).
fn channel_map(path: &Path) -> BTreeMap<String, (String, String, String, String)> {
    read_info(path)
        .unwrap()
        .channels
        .into_iter()
        .map(|c| {
            (
                c.topic,
                (
                    c.schema_name,
                    c.schema_encoding,
                    c.schema,
                    c.message_encoding,
                ),
            )
        })
        .collect()
}

#[test]
fn the_committed_sample_is_current_and_small() {
    let dir = temp_dir("mcap", "sample");
    let fresh = dir.join("paper-baseline.mcap");
    let mut args = vec!["simulate", SAMPLE_SCENARIO, "-o", s(&fresh)];
    args.extend_from_slice(SAMPLE_ARGS);
    let o = railvti(&args);
    assert!(o.status.success(), "{}", text(&o));
    let committed = Path::new(SAMPLE);
    let size = fs::metadata(committed)
        .expect("samples/paper-baseline.mcap is committed")
        .len();
    assert!(size < 2_000_000, "the sample is {size} bytes");
    let stale = "samples/paper-baseline.mcap is stale (channels or schemas changed): regenerate it with \
                 the command at the top of tests/mcap.rs";
    let (old_ch, new_ch) = (channel_map(committed), channel_map(&fresh));
    assert_eq!(
        old_ch.keys().collect::<Vec<_>>(),
        new_ch.keys().collect::<Vec<_>>(),
        "{stale}"
    );
    for (topic, (name, enc, schema, msg_enc)) in &old_ch {
        let (n2, e2, s2, m2) = &new_ch[topic];
        assert!(
            name == n2 && enc == e2 && msg_enc == m2,
            "{stale}: {topic} is now {n2} ({e2}, {m2})"
        );
        assert!(
            schema == s2,
            "{stale}: the schema text of {topic} ({name}) changed"
        );
    }
    let (old, new) = (read_info(committed).unwrap(), read_info(&fresh).unwrap());
    assert_eq!(
        old.metadata.keys().collect::<Vec<_>>(),
        new.metadata.keys().collect::<Vec<_>>(),
        "{stale}"
    );
    assert_eq!(old.attachments, new.attachments, "{stale}");
    assert_eq!(old.status, LogStatus::Complete);
    validate_all(committed);
    fs::remove_dir_all(&dir).unwrap();
}

/// The field names of a JSON Schema, as `a.b[].c` paths.
fn schema_fields(v: &serde_json::Value, prefix: &str, out: &mut BTreeSet<String>) {
    if let Some(props) = v.get("properties").and_then(|p| p.as_object()) {
        for (k, p) in props {
            let name = format!("{prefix}{k}");
            match p.get("items") {
                Some(items) if items.get("properties").is_some() => {
                    out.insert(format!("{name}[]"));
                    schema_fields(items, &format!("{name}[]."), out);
                }
                _ => {
                    out.insert(name.clone());
                    if k != "timestamp" {
                        schema_fields(p, &format!("{name}."), out);
                    }
                }
            }
        }
    }
}

#[test]
fn schemas_readme_documents_every_channel_and_field() {
    let readme = fs::read_to_string("schemas/README.md").unwrap();
    for c in &CHANNELS {
        assert!(
            readme.contains(&format!("`{}`", c.topic)),
            "README lacks {}",
            c.topic
        );
        assert!(
            readme.contains(c.schema_name),
            "README lacks {}",
            c.schema_name
        );
        if c.schema_name.starts_with("railvti.") {
            let mut fields = BTreeSet::new();
            schema_fields(
                &serde_json::from_str(&c.schema_text()).unwrap(),
                "",
                &mut fields,
            );
            for f in fields {
                assert!(
                    readme.contains(&format!("| `{f}` |")),
                    "README lacks field {f} of {}",
                    c.schema_name
                );
            }
        }
    }
}

#[test]
fn the_foxglove_layout_plots_fields_that_exist() {
    let layout: serde_json::Value =
        serde_json::from_str(&fs::read_to_string("samples/foxglove-layout.json").unwrap()).unwrap();
    let mut paths = Vec::new();
    for (id, panel) in layout["configById"].as_object().unwrap() {
        if id.starts_with("Plot!") {
            for p in panel["paths"].as_array().unwrap() {
                paths.push(p["value"].as_str().unwrap().to_string());
            }
            if let Some(x) = panel.get("xAxisPath") {
                paths.push(x["value"].as_str().unwrap().to_string());
            }
        } else if id.starts_with("3D!") {
            for topic in panel["topics"].as_object().unwrap().keys() {
                assert!(
                    channel(topic).is_some(),
                    "3D panel shows unknown topic {topic}"
                );
            }
        }
    }
    assert!(paths.len() >= 9, "{paths:?}");
    for p in paths {
        let (topic, rest) = p.split_at(p.find('.').unwrap());
        let spec = channel(topic).unwrap_or_else(|| panic!("layout path {p}: no channel {topic}"));
        let mut fields = BTreeSet::new();
        schema_fields(
            &serde_json::from_str(&spec.schema_text()).unwrap(),
            "",
            &mut fields,
        );
        // `.wheels[0].force_n` / `.bodies[:]{name=="x"}.bounce_m` -> `wheels[].force_n`
        let mut field = String::new();
        let mut depth = 0;
        for ch in rest[1..].chars() {
            match ch {
                '[' | '{' => {
                    if depth == 0 && ch == '[' {
                        field.push_str("[]");
                    }
                    depth += 1;
                }
                ']' | '}' => depth -= 1,
                c if depth == 0 => field.push(c),
                _ => {}
            }
        }
        let field = field.trim_end_matches("[]").to_string();
        let known = fields.contains(&field) || fields.contains(&format!("{field}[]"));
        assert!(known, "layout path {p}: {topic} has no field {field}");
    }
}
