//! The `/foxglove/scene` channel: Foxglove's `foxglove.SceneUpdate`, drawing the
//! rail as a line strip with exaggerated deflection, the sleepers (discrete
//! support) and every car's bodies as boxes, so the 3D panel shows the run.
//!
//! The support shows along the line: a sleeper hanging over a void is orange
//! (red while its void is closed and its ballast carries), a missing sleeper
//! translucent grey, and a sleeper slot on a stretch a foundation carries is
//! not drawn (fully transparent: the cubes follow `v.layout`, one per sleeper
//! of the simulated rail, so a moving window keeps its message size and each
//! cube's colour is refilled for the line sleeper it shows). Where a
//! continuous foundation carries the rail, a thin static strip under it is
//! coloured by the support modulus (entity `support`, one box per stretch of
//! one colour over the whole line, at most [`SUPPORT_BOXES`]; made once).
//!
//! Frame `track`: x along the track (direction of travel), y across, z up, in
//! metres. Vertical motions are multiplied by `output.scene_exaggeration`; the
//! bodies are drawn at nominal heights moved by their exaggerated motion since
//! the static start plus the car's static sink into the rail, so that the
//! suspension's static compression (tens of mm) does not throw them off screen.

use crate::output_settings::OutputSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::vehicle::car_count;
use super::{ChannelDef, Schema, Source, recorder};
use crate::message_parts::{Timestamp, grid_m, time_ns};
use crate::numbers::Numbers;
use crate::rates::Rate;
use railvti_core::StepView;
use railvti_core::model::Model;
use railvti_core::model::layout::TrackLayout;
use railvti_core::model::support::void_closed;

/// Topic of the Foxglove 3D scene.
pub const TOPIC: &str = "/foxglove/scene";

/// The channel.
pub const CHANNEL: ChannelDef = ChannelDef {
    topic: TOPIC,
    schema_name: "foxglove.SceneUpdate",
    schema: Schema::Vendored(include_str!(
        "../../../../schemas/foxglove.SceneUpdate.json"
    )),
    rate: Rate::Hz("scene_rate_hz"),
    what: "the rail (exaggerated deflection), sleepers (hanging ones orange, missing ones grey), the continuous support coloured by its modulus, and car bodies for the 3D panel",
    recorder: recorder::<SceneBuilder>,
};

