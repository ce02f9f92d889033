//! The JSON Schemas of a railvti log's channels, embedded from `schemas/` at
//! build time by the channel definitions ([`crate::channels`]), and the
//! topics by name. Every channel uses schema encoding `jsonschema` and message
//! encoding `json`; `schemas/README.md` documents every field.

pub use crate::channels::{CHANNELS, ChannelDef, MESSAGE_ENCODING, SCHEMA_ENCODING, channel};

/// Topic of the rail axial force.
pub use crate::channels::axial::TOPIC as AXIAL_FORCE;
/// Topic of the wheel-rail contact.
pub use crate::channels::contact::TOPIC as WHEEL_RAIL;
/// Topic of the rail deflection profile.
pub use crate::channels::deflection::TOPIC as RAIL_DEFLECTION;
/// Topic of the envelopes along the line.
pub use crate::channels::envelope::TOPIC as LINE_ENVELOPE;
/// Topic of the track probes.
pub use crate::channels::probes::TOPIC as TRACK_PROBES;
/// Topic of the Foxglove 3D scene.
pub use crate::channels::scene::TOPIC as SCENE;
/// Topic of the solver diagnostics.
pub use crate::channels::solver::TOPIC as SOLVER_STEP;
/// Topic of the vehicle state.
pub use crate::channels::vehicle::TOPIC as VEHICLE_STATE;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_is_json_titled_with_its_name() {
        for c in &CHANNELS {
            let v: serde_json::Value = serde_json::from_str(&c.schema_text())
                .unwrap_or_else(|e| panic!("{}: {e}", c.schema_name));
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
                    // a doc comment's rustdoc link would leak into the schema
                    assert!(!d.contains("[`"), "{name}.{k}: a rustdoc link in `{d}`");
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
            walk(
                c.schema_name,
                &serde_json::from_str(&c.schema_text()).unwrap(),
            );
        }
    }
}
