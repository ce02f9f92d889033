//! The docs derived from the registry: the channel table and the field
//! tables of `schemas/README.md`, generated from [`CHANNELS`] and the schemas
//! they embed. The README keeps each generated part between the markers
//! `<!-- generated:NAME -->` and `<!-- end:NAME -->`; a test compares them
//! with what is generated here (`RAILVTI_BLESS=1 cargo test --test tests channels`
//! rewrites them).

use std::fmt::Write;

use super::{CHANNELS, ChannelDef};
use crate::output_settings::OutputSettings;
use crate::rates::{Period, Rate};
use railvti_core::scenario::Scenario;
use serde_json::Value as Json;

/// Name of the README's generated channel table.
pub const TABLE: &str = "channels";
/// Name of the README's generated message sections.
pub const MESSAGES: &str = "messages";
/// Name of the README's generated rates table.
pub const RATES: &str = "rates";

/// The period of `rate` with the default settings, and the setting's value.
fn default_period(rate: Rate) -> (Period, Option<String>) {
    let s = Scenario::default();
    let output = OutputSettings::default();
    let period = rate
        .period(&output, s.solver.dt_s)
        .unwrap_or(Period::Every(1));
    let value = rate
        .key()
        .and_then(|k| crate::rates::output_setting(&output, k))
        .map(|v| match v {
            toml::Value::Float(x) => x.to_string(),
            other => other.to_string(),
        });
    (period, value)
}

/// The default rate, as the channel table states it.
fn rate_cell(rate: Rate) -> String {
    match (rate, default_period(rate)) {
        (Rate::OnChange, _) | (_, (Period::OnChange, _)) => "at the start and on change".into(),
        (Rate::AtEnd, _) | (_, (Period::AtEnd, _)) => "at the end of the run".into(),
        (Rate::PerEvent, _) | (_, (Period::PerEvent, _)) => "one per event".into(),
        (Rate::EveryNSteps(_), (Period::Every(1), _)) => "every step".into(),
        (Rate::EveryNSteps(_), (Period::Every(n), _)) => format!("every {n} steps"),
        (Rate::Hz(_), (Period::Every(n), hz)) => {
            let steps = if n == 1 {
                "every step".into()
            } else {
                format!("every {n} steps")
            };
            format!("{} Hz ({steps})", hz.unwrap_or_default())
        }
    }
}

/// The rate line of a channel's section.
fn rate_line(rate: Rate) -> String {
    let (period, value) = default_period(rate);
    let value = value.unwrap_or_default();
    match (rate, period) {
        (Rate::EveryNSteps(key), Period::Every(n)) => {
            let every = if n == 1 { ": every step" } else { "" };
            format!("Rate: every `output.{key}` steps (default {value}{every}).")
        }
        (Rate::Hz(key), Period::Every(n)) => format!(
            "Rate: `output.{key}` of simulated time, rounded to whole steps (default {value} Hz: every {n} steps)."
        ),
        (Rate::AtEnd, _) | (_, Period::AtEnd) => "Rate: once, at the end of the run, whatever its status (complete, interrupted, diverged), from every step of the run.".into(),
        (Rate::PerEvent, _) | (_, Period::PerEvent) => "Rate: one message per event, after the step that completes it (its `timestamp` is that step's), and at the end of the run, whatever its status, one per event still open.".into(),
        _ => "Rate: at step 0 and whenever its value changes.".into(),
    }
}

/// The channel table: channel, schema, default rate, what.
pub fn markdown_table() -> String {
    let mut s = String::from("| channel | schema | default rate | what |\n|---|---|---|---|\n");
    for c in &CHANNELS {
        let _ = writeln!(
            s,
            "| `{}` | `{}` | {} | {} |",
            c.topic,
            c.schema_name,
            rate_cell(c.rate),
            c.what
        );
    }
    s
}

/// The rates table: every `[output]` setting, its default, the channels whose
/// rate it sets and what it means (the setting's doc comment).
pub fn rates_table() -> String {
    let schema = serde_json::to_value(schemars::schema_for!(OutputSettings)).unwrap_or_default();
    let defaults = OutputSettings::default().to_table();
    let mut s = String::from("| key | default | channels | what |\n|---|---|---|---|\n");
    let Some(fields) = schema["properties"].as_object() else {
        return s;
    };
    for (key, field) in fields {
        let default = match defaults.get(key) {
            Some(toml::Value::Float(x)) => x.to_string(),
            Some(other) => other.to_string(),
            None => String::new(),
        };
        let topics: Vec<String> = CHANNELS
            .iter()
            .filter(|c| c.rate.key() == Some(key.as_str()))
            .map(|c| format!("`{}`", c.topic))
            .collect();
        let what = field["description"]
            .as_str()
            .unwrap_or("")
            .replace('\n', " ");
        let _ = writeln!(
            s,
            "| `{key}` | {default} | {} | {what} |",
            topics.join(", ")
        );
    }
    s
}

