//! The `railvti.peaks` metadata record: the [`ChannelPeaks`] of a run, written
//! by the run at the end of its log (from [`super::LivePeaks`]) and read back
//! by `railvti analyze` instead of the channels.
//!
//! Keys: `version` ([`VERSION`]: a log whose record has another version is
//! analyzed from its channels), `head` and `tail` (the cells as a JSON array
//! of `[name, type, text]`, type `f` float, `i` integer, `b` boolean, `s`
//! text, `n` null; floats in Rust's shortest round-trip form), `notes` (a
//! JSON array of texts), `contact.max_force_kn` and
//! `contact.first_max_force_kn` (empty if unknown, both absent without
//! contact forces), `max_rail_deflection_mm`, and `crc32` (of every other
//! key and value: MCAP metadata records carry no CRC of their own, so a
//! changed byte would otherwise go unnoticed).

use std::collections::BTreeMap;

use super::Cell;
use super::{ChannelPeaks, ContactFacts};

/// The name of the record.
pub const PEAKS_RECORD: &str = "railvti.peaks";
/// The version of the peaks this program computes: bump it whenever a peak's
/// definition, name or order changes, so older records are not trusted.
pub const VERSION: &str = "1";

fn number(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v:?}"))
}

fn parse_number(key: &str, text: &str) -> Result<Option<f64>, String> {
    if text.is_empty() {
        return Ok(None);
    }
    text.parse::<f64>()
        .map(Some)
        .map_err(|e| format!("key `{key}` = `{text}`: {e}"))
}

fn cells_json(cells: &[(String, Cell)]) -> String {
    let list: Vec<[String; 3]> = cells
        .iter()
        .map(|(name, cell)| {
            let (kind, text) = match cell {
                Cell::Float(v) => ("f", format!("{v:?}")),
                Cell::Int(v) => ("i", v.to_string()),
                Cell::Bool(v) => ("b", v.to_string()),
                Cell::Str(s) => ("s", s.to_string()),
                Cell::Null | Cell::List(_) => ("n", String::new()),
            };
            [name.clone(), kind.to_string(), text]
        })
        .collect();
    serde_json::to_string(&list).unwrap_or_default()
}

fn cells_from_json(key: &str, text: &str) -> Result<Vec<(String, Cell)>, String> {
    let list: Vec<[String; 3]> =
        serde_json::from_str(text).map_err(|e| format!("key `{key}`: {e}"))?;
    list.into_iter()
        .map(|[name, kind, value]| {
            let bad = |e: &dyn std::fmt::Display| {
                format!("key `{key}`, cell `{name}` = `{value}` ({kind}): {e}")
            };
            let cell = match kind.as_str() {
                "f" => Cell::Float(value.parse().map_err(|e| bad(&e))?),
                "i" => Cell::Int(value.parse().map_err(|e| bad(&e))?),
                "b" => Cell::Bool(value.parse().map_err(|e| bad(&e))?),
                "s" => Cell::Str(value.as_str().into()),
                "n" => Cell::Null,
                _ => return Err(bad(&"unknown type")),
            };
            Ok((name, cell))
        })
        .collect()
}

/// The record's key-value map.
pub fn to_metadata(p: &ChannelPeaks) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("version".into(), VERSION.into());
    m.insert("head".into(), cells_json(&p.head));
    m.insert("tail".into(), cells_json(&p.tail));
    m.insert(
        "notes".into(),
        serde_json::to_string(&p.notes).unwrap_or_default(),
    );
    if let Some(c) = &p.contact {
        m.insert("contact.max_force_kn".into(), number(c.max_force_kn));
        m.insert(
            "contact.first_max_force_kn".into(),
            number(c.first_max_force_kn),
        );
    }
    m.insert(
        "max_rail_deflection_mm".into(),
        number(p.max_rail_deflection_mm),
    );
    m.insert(CRC_KEY.into(), crc_of(&m).to_string());
    m
}

/// The key of the record's own checksum.
const CRC_KEY: &str = "crc32";

/// CRC-32 of every key and value but [`CRC_KEY`], in key order.
fn crc_of(m: &BTreeMap<String, String>) -> u32 {
    let mut h = crc32fast::Hasher::new();
    for (k, v) in m.iter().filter(|(k, _)| *k != CRC_KEY) {
        h.update(k.as_bytes());
        h.update(&[0]);
        h.update(v.as_bytes());
        h.update(&[0]);
    }
    h.finalize()
}

/// The peaks of a record; `Ok(None)` if it was written by another version of
/// the peaks, an error naming the key if it does not parse.
pub fn from_metadata(m: &BTreeMap<String, String>) -> Result<Option<ChannelPeaks>, String> {
    if m.get("version").map(String::as_str) != Some(VERSION) {
        return Ok(None);
    }
    let text = |k: &str| m.get(k).ok_or_else(|| format!("key `{k}` is missing"));
    let crc = crc_of(m).to_string();
    if text(CRC_KEY)? != &crc {
        return Err(format!(
            "key `{CRC_KEY}` = `{}`, but the record's CRC is {crc}: it was changed",
            text(CRC_KEY)?
        ));
    }
    let contact = match (
        m.get("contact.max_force_kn"),
        m.get("contact.first_max_force_kn"),
    ) {
        (Some(max), Some(first)) => Some(ContactFacts {
            max_force_kn: parse_number("contact.max_force_kn", max)?,
            first_max_force_kn: parse_number("contact.first_max_force_kn", first)?,
        }),
        _ => None,
    };
    Ok(Some(ChannelPeaks {
        head: cells_from_json("head", text("head")?)?,
        tail: cells_from_json("tail", text("tail")?)?,
        notes: serde_json::from_str(text("notes")?).map_err(|e| format!("key `notes`: {e}"))?,
        contact,
        max_rail_deflection_mm: parse_number(
            "max_rail_deflection_mm",
            text("max_rail_deflection_mm")?,
        )?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_exactly() {
        let p = ChannelPeaks {
            head: vec![
                ("a".into(), Cell::Float(0.1 + 0.2)),
                ("a.t_s".into(), Cell::Float(1e-300)),
                ("a.x_m".into(), Cell::Null),
                ("a.wheel".into(), Cell::Str("car1.wheel\"1\"".into())),
            ],
            tail: vec![
                ("n".into(), Cell::Int(-3)),
                ("b".into(), Cell::Bool(true)),
                ("c".into(), Cell::Float(-0.0)),
            ],
            notes: vec!["a note".into()],
            contact: Some(ContactFacts {
                max_force_kn: Some(147.52906518128208),
                first_max_force_kn: None,
            }),
            max_rail_deflection_mm: Some(5.669277647684928),
        };
        let back = from_metadata(&to_metadata(&p)).unwrap().unwrap();
        assert_eq!(back, p);
        let none = ChannelPeaks::default();
        assert_eq!(from_metadata(&to_metadata(&none)).unwrap().unwrap(), none);
    }

    #[test]
    fn another_version_is_not_trusted_and_damage_is_named() {
        let mut m = to_metadata(&ChannelPeaks::default());
        m.insert("head".into(), r#"[["a","f","x1"]]"#.into());
        let e = from_metadata(&m).unwrap_err();
        assert!(e.contains("crc32") && e.contains("changed"), "{e}");
        m.insert(CRC_KEY.into(), crc_of(&m).to_string());
        let e = from_metadata(&m).unwrap_err();
        assert!(
            e.contains("`head`") && e.contains("`a`") && e.contains("x1"),
            "{e}"
        );
        m.insert("version".into(), "0".into());
        assert_eq!(from_metadata(&m).unwrap(), None);
    }
}
