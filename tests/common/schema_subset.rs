//! A JSON Schema validator for exactly the keywords railvti's schemas use
//! (`schemas/`, draft 2020-12): `type`, `properties`, `required`,
//! `additionalProperties`, `items`, `minimum`, `maximum`, `enum`, `const` and
//! `oneOf`; `title`, `description`, `$comment`, `$schema` and `contentEncoding` are
//! annotations. Any other keyword is an error, so a schema that starts using
//! one fails the test instead of passing unchecked.
//!
//! Why not the `jsonschema` crate: every JSON Schema crate pulls in URL and
//! IDNA handling (ICU), whose proc-macros change `syn`'s features, and that
//! makes `cargo test --release` rebuild polars (about 20 minutes here) after
//! `cargo build --release` built it once; see docs/performance.md ("Build times"). The
//! tests of this file (`tests/mcap.rs`) show that it rejects each kind of
//! mismatch.

use serde_json::Value;

/// The keywords that carry no constraint.
const ANNOTATIONS: &[&str] = &[
    "title",
    "description",
    "$comment",
    "$schema",
    "contentEncoding",
];

/// Checks that `schema` uses only the supported keywords (recursively).
pub(crate) fn check_supported(schema: &Value, at: &str) -> Result<(), String> {
    let Some(obj) = schema.as_object() else {
        return match schema {
            Value::Bool(_) => Ok(()),
            _ => Err(format!("{at}: a schema must be an object or a boolean")),
        };
    };
    for (k, v) in obj {
        match k.as_str() {
            "properties" => {
                for (name, s) in v
                    .as_object()
                    .ok_or(format!("{at}.properties: not an object"))?
                {
                    check_supported(s, &format!("{at}.properties.{name}"))?;
                }
            }
            "items" | "additionalProperties" => check_supported(v, &format!("{at}.{k}"))?,
            "oneOf" => {
                for (i, s) in v
                    .as_array()
                    .ok_or(format!("{at}.oneOf: not an array"))?
                    .iter()
                    .enumerate()
                {
                    check_supported(s, &format!("{at}.oneOf[{i}]"))?;
                }
            }
            "type" | "required" | "minimum" | "maximum" | "enum" | "const" => {}
            k if ANNOTATIONS.contains(&k) => {}
            other => {
                return Err(format!(
                    "{at}: keyword `{other}` is not supported by the test validator"
                ));
            }
        }
    }
    Ok(())
}

fn type_matches(name: &str, v: &Value) -> bool {
    match name {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        // JSON Schema: an integer is a number with no fractional part
        "integer" => v.is_i64() || v.is_u64() || v.as_f64().is_some_and(|f| f.fract() == 0.0),
        _ => false,
    }
}

/// Validates `v` against `schema`; the error names the path of the first mismatch.
pub(crate) fn validate(schema: &Value, v: &Value, at: &str) -> Result<(), String> {
    let obj = match schema {
        Value::Bool(true) => return Ok(()),
        Value::Bool(false) => return Err(format!("{at}: no value is allowed here")),
        Value::Object(o) => o,
        _ => return Err(format!("{at}: bad schema")),
    };
    if let Some(t) = obj.get("type") {
        let names: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => return Err(format!("{at}: bad `type` in schema")),
        };
        if !names.iter().any(|n| type_matches(n, v)) {
            return Err(format!("{at}: {v} is not of type {t}"));
        }
    }
    if let Some(c) = obj.get("const")
        && c != v
    {
        return Err(format!("{at}: {v} is not the constant {c}"));
    }
    if let Some(e) = obj.get("enum")
        && !e.as_array().is_some_and(|e| e.contains(v))
    {
        return Err(format!("{at}: {v} is not one of {e}"));
    }
    if let Some(x) = v.as_f64() {
        if let Some(min) = obj.get("minimum").and_then(Value::as_f64)
            && x < min
        {
            return Err(format!("{at}: {x} is below the minimum {min}"));
        }
        if let Some(max) = obj.get("maximum").and_then(Value::as_f64)
            && x > max
        {
            return Err(format!("{at}: {x} is above the maximum {max}"));
        }
    }
    if let Some(m) = v.as_object() {
        let props = obj.get("properties").and_then(Value::as_object);
        if let Some(req) = obj.get("required").and_then(Value::as_array) {
            for r in req.iter().filter_map(Value::as_str) {
                if !m.contains_key(r) {
                    return Err(format!("{at}: required property `{r}` is missing"));
                }
            }
        }
        for (k, val) in m {
            match props.and_then(|p| p.get(k)) {
                Some(s) => validate(s, val, &format!("{at}.{k}"))?,
                None => {
                    if let Some(extra) = obj.get("additionalProperties") {
                        validate(extra, val, &format!("{at}.{k}"))?;
                    }
                }
            }
        }
    }
    if let (Some(items), Some(a)) = (obj.get("items"), v.as_array()) {
        for (i, x) in a.iter().enumerate() {
            validate(items, x, &format!("{at}[{i}]"))?;
        }
    }
    if let Some(one) = obj.get("oneOf").and_then(Value::as_array) {
        let n = one.iter().filter(|s| validate(s, v, at).is_ok()).count();
        if n != 1 {
            return Err(format!(
                "{at}: {v} matches {n} of the oneOf schemas, not exactly one"
            ));
        }
    }
    Ok(())
}
