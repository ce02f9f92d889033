//! Flattens one JSON message into table rows, whatever its schema:
//! - nested objects become dotted column names (`carbody.bounce_m`);
//! - arrays of numbers become list columns (`x_m`, `w_m` of `/rail/deflection`);
//! - arrays of objects (per wheel, probe, body) become one row per element,
//!   with the element's fields prefixed by the array's name (`wheels.force_n`)
//!   and its position in `<array>.index`; the message's own fields repeat on
//!   every row. Two such arrays in one message give rows for each array in
//!   turn (never their cross product), so a row belongs to exactly one
//!   element and the other array's columns are null on it;
//! - any other array (of text, of arrays, mixed) is kept as its JSON text;
//! - columns come in the order the message's fields first appear.
//!
//! So the loader keeps working when the schemas are refined, and a peak finds
//! its field by name (see [`super::fields`]).

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::Value;

use super::table::{Cell, TableBuilder};

/// The name of the column holding an array element's position.
pub const INDEX_SUFFIX: &str = "index";

/// Parses one JSON message and appends its rows to `table`; `fixed` cells
/// (the log time) go first on every row. Returns the number of rows added.
///
/// The message is walked once by serde (no `Value` tree); column names are
/// looked up in a path buffer, so a known column costs no allocation.
pub fn push_json(
    table: &mut TableBuilder,
    json: &[u8],
    fixed: &[(&str, Cell)],
) -> Result<usize, serde_json::Error> {
    let mut base: Vec<(usize, Cell)> = fixed
        .iter()
        .map(|(n, c)| (table.column_index(n), c.clone()))
        .collect();
    let mut collected = Collected::default();
    let mut ctx = Ctx {
        table,
        path: String::new(),
    };
    let mut de = serde_json::Deserializer::from_slice(json);
    ValueSeed {
        ctx: &mut ctx,
        into: &mut collected,
    }
    .deserialize(&mut de)?;
    de.end()?;
    Ok(emit(ctx.table, &collected, &mut base))
}

/// What one JSON object holds, with its columns resolved.
#[derive(Debug, Default)]
struct Collected {
    /// Scalar and list fields (column, value).
    scalars: Vec<(usize, Cell)>,
    /// Arrays of objects, each with its index column.
    arrays: Vec<(usize, Vec<Collected>)>,
}

/// Rows of `c`, each starting with `base`.
fn emit(table: &mut TableBuilder, c: &Collected, base: &mut Vec<(usize, Cell)>) -> usize {
    let mark = base.len();
    base.extend(c.scalars.iter().cloned());
    let mut rows = 0;
    if c.arrays.iter().all(|(_, items)| items.is_empty()) {
        for (i, cell) in base.iter() {
            table.set_at(*i, cell.clone());
        }
        table.end_row();
        rows = 1;
    } else {
        for (index_col, items) in &c.arrays {
            for (i, e) in items.iter().enumerate() {
                base.push((*index_col, Cell::Int(i as i64)));
                rows += emit(table, e, base);
                base.pop();
            }
        }
    }
    base.truncate(mark);
    rows
}

struct Ctx<'t> {
    table: &'t mut TableBuilder,
    /// Dotted path of the value being read.
    path: String,
}

impl Ctx<'_> {
    fn column(&mut self) -> usize {
        let name = if self.path.is_empty() {
            "value"
        } else {
            self.path.as_str()
        };
        self.table.column_index(name)
    }

    fn index_column(&mut self) -> usize {
        let mark = self.path.len();
        if !self.path.is_empty() {
            self.path.push('.');
        }
        self.path.push_str(INDEX_SUFFIX);
        let i = self.table.column_index(&self.path);
        self.path.truncate(mark);
        i
    }
}

/// Reads a value at `ctx.path` into `into`.
struct ValueSeed<'a, 't> {
    ctx: &'a mut Ctx<'t>,
    into: &'a mut Collected,
}

impl<'de> DeserializeSeed<'de> for ValueSeed<'_, '_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl ValueSeed<'_, '_> {
    fn scalar(self, cell: Cell) {
        let i = self.ctx.column();
        self.into.scalars.push((i, cell));
    }
}