/// `foxglove.SceneUpdate`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SceneUpdate {
    /// Entities to delete (none).
    pub deletions: Vec<serde_json::Value>,
    /// Entities to add or replace.
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.SceneEntity` (the primitives railvti uses; the others are empty).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SceneEntity {
    /// Time of the entity.
    pub timestamp: Timestamp,
    /// Frame of reference.
    pub frame_id: String,
    /// Entity id (replaces the previous entity with this id).
    pub id: String,
    /// Lifetime (zero: until replaced).
    pub lifetime: Timestamp,
    /// Whether it follows `frame_id`.
    pub frame_locked: bool,
    /// Key/value pairs.
    pub metadata: Vec<KeyValuePair>,
    /// Arrows (unused).
    pub arrows: Vec<serde_json::Value>,
    /// Boxes.
    pub cubes: Vec<CubePrimitive>,
    /// Spheres (unused).
    pub spheres: Vec<serde_json::Value>,
    /// Cylinders (unused).
    pub cylinders: Vec<serde_json::Value>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangles (unused).
    pub triangles: Vec<serde_json::Value>,
    /// Texts (unused).
    pub texts: Vec<serde_json::Value>,
    /// Models (unused).
    pub models: Vec<serde_json::Value>,
}

/// `foxglove.KeyValuePair`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.Vector3` / `foxglove.Point3` (also the translation of `/tf`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
#[schemars(title = "foxglove.Vector3")]
pub struct Vector3 {
    /// x coordinate length (m).
    pub x: f64,
    /// y coordinate length (m).
    pub y: f64,
    /// z coordinate length (m).
    pub z: f64,
}

/// `foxglove.Quaternion`: a rotation as a unit quaternion (also the rotation
/// of `/tf`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema, Numbers)]
#[serde(deny_unknown_fields)]
#[schemars(title = "foxglove.Quaternion")]
pub struct Quaternion {
    /// x value (no unit).
    pub x: f64,
    /// y value (no unit).
    pub y: f64,
    /// z value (no unit).
    pub z: f64,
    /// w value (no unit).
    pub w: f64,
}

impl Default for Quaternion {
    /// No rotation.
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Quaternion {
    /// Rotation by `angle_rad` about +y (positive: +x end goes down, i.e. nose-down).
    pub fn about_y(angle_rad: f64) -> Self {
        let h = 0.5 * angle_rad;
        Self {
            x: 0.0,
            y: h.sin(),
            z: 0.0,
            w: h.cos(),
        }
    }
}

/// `foxglove.Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position (m).
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `foxglove.Color`, components 0 to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha.
    pub a: f64,
}

/// `foxglove.CubePrimitive`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CubePrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Size along each axis (m).
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.LinePrimitive`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LinePrimitive {
    /// 0 = LINE_STRIP.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Origin.
    pub pose: Pose,
    /// Thickness (m).
    pub thickness: f64,
    /// Whether the thickness is in pixels.
    pub scale_invariant: bool,
    /// Points.
    pub points: Vec<Vector3>,
    /// Colour.
    pub color: Color,
    /// Per-point colours (none).
    pub colors: Vec<Color>,
    /// Indices (none).
    pub indices: Vec<u32>,
}

/// `foxglove.LineType` LINE_STRIP.
pub const LINE_STRIP: u8 = 0;

/// The frame every entity is drawn in.
pub const FRAME_ID: &str = "track";

const RAIL_COLOR: Color = Color {
    r: 0.75,
    g: 0.78,
    b: 0.85,
    a: 1.0,
};
const SLEEPER_COLOR: Color = Color {
    r: 0.55,
    g: 0.45,
    b: 0.35,
    a: 1.0,
};
/// A sleeper hanging over an open void.
const HANGING_COLOR: Color = Color {
    r: 1.0,
    g: 0.55,
    b: 0.0,
    a: 1.0,
};
/// A hanging sleeper whose void is closed (its ballast carries).
const HANGING_CLOSED_COLOR: Color = Color {
    r: 0.85,
    g: 0.10,
    b: 0.05,
    a: 1.0,
};
/// A missing sleeper (removed or broken) on a stretch of sleepers.
const MISSING_COLOR: Color = Color {
    r: 0.6,
    g: 0.6,
    b: 0.6,
    a: 0.25,
};
/// No sleeper to draw: a slot where a foundation carries the rail, or off the line.
const HIDDEN: Color = Color {
    r: 0.0,
    g: 0.0,
    b: 0.0,
    a: 0.0,
};
const CARBODY_COLOR: Color = Color {
    r: 0.20,
    g: 0.45,
    b: 0.80,
    a: 0.55,
};
const BOGIE_COLOR: Color = Color {
    r: 0.90,
    g: 0.55,
    b: 0.15,
    a: 0.8,
};
const WHEEL_COLOR: Color = Color {
    r: 0.15,
    g: 0.15,
    b: 0.15,
    a: 0.9,
};
const FORCE_COLOR: Color = Color {
    r: 0.85,
    g: 0.15,
    b: 0.15,
    a: 0.9,
};

/// How a vehicle body is drawn: nominal centre height and box size (m).
fn body_shape(name: &str, length_m: f64) -> (f64, Vector3, Color) {
    let last = name.rsplit('.').next().unwrap_or(name);
    if last.starts_with("wheel") {
        (
            0.45,
            Vector3 {
                x: 0.9,
                y: 0.25,
                z: 0.9,
            },
            WHEEL_COLOR,
        )
    } else if last.starts_with("bogie") {
        (
            0.85,
            Vector3 {
                x: length_m,
                y: 2.2,
                z: 0.5,
            },
            BOGIE_COLOR,
        )
    } else {
        (
            2.6,
            Vector3 {
                x: length_m,
                y: 3.0,
                z: 2.6,
            },
            CARBODY_COLOR,
        )
    }
}

/// Builds the scene of every step from a kept template.
#[derive(Clone, Debug)]
pub(crate) struct SceneBuilder {
    /// The message, refilled each time.
    pub update: SceneUpdate,
    exaggeration: f64,
    /// Per car entity: (body index, nominal height) of each cube.
    car_cubes: Vec<Vec<(usize, f64)>>,
    /// Wheels without DOFs (moving forces), drawn as small cubes on the rail.
    force_wheels: Vec<usize>,
    /// Static reference per body: bounce and pitch at step 0 minus the car's sink.
    reference: Option<Vec<(f64, f64)>>,
    rail: usize,
    sleepers: Option<usize>,
    first_car: usize,
    forces: Option<usize>,
}

/// The colour of sleeper `index` of `layout`, whose void (if it has one)
/// carries `void_force_n`.
fn sleeper_color(model: &Model, layout: &TrackLayout, index: usize, void_force_n: f64) -> Color {
    let support = &model.support;
    match support.sleeper(layout, index) {
        None => HIDDEN,
        Some(p) if !p.present => {
            let x = layout.sleepers[index].x_m;
            if support.foundation_at(x).is_some() {
                HIDDEN
            } else {
                MISSING_COLOR
            }
        }
        Some(p) if p.void_law().is_some() => {
            if void_closed(void_force_n) {
                HANGING_CLOSED_COLOR
            } else {
                HANGING_COLOR
            }
        }
        Some(_) => SLEEPER_COLOR,
    }
}

/// Most boxes of the support strip: a line whose foundation changes colour
/// more often is drawn in coarser stretches (the strip is in every message).
pub const SUPPORT_BOXES: usize = 64;

/// Colours of the support strip: the modulus on a log scale from the softest
/// foundation of the line to the stiffest.
const SUPPORT_LEVELS: usize = 12;

/// A viridis-like colour for `s` in 0..=1 (purple, teal, yellow).
fn viridis(s: f64) -> Color {
    const STOPS: [(f64, f64, f64); 5] = [
        (0.267, 0.005, 0.329),
        (0.230, 0.322, 0.546),
        (0.128, 0.567, 0.551),
        (0.369, 0.789, 0.383),
        (0.993, 0.906, 0.144),
    ];
    let t = s.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    Color {
        r: a.0 + f * (b.0 - a.0),
        g: a.1 + f * (b.1 - a.1),
        b: a.2 + f * (b.2 - a.2),
        a: 1.0,
    }
}

/// The support strip of `model`'s line: one box per stretch of one colour
/// where a continuous foundation carries the rail (sampled at every element's
/// middle, as the assembly takes it; at most [`SUPPORT_BOXES`], coarser
/// samples otherwise), with the modulus range in its metadata. None where
/// sleepers carry the whole line.
fn support_strip(model: &Model) -> Option<SceneEntity> {
    let t = &model.scenario.track;
    let l = t.element_length_m;
    let elements = ((t.length_m / l).round() as usize).max(1);
    let modulus = |x: f64| model.support.foundation_at(x).map(|f| f.modulus_n_per_m2);
    let samples: Vec<Option<f64>> = (0..elements)
        .map(|e| modulus((e as f64 + 0.5) * l))
        .collect();
    let (lo, hi) = samples
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &k| {
            (a.min(k), b.max(k))
        });
    if !lo.is_finite() {
        return None;
    }
    let uniform = hi <= lo * (1.0 + 1e-9);
    let top = (SUPPORT_LEVELS - 1) as f64;
    let level = |k: f64| -> usize {
        if uniform {
            return 0;
        }
        let s = if lo > 0.0 {
            (k.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            (k - lo) / (hi - lo)
        };
        (s.clamp(0.0, 1.0) * top).round() as usize
    };
    // stretches of one level: (first element, end element, level)
    let stretches = |per: usize| -> Vec<(usize, usize, usize)> {
        let mut out: Vec<(usize, usize, usize)> = Vec::new();
        let mut last: Option<usize> = None;
        for start in (0..elements).step_by(per) {
            let end = (start + per).min(elements);
            let k = if per == 1 {
                samples[start]
            } else {
                modulus(0.5 * (start + end) as f64 * l)
            };
            let lv = k.map(level);
            match (lv, out.last_mut()) {
                (Some(v), Some(s)) if last == Some(v) && s.1 == start => s.1 = end,
                (Some(v), _) => out.push((start, end, v)),
                (None, _) => {}
            }
            last = lv;
        }
        out
    };
    let mut boxes = stretches(1);
    if boxes.len() > SUPPORT_BOXES {
        boxes = stretches(elements.div_ceil(SUPPORT_BOXES));
    }
    let mut e = SceneEntity {
        frame_id: FRAME_ID.into(),
        id: "support".into(),
        ..SceneEntity::default()
    };
    e.cubes = boxes
        .iter()
        .map(|&(a, b, v)| {
            let (x0, x1) = (a as f64 * l, b as f64 * l);
            CubePrimitive {
                pose: Pose {
                    position: Vector3 {
                        x: grid_m(0.5 * (x0 + x1)),
                        y: 0.0,
                        z: -0.36,
                    },
                    ..Pose::default()
                },
                size: Vector3 {
                    x: grid_m(x1 - x0),
                    y: 1.6,
                    z: 0.04,
                },
                color: if uniform {
                    viridis(0.5)
                } else {
                    viridis(v as f64 / top)
                },
            }
        })
        .collect();
    let mpa = |k: f64| format!("{}", (k * 1e-6 * 1e3).round() / 1e3);
    e.metadata = vec![
        KeyValuePair {
            key: "support_modulus_mpa_min".into(),
            value: mpa(lo),
        },
        KeyValuePair {
            key: "support_modulus_mpa_max".into(),
            value: mpa(hi),
        },
        KeyValuePair {
            key: "colour".into(),
            value: "support modulus, log scale: purple softest, yellow stiffest".into(),
        },
    ];
    Some(e)
}

impl Source for SceneBuilder {
    type Message = SceneUpdate;

    /// The scene template of `model`.
    fn new(model: &Model, output: &OutputSettings) -> Self {
        let entity = |id: &str| SceneEntity {
            frame_id: FRAME_ID.into(),
            id: id.into(),
            ..SceneEntity::default()
        };
        let layout = &model.layout;
        let mut entities = Vec::new();
        let mut rail = entity("rail");
        rail.lines.push(LinePrimitive {
            kind: LINE_STRIP,
            thickness: 0.07,
            points: vec![Vector3::default(); layout.node_dofs.len()],
            color: RAIL_COLOR,
            ..LinePrimitive::default()
        });
        rail.metadata.push(KeyValuePair {
            key: "vertical_exaggeration".into(),
            value: output.scene_exaggeration.to_string(),
        });
        entities.push(rail);
        let sleepers = (!layout.sleepers.is_empty()).then(|| {
            let mut e = entity("sleepers");
            e.cubes = layout
                .sleepers
                .iter()
                .map(|s| CubePrimitive {
                    pose: Pose {
                        position: Vector3 {
                            x: grid_m(s.x_m),
                            y: 0.0,
                            z: -0.2,
                        },
                        ..Pose::default()
                    },
                    size: Vector3 {
                        x: 0.26,
                        y: 2.6,
                        z: 0.22,
                    },
                    color: SLEEPER_COLOR,
                })
                .collect();
            for (i, c) in e.cubes.iter_mut().enumerate() {
                c.color = sleeper_color(model, layout, i, 0.0);
            }
            entities.push(e);
            entities.len() - 1
        });
        let first_car = entities.len();
        let cars = car_count(model);
        let mut car_cubes = vec![Vec::new(); cars];
        let mut car_entities: Vec<SceneEntity> = (0..cars)
            .map(|c| entity(&format!("car{}", c + 1)))
            .collect();
        for (i, b) in model.vehicle.bodies.iter().enumerate() {
            let (height, size, color) = body_shape(&b.name, b.length_m);
            car_cubes[b.car].push((i, height));
            car_entities[b.car].cubes.push(CubePrimitive {
                size,
                color,
                ..CubePrimitive::default()
            });
        }
        entities.extend(car_entities);
        let force_wheels: Vec<usize> = (0..model.vehicle.wheels.len())
            .filter(|&i| model.vehicle.wheels[i].dof.is_none())
            .collect();
        let forces = (!force_wheels.is_empty()).then(|| {
            let mut e = entity("forces");
            e.cubes = force_wheels
                .iter()
                .map(|_| CubePrimitive {
                    size: Vector3 {
                        x: 0.3,
                        y: 0.3,
                        z: 0.3,
                    },
                    color: FORCE_COLOR,
                    ..CubePrimitive::default()
                })
                .collect();
            entities.push(e);
            entities.len() - 1
        });
        // static: after the moving entities, so their indices stay put
        entities.extend(support_strip(model));
        Self {
            update: SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
            exaggeration: output.scene_exaggeration,
            car_cubes,
            force_wheels,
            reference: None,
            rail: 0,
            sleepers,
            first_car,
            forces,
        }
    }

    fn message(&self) -> &SceneUpdate {
        &self.update
    }

    fn message_mut(&mut self) -> &mut SceneUpdate {
        &mut self.update
    }

    /// Refills the scene for step `v`; false if a coordinate is not finite.
    fn fill(&mut self, v: &StepView<'_>) -> bool {
        let model = v.model;
        let ex = self.exaggeration;
        let ts = Timestamp::from_ns(time_ns(v.t_s));
        let reference = self.reference.get_or_insert_with(|| static_reference(v));
        let mut finite = true;
        for e in &mut self.update.entities {
            e.timestamp = ts;
        }
        let layout = v.layout;
        let u = &v.track.u;
        for (i, p) in self.update.entities[self.rail].lines[0]
            .points
            .iter_mut()
            .enumerate()
        {
            p.x = grid_m(layout.node_x_m(i));
            p.z = -ex * layout.node_w(u, i);
            finite &= p.z.is_finite();
        }
        if let Some(s) = self.sleepers {
            for (i, (c, s)) in self.update.entities[s]
                .cubes
                .iter_mut()
                .zip(&layout.sleepers)
                .enumerate()
            {
                // the sleepers follow a moving window (a whole track's stay put)
                c.pose.position.x = grid_m(s.x_m);
                c.pose.position.z = -0.2 - ex * u[s.dof];
                let force = v.track.constraint_force_n.get(i).copied().unwrap_or(0.0);
                c.color = sleeper_color(model, layout, i, force);
                finite &= c.pose.position.z.is_finite();
            }
        }
        let vu = &v.vehicle.u;
        for (car, cubes) in self.car_cubes.iter().enumerate() {
            let entity = &mut self.update.entities[self.first_car + car];
            for (cube, &(b, height)) in entity.cubes.iter_mut().zip(cubes) {
                let body = &model.vehicle.bodies[b];
                let (z_ref, p_ref) = reference[b];
                cube.pose.position.x = v.front_x_m - body.offset_m;
                cube.pose.position.z = height - ex * (vu[body.bounce_dof] - z_ref);
                let pitch = body.pitch_dof.map_or(0.0, |p| vu[p] - p_ref);
                cube.pose.orientation = Quaternion::about_y(ex * pitch);
                finite &= cube.pose.position.z.is_finite() && cube.pose.orientation.w.is_finite();
            }
        }
        if let Some(f) = self.forces {
            for (cube, &w) in self.update.entities[f]
                .cubes
                .iter_mut()
                .zip(&self.force_wheels)
            {
                let wheel = &v.wheels[w];
                cube.pose.position.x = wheel.x_m;
                cube.pose.position.z = 0.15 - ex * wheel.rail_w_m;
                finite &= cube.pose.position.z.is_finite();
            }
        }
        finite
    }
}

fn vector(v: &mut Vector3, f: &mut dyn FnMut(&mut f64)) {
    f(&mut v.x);
    f(&mut v.y);
    f(&mut v.z);
}

fn pose(p: &mut Pose, f: &mut dyn FnMut(&mut f64)) {
    vector(&mut p.position, f);
    let q = &mut p.orientation;
    f(&mut q.x);
    f(&mut q.y);
    f(&mut q.z);
    f(&mut q.w);
}

fn color(c: &mut Color, f: &mut dyn FnMut(&mut f64)) {
    f(&mut c.r);
    f(&mut c.g);
    f(&mut c.b);
    f(&mut c.a);
}

fn entity(e: &mut SceneEntity, f: &mut dyn FnMut(&mut f64)) {
    e.timestamp.numbers(f);
    // a cube's colour too: a sleeper's changes as its void closes and as a
    // moving window brings other sleepers under the cube
    for CubePrimitive {
        pose: p, color: c, ..
    } in &mut e.cubes
    {
        pose(p, f);
        color(c, f);
    }
    for LinePrimitive {
        pose: p, points, ..
    } in &mut e.lines
    {
        pose(p, f);
        points.iter_mut().for_each(|v| vector(v, f));
    }
}

impl Numbers for SceneUpdate {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        for e in &mut self.entities {
            entity(e, f);
        }
    }
}

/// Per body: the bounce and pitch of the static start, less the car's mean
/// static wheel sink (so the car sits on the drawn rail).
fn static_reference(v: &StepView<'_>) -> Vec<(f64, f64)> {
    let veh = &v.model.vehicle;
    let cars = car_count(v.model);
    let mut sink = vec![(0.0, 0usize); cars];
    for (w, s) in veh.wheels.iter().zip(v.wheels) {
        sink[w.car].0 += s.wheel_z_m;
        sink[w.car].1 += 1;
    }
    veh.bodies
        .iter()
        .map(|b| {
            let (sum, n) = sink[b.car];
            let mean = if n > 0 { sum / n as f64 } else { 0.0 };
            (
                v.vehicle.u[b.bounce_dof] - mean,
                b.pitch_dof.map_or(0.0, |p| v.vehicle.u[p]),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use railvti_core::scenario::{
        Scenario, SleeperRange, SupportKind, SupportRamp, SupportSection,
    };

    fn model(f: impl FnOnce(&mut Scenario)) -> Model {
        let mut s = Scenario::default();
        f(&mut s);
        Model::build(&s).unwrap()
    }

    #[test]
    fn hanging_and_missing_sleepers_have_their_own_colours() {
        let m = model(|s| {
            s.track.support.kind = SupportKind::Discrete;
            s.track.support.sleepers = vec![
                SleeperRange {
                    from_m: 15.3,
                    to_m: 15.3,
                    void_mm: Some(1.0),
                    ..SleeperRange::default()
                },
                SleeperRange {
                    from_m: 15.9,
                    to_m: 15.9,
                    missing: Some(true),
                    ..SleeperRange::default()
                },
            ];
        });
        let b = <SceneBuilder as Source>::new(&m, &OutputSettings::default());
        let cubes = &b.update.entities[b.sleepers.unwrap()].cubes;
        let index = |x: f64| {
            m.layout
                .sleepers
                .iter()
                .position(|s| (s.x_m - x).abs() < 1e-9)
                .unwrap()
        };
        let at = |x: f64| cubes[index(x)].color;
        assert_eq!(at(15.3), HANGING_COLOR);
        assert_eq!(at(15.9), MISSING_COLOR);
        assert_eq!(at(14.7), SLEEPER_COLOR);
        // while its void carries
        let closed = sleeper_color(&m, &m.layout, index(15.3), 1e3);
        assert_eq!(closed, HANGING_CLOSED_COLOR);
        assert_eq!(
            sleeper_color(&m, &m.layout, index(14.7), 1e3),
            SLEEPER_COLOR
        );
        // discrete everywhere: no foundation strip
        assert!(b.update.entities.iter().all(|e| e.id != "support"));
        // the colours are numbers, so a template follows the filled message
        let mut filled = b.update.clone();
        let mut template = filled.clone();
        for e in &mut template.entities {
            for c in &mut e.cubes {
                c.color = Color::default();
            }
        }
        let mut values = Vec::new();
        filled.numbers(&mut |x| values.push(*x));
        let mut it = values.iter();
        template.numbers(&mut |x| *x = *it.next().unwrap());
        assert!(it.next().is_none());
        assert_eq!(template, filled);
    }

    #[test]
    fn the_support_strip_is_coloured_by_stretch() {
        let m = model(|s| {
            s.track.support.ramps = vec![SupportRamp {
                from_m: 10.0,
                to_m: 20.0,
                from_modulus_mpa: 20.0,
                to_modulus_mpa: 100.0,
                damping_kns_per_m2: None,
            }];
            s.track.support.sections = vec![
                SupportSection {
                    from_m: 20.0,
                    to_m: 24.0,
                    modulus_mpa: 100.0,
                    damping_kns_per_m2: None,
                    kind: None,
                },
                SupportSection {
                    from_m: 30.0,
                    to_m: 33.0,
                    modulus_mpa: 0.0,
                    damping_kns_per_m2: None,
                    kind: Some(SupportKind::Discrete),
                },
            ];
        });
        let b = <SceneBuilder as Source>::new(&m, &OutputSettings::default());
        let strip = b.update.entities.last().unwrap();
        assert_eq!(strip.id, "support");
        let n = strip.cubes.len();
        assert!((4..=SUPPORT_BOXES).contains(&n), "{n} boxes");
        // end to end over the foundation, none over the sleepers of 30-33 m
        let covered: f64 = strip.cubes.iter().map(|c| c.size.x).sum();
        assert!((covered - 36.0).abs() < 1e-6, "{covered}");
        assert!(strip.cubes.iter().all(|c| {
            let (a, b) = (
                c.pose.position.x - 0.5 * c.size.x,
                c.pose.position.x + 0.5 * c.size.x,
            );
            b <= 30.0 + 1e-9 || a >= 33.0 - 1e-9
        }));
        // softest purple at the start of the ramp, stiffest yellow after it
        let colour_at = |x: f64| {
            strip
                .cubes
                .iter()
                .find(|c| (c.pose.position.x - x).abs() <= 0.5 * c.size.x)
                .unwrap()
                .color
        };
        assert_eq!(colour_at(10.05), viridis(0.0));
        assert_eq!(colour_at(22.0), viridis(1.0));
        assert_ne!(colour_at(5.0), colour_at(15.0));
        assert!(
            strip
                .metadata
                .iter()
                .any(|kv| kv.key == "support_modulus_mpa_max" && kv.value == "100")
        );
        // the paper baseline: one box, the whole rail
        let base = <SceneBuilder as Source>::new(&model(|_| {}), &OutputSettings::default());
        let strip = base.update.entities.last().unwrap();
        assert_eq!((strip.id.as_str(), strip.cubes.len()), ("support", 1));
    }
}
