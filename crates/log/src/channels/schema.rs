//! A channel's JSON Schema, derived from its message type (schemars, as the
//! foxglove SDK's `Encode` does): the doc comments are the descriptions,
//! `#[schemars(range(..))]` gives `minimum`/`maximum`, and the fields keep
//! the order they are declared in. `schemas/*.json` are these texts, written
//! by the bless step and checked by `tests/channels.rs`; Foxglove's own
//! schemas (the scene) are vendored as Foxglove publishes them.

use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde_json::{Map, Value};

/// Where a channel's schema text comes from.
#[derive(Clone, Copy)]
pub enum Schema {
    /// Derived from the message type (railvti's own messages).
    Derived(fn(&str) -> String),
    /// Foxglove's published schema, embedded as it is.
    Vendored(&'static str),
}

impl Schema {
    /// The schema of message type `T`.
    pub const fn of<T: JsonSchema>() -> Self {
        Self::Derived(derive::<T>)
    }

    /// The schema's text, titled `schema_name`.
    pub fn text(&self, schema_name: &str) -> String {
        match self {
            Self::Derived(f) => f(schema_name),
            Self::Vendored(text) => (*text).to_owned(),
        }
    }
}

/// The JSON Schema (draft 2020-12) of `T` as written, titled `schema_name`:
/// nested types inline (Foxglove reads no `$ref`), no `format` hints, wrapped
/// doc lines joined, `null` alternatives for numbers that may be missing.
pub(super) fn derive<T: JsonSchema>(schema_name: &str) -> String {
    let generator = SchemaSettings::draft2020_12()
        .for_serialize()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let mut root = generator.into_root_schema_for::<T>().to_value();
    tidy(&mut root, 0);
    let mut top = Map::new();
    if let Value::Object(mut o) = root {
        top.insert("$schema".into(), o.remove("$schema").unwrap_or(Value::Null));
        top.insert("title".into(), schema_name.into());
        o.remove("title");
        top.extend(o);
    }
    let mut text = serde_json::to_string_pretty(&Value::Object(top)).expect("a JSON value");
    text.push('\n');
    text
}

/// Deepest nesting of a message schema walked (messages nest three deep).
const MAX_DEPTH: usize = 16;

/// Puts each schema's keys in one order (what, then shape, then bounds) and
/// drops what Foxglove and readers do not use.
fn tidy(v: &mut Value, depth: usize) {
    if depth > MAX_DEPTH {
        return;
    }
    match v {
        Value::Object(o) => {
            o.remove("format");
            one_of_names_to_enum(o);
            if let Some(Value::String(d)) = o.get_mut("description") {
                *d = join_lines(d);
            }
            for (_, child) in o.iter_mut() {
                tidy(child, depth + 1);
            }
            const ORDER: [&str; 12] = [
                "title",
                "description",
                "type",
                "additionalProperties",
                "required",
                "properties",
                "items",
                "enum",
                "const",
                "minimum",
                "maximum",
                "default",
            ];
            let mut sorted = Map::new();
            for k in ORDER {
                if let Some(x) = o.remove(k) {
                    sorted.insert(k.into(), x);
                }
            }
            sorted.append(o);
            *o = sorted;
        }
        Value::Array(a) => a.iter_mut().for_each(|x| tidy(x, depth + 1)),
        _ => {}
    }
}

/// A unit enum whose variants have doc comments comes out as `oneOf` one
/// `const` each: written as the plain string `enum` Foxglove reads (the
/// field's description says what each name means).
fn one_of_names_to_enum(o: &mut Map<String, Value>) {
    let Some(Value::Array(variants)) = o.get("oneOf") else {
        return;
    };
    let names: Option<Vec<Value>> = variants
        .iter()
        .map(|v| v.get("const").filter(|c| c.is_string()).cloned())
        .collect();
    if let Some(names) = names {
        o.remove("oneOf");
        o.insert("type".into(), "string".into());
        o.insert("enum".into(), Value::Array(names));
    }
}

/// A doc comment's lines as one paragraph (blank lines stay paragraph breaks).
fn join_lines(doc: &str) -> String {
    doc.split("\n\n")
        .map(|p| p.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("\n\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A demo message.
    #[derive(JsonSchema, serde::Serialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Demo {
        /// Second, declared
        /// over two lines (s).
        #[schemars(range(min = 0))]
        z_s: f64,
        /// First (m).
        a_m: Option<f64>,
        /// Maybe (N).
        #[serde(skip_serializing_if = "Option::is_none")]
        #[schemars(with = "f64")]
        maybe_n: Option<f64>,
        /// Which one.
        kind: Kind,
    }

    /// A unit enum with documented variants.
    #[derive(JsonSchema, serde::Serialize)]
    #[serde(rename_all = "snake_case")]
    #[allow(dead_code)]
    enum Kind {
        /// The first.
        OneKind,
        /// The other.
        Another,
    }

    #[test]
    fn fields_keep_their_order_docs_and_ranges() {
        let text = derive::<Demo>("railvti.Demo");
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["title"], "railvti.Demo");
        assert_eq!(v["description"], "A demo message.");
        assert_eq!(v["additionalProperties"], false);
        let keys: Vec<&String> = v["properties"].as_object().unwrap().keys().collect();
        assert_eq!(keys, ["z_s", "a_m", "maybe_n", "kind"]);
        assert_eq!(v["required"], serde_json::json!(["z_s", "a_m", "kind"]));
        assert_eq!(v["properties"]["maybe_n"]["type"], "number");
        let kind = &v["properties"]["kind"];
        assert_eq!(kind["type"], "string");
        assert_eq!(kind["enum"], serde_json::json!(["one_kind", "another"]));
        assert!(kind.get("oneOf").is_none(), "{text}");
        let z = &v["properties"]["z_s"];
        assert_eq!(z["description"], "Second, declared over two lines (s).");
        assert_eq!(z["minimum"], 0.0);
        assert!(z.get("format").is_none(), "{text}");
        assert_eq!(
            v["properties"]["a_m"]["type"],
            serde_json::json!(["number", "null"])
        );
    }
}