impl<'de> Visitor<'de> for ValueSeed<'_, '_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<(), E> {
        self.scalar(Cell::Bool(v));
        Ok(())
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<(), E> {
        self.scalar(Cell::Int(v));
        Ok(())
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<(), E> {
        self.scalar(i64::try_from(v).map_or(Cell::Float(v as f64), Cell::Int));
        Ok(())
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<(), E> {
        self.scalar(Cell::Float(v));
        Ok(())
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<(), E> {
        self.scalar(Cell::Str(v.to_string()));
        Ok(())
    }
    fn visit_string<E: de::Error>(self, v: String) -> Result<(), E> {
        self.scalar(Cell::Str(v));
        Ok(())
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.scalar(Cell::Null);
        Ok(())
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        self.scalar(Cell::Null);
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mark = self.ctx.path.len();
        while map
            .next_key_seed(KeySeed {
                path: &mut self.ctx.path,
            })?
            .is_some()
        {
            map.next_value_seed(ValueSeed {
                ctx: &mut *self.ctx,
                into: &mut *self.into,
            })?;
            self.ctx.path.truncate(mark);
        }
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut items = Vec::new();
        while let Some(e) = seq.next_element_seed(ElementSeed {
            ctx: &mut *self.ctx,
        })? {
            items.push(e);
        }
        if items.is_empty() {
            // No element, no row and no type: nothing to record.
        } else if items.iter().all(|e| matches!(e, Element::Object(_))) {
            let objects = items
                .into_iter()
                .filter_map(|e| {
                    if let Element::Object(c) = e {
                        Some(c)
                    } else {
                        None
                    }
                })
                .collect();
            let index = self.ctx.index_column();
            self.into.arrays.push((index, objects));
        } else if items
            .iter()
            .all(|e| matches!(e, Element::Number(_) | Element::Other(Value::Null)))
        {
            let list = items
                .iter()
                .map(|e| {
                    if let Element::Number(f) = e {
                        *f
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            self.scalar(Cell::List(list));
        } else {
            let text = Value::Array(
                items
                    .into_iter()
                    .map(|e| match e {
                        Element::Number(f) => {
                            serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)
                        }
                        Element::Object(_) => Value::String("{..}".into()),
                        Element::Other(v) => v,
                    })
                    .collect(),
            )
            .to_string();
            self.scalar(Cell::Str(text));
        }
        Ok(())
    }
}

/// Appends `.key` to the path.
struct KeySeed<'a> {
    path: &'a mut String,
}

impl<'de> DeserializeSeed<'de> for KeySeed<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for KeySeed<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a field name")
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<(), E> {
        if !self.path.is_empty() {
            self.path.push('.');
        }
        self.path.push_str(v);
        Ok(())
    }
}

/// One element of an array.
enum Element {
    Number(f64),
    Object(Collected),
    /// Anything else (text, boolean, null, a nested array), kept as JSON.
    Other(Value),
}

struct ElementSeed<'a, 't> {
    ctx: &'a mut Ctx<'t>,
}

impl<'de> DeserializeSeed<'de> for ElementSeed<'_, '_> {
    type Value = Element;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Element, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for ElementSeed<'_, '_> {
    type Value = Element;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array element")
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Element, E> {
        Ok(Element::Number(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Element, E> {
        Ok(Element::Number(v as f64))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Element, E> {
        Ok(Element::Number(v))
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Element, E> {
        Ok(Element::Other(Value::Bool(v)))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Element, E> {
        Ok(Element::Other(Value::String(v.to_string())))
    }
    fn visit_string<E: de::Error>(self, v: String) -> Result<Element, E> {
        Ok(Element::Other(Value::String(v)))
    }
    fn visit_unit<E: de::Error>(self) -> Result<Element, E> {
        Ok(Element::Other(Value::Null))
    }
    fn visit_none<E: de::Error>(self) -> Result<Element, E> {
        Ok(Element::Other(Value::Null))
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Element, A::Error> {
        // The index column first, so it comes before the element's fields.
        self.ctx.index_column();
        let mut c = Collected::default();
        ValueSeed {
            ctx: self.ctx,
            into: &mut c,
        }
        .visit_map(map)?;
        Ok(Element::Object(c))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Element, A::Error> {
        let v =
            <Value as serde::Deserialize>::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
        Ok(Element::Other(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(json: &str) -> polars::prelude::DataFrame {
        let mut t = TableBuilder::new();
        push_json(&mut t, json.as_bytes(), &[("log_time_ns", Cell::Int(7))]).unwrap();
        t.finish("test").unwrap()
    }

    #[test]
    fn nested_objects_become_dotted_columns() {
        let df = rows(r#"{"t_s": 0.5, "carbody": {"bounce_m": 0.001, "ok": true}, "tag": "a"}"#);
        assert_eq!(df.height(), 1);
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            names,
            [
                "log_time_ns",
                "t_s",
                "carbody.bounce_m",
                "carbody.ok",
                "tag"
            ]
        );
    }

    #[test]
    fn one_row_per_array_element_with_index() {
        let df = rows(
            r#"{"t_s": 1, "wheels": [{"name": "w1", "force_n": 1.5}, {"name": "w2", "force_n": 2}]}"#,
        );
        assert_eq!(df.height(), 2);
        let f = df.column("wheels.force_n").unwrap().f64().unwrap();
        assert_eq!(f.get(1), Some(2.0));
        let i = df.column("wheels.index").unwrap().i64().unwrap();
        assert_eq!(i.get(1), Some(1));
        let t = df.column("t_s").unwrap().i64().unwrap();
        assert_eq!((t.get(0), t.get(1)), (Some(1), Some(1)));
    }

    #[test]
    fn two_arrays_give_rows_in_turn_not_a_product() {
        let df = rows(r#"{"a": [{"v": 1}, {"v": 2}], "b": [{"w": 1}, {"w": 2}, {"w": 3}]}"#);
        assert_eq!(df.height(), 5);
        assert_eq!(df.column("a.v").unwrap().null_count(), 3);
        assert_eq!(df.column("b.w").unwrap().null_count(), 2);
    }

    #[test]
    fn number_arrays_become_lists() {
        let df = rows(r#"{"x_m": [0, 0.5, 1], "w_m": [0.001, 0.002, null]}"#);
        assert_eq!(df.height(), 1);
        let w = df
            .column("w_m")
            .unwrap()
            .list()
            .unwrap()
            .get_as_series(0)
            .unwrap();
        assert_eq!(w.len(), 3);
        assert!(w.f64().unwrap().get(2).unwrap().is_nan());
    }

    #[test]
    fn nested_arrays_explode_with_both_indices() {
        let df = rows(
            r#"{"t_s": 1, "cars": [{"car": "car1", "bodies": [{"name": "a", "z": 1}, {"name": "b", "z": 2}]},
                                  {"car": "car2", "bodies": [{"name": "c", "z": 3}]}]}"#,
        );
        assert_eq!(df.height(), 3);
        let car = df
            .column("cars.car")
            .unwrap()
            .str()
            .unwrap()
            .get(2)
            .map(str::to_string);
        assert_eq!(car.as_deref(), Some("car2"));
        let ci = df.column("cars.index").unwrap().i64().unwrap();
        let bi = df.column("cars.bodies.index").unwrap().i64().unwrap();
        assert_eq!(
            (ci.get(1), bi.get(1), ci.get(2), bi.get(2)),
            (Some(0), Some(1), Some(1), Some(0))
        );
    }

    #[test]
    fn other_arrays_are_kept_as_text_and_bad_json_is_an_error() {
        let df = rows(r#"{"tags": ["a", 1, null], "m": [[1, 2], [3]]}"#);
        let tags = df
            .column("tags")
            .unwrap()
            .str()
            .unwrap()
            .get(0)
            .map(str::to_string);
        assert_eq!(tags.as_deref(), Some(r#"["a",1.0,null]"#));
        assert_eq!(
            df.column("m").unwrap().str().unwrap().get(0),
            Some("[[1,2],[3]]")
        );
        let mut t = TableBuilder::new();
        assert!(push_json(&mut t, b"{\"a\": 1", &[]).is_err());
        assert!(push_json(&mut t, b"{\"a\": 1} x", &[]).is_err());
        assert_eq!(t.rows(), 0);
    }
}
