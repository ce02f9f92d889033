//! The channels of a railvti log and their JSON Schemas, embedded from
//! `schemas/` at build time. Every channel uses schema encoding `jsonschema`
//! and message encoding `json`; `schemas/README.md` documents every field.

/// MCAP schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";

/// Topic of the vehicle state.
pub const VEHICLE_STATE: &str = "/vehicle/state";
/// Topic of the wheel-rail contact.
pub const WHEEL_RAIL: &str = "/contact/wheel_rail";
/// Topic of the rail axial force.
pub const AXIAL_FORCE: &str = "/rail/axial_force";
/// Topic of the rail deflection profile.
pub const RAIL_DEFLECTION: &str = "/rail/deflection";
/// Topic of the track probes.
pub const TRACK_PROBES: &str = "/track/probes";
/// Topic of the solver diagnostics.
pub const SOLVER_STEP: &str = "/solver/step";
/// Topic of the Foxglove 3D scene.
pub const SCENE: &str = "/foxglove/scene";

/// One channel: its topic and the schema of its messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChannelSpec {
    /// MCAP topic.
    pub topic: &'static str,
    /// MCAP schema name (`railvti.<Type>`, or `foxglove.SceneUpdate`).
    pub schema_name: &'static str,
    /// JSON Schema text.
    pub schema: &'static str,
}

/// Every channel of a railvti log, in the order they are registered.
pub const CHANNELS: [ChannelSpec; 7] = [
    ChannelSpec {
        topic: VEHICLE_STATE,
        schema_name: "railvti.VehicleState",
        schema: include_str!("../../../schemas/railvti.VehicleState.json"),
    },
    ChannelSpec {
        topic: WHEEL_RAIL,
        schema_name: "railvti.WheelRailContact",
        schema: include_str!("../../../schemas/railvti.WheelRailContact.json"),
    },
    ChannelSpec {
        topic: AXIAL_FORCE,
        schema_name: "railvti.AxialForce",
        schema: include_str!("../../../schemas/railvti.AxialForce.json"),
    },
    ChannelSpec {
        topic: RAIL_DEFLECTION,
        schema_name: "railvti.RailDeflection",
        schema: include_str!("../../../schemas/railvti.RailDeflection.json"),
    },
    ChannelSpec {
        topic: TRACK_PROBES,
        schema_name: "railvti.TrackProbes",
        schema: include_str!("../../../schemas/railvti.TrackProbes.json"),
    },
    ChannelSpec {
        topic: SOLVER_STEP,
        schema_name: "railvti.SolverStep",
        schema: include_str!("../../../schemas/railvti.SolverStep.json"),
    },
    ChannelSpec {
        topic: SCENE,
        schema_name: "foxglove.SceneUpdate",
        schema: include_str!("../../../schemas/foxglove.SceneUpdate.json"),
    },
];

/// The channel of `topic`, if it is one of ours.
pub fn channel(topic: &str) -> Option<&'static ChannelSpec> {
    CHANNELS.iter().find(|c| c.topic == topic)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_is_json_titled_with_its_name() {
        for c in &CHANNELS {
            let v: serde_json::Value =
                serde_json::from_str(c.schema).unwrap_or_else(|e| panic!("{}: {e}", c.schema_name));
            assert_eq!(v["title"], c.schema_name, "{}", c.topic);
            assert_eq!(v["type"], "object");
        }
    }

    #[test]
    fn every_railvti_field_states_a_unit_or_meaning() {
        fn walk(name: &str, v: &serde_json::Value) {
            if let Some(props) = v.get("properties").and_then(|p| p.as_object()) {
                for (k, p) in props {
                    let d = p.get("description").and_then(|d| d.as_str()).unwrap_or("");
                    assert!(!d.is_empty(), "{name}.{k} has no description");
                    let numeric = |t: &serde_json::Value| {
                        matches!(
                            t.get("type").and_then(|t| t.as_str()),
                            Some("number" | "integer")
                        )
                    };
                    if numeric(p) || p.get("items").is_some_and(numeric) {
                        assert!(
                            d.contains('(') && d.contains(')'),
                            "{name}.{k}: no (unit) in `{d}`"
                        );
                    }
                    walk(&format!("{name}.{k}"), p);
                }
            }
            if let Some(items) = v.get("items") {
                walk(name, items);
            }
        }
        for c in CHANNELS
            .iter()
            .filter(|c| c.schema_name.starts_with("railvti."))
        {
            walk(c.schema_name, &serde_json::from_str(c.schema).unwrap());
        }
    }
}