/// The type column of a field.
fn type_cell(p: &Json) -> String {
    let t = p.get("type").and_then(Json::as_str).unwrap_or("");
    if t == "object" {
        let names: Vec<&str> = p
            .get("properties")
            .and_then(Json::as_object)
            .map(|o| o.iter().map(|(k, _)| k.as_str()).collect())
            .unwrap_or_default();
        format!("object {{{}}}", names.join(", "))
    } else if let Some(items) = p.get("items").filter(|_| t == "array") {
        match items.get("type").and_then(Json::as_str) {
            Some("object") => "array of objects".into(),
            Some(t) => format!("array of {t}"),
            None => "array".into(),
        }
    } else if let Some(e) = p.get("enum").and_then(Json::as_array) {
        let e: Vec<&str> = e.iter().filter_map(Json::as_str).collect();
        format!("{t}: {}", e.join(" / "))
    } else if let Some(c) = p.get("const").and_then(Json::as_str) {
        format!("{t} \"{c}\"")
    } else {
        t.into()
    }
}

/// The rows of the fields of `schema` under `prefix`, in schema order: an
/// array of objects as `name[]` and then its fields, an object as `name` and
/// its fields (but a timestamp as one row).
fn field_rows(schema: &Json, prefix: &str, out: &mut String) {
    let required: Vec<&str> = schema
        .get("required")
        .and_then(Json::as_array)
        .map(|r| r.iter().filter_map(Json::as_str).collect())
        .unwrap_or_default();
    let Some(props) = schema.get("properties").and_then(Json::as_object) else {
        return;
    };
    for (k, p) in props {
        let name = format!("{prefix}{k}");
        let mut d = p
            .get("description")
            .and_then(Json::as_str)
            .unwrap_or("")
            .to_string();
        if !required.contains(&k.as_str()) {
            d.push_str(" *(optional)*");
        }
        let is_object = |v: &Json| v.get("type").and_then(Json::as_str) == Some("object");
        match p.get("items").filter(|i| is_object(i)) {
            Some(items) => {
                let _ = writeln!(out, "| `{name}[]` | {} | {d} |", type_cell(p));
                field_rows(items, &format!("{name}[]."), out);
            }
            None => {
                let _ = writeln!(out, "| `{name}` | {} | {d} |", type_cell(p));
                if is_object(p) && k != "timestamp" {
                    field_rows(p, &format!("{name}."), out);
                }
            }
        }
    }
}

/// The section of one channel: heading, rate, the schema's description and
/// a table of every field (None for a schema that is not JSON).
pub fn message_section(c: &ChannelDef) -> Option<String> {
    let schema: Json = serde_json::from_str(&c.schema_text()).ok()?;
    let mut s = format!(
        "### `{}` — `{}`\n\n{}\n\n",
        c.topic,
        c.schema_name,
        rate_line(c.rate)
    );
    if let Some(d) = schema.get("description").and_then(Json::as_str) {
        let _ = write!(s, "{d}\n\n");
    }
    s.push_str("| field | type | meaning (unit) |\n|---|---|---|\n");
    field_rows(&schema, "", &mut s);
    Some(s)
}

/// The sections of every railvti channel (the Foxglove scene is described by hand).
pub fn message_sections() -> String {
    CHANNELS
        .iter()
        .filter(|c| c.schema_name.starts_with("railvti."))
        .filter_map(message_section)
        .collect::<Vec<_>>()
        .join("\n")
}

/// `text` with the part between the markers of `name` replaced by
/// `generated` (set off by blank lines); None if `text` lacks the markers.
pub fn splice(text: &str, name: &str, generated: &str) -> Option<String> {
    let (open, close) = (
        format!("<!-- generated:{name} -->\n"),
        format!("<!-- end:{name} -->"),
    );
    let start = text.find(&open)? + open.len();
    let end = start + text[start..].find(&close)?;
    Some(format!("{}\n{generated}\n{}", &text[..start], &text[end..]))
}

/// `text` with every generated part brought up to date (None: a marker is missing).
pub fn regenerate(text: &str) -> Option<String> {
    let text = splice(text, TABLE, &markdown_table())?;
    let text = splice(&text, RATES, &rates_table())?;
    splice(&text, MESSAGES, &message_sections())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_states_the_default_rates() {
        let t = markdown_table();
        assert!(
            t.contains("| `/vehicle/state` | `railvti.VehicleState` | every step |"),
            "{t}"
        );
        assert!(t.contains("| 500 Hz (every 40 steps) |"), "{t}");
        assert!(t.contains("| at the start and on change |"), "{t}");
        assert_eq!(t.lines().count(), CHANNELS.len() + 2);
    }

    #[test]
    fn sections_list_optional_fields() {
        let s = message_sections();
        assert!(
            s.contains("| `cars[].bodies[].pitch_rad` | number |"),
            "{s}"
        );
        assert!(s.contains("*(optional)*"));
        assert!(s.contains("| `origin` | string: temperature_change / given_force / none |"));
        assert!(!s.contains("foxglove.SceneUpdate"));
    }

    #[test]
    fn splice_replaces_between_markers() {
        let text = "a\n<!-- generated:x -->\nold\n<!-- end:x -->\nb";
        assert_eq!(
            splice(text, "x", "new\n").as_deref(),
            Some("a\n<!-- generated:x -->\n\nnew\n\n<!-- end:x -->\nb")
        );
        assert_eq!(splice(text, "y", ""), None);
    }
}
