//! Flattens one JSON message into table rows, whatever its schema:
//! - nested objects become dotted column names (`carbody.bounce_m`);
//! - arrays of numbers become list columns (`x_m`, `w_m` of `/rail/deflection`);
//! - arrays of objects (per wheel, probe, body) become one row per element,
//!   with the element's fields prefixed by the array's name (`wheels.force_n`)
//!   and its position in `<array>.index`; the message's own fields repeat on
//!   every row. Two such arrays in one message give rows for each array in
//!   turn (never their cross product), so a row belongs to exactly one
//!   element and the other array's columns are null on it;
//! - any other array (of text, of arrays, mixed) is kept as its JSON text.
//!
//! So the loader keeps working when the schemas are refined, and a peak finds
//! its field by name (see [`super::fields`]).

use serde_json::Value;

use super::table::{Cell, TableBuilder};

/// A row being built: column names and values.
type Row = Vec<(String, Cell)>;

/// The name of the column holding an array element's position.
pub const INDEX_SUFFIX: &str = "index";

/// Appends the rows of `message` to `table`; `fixed` cells (the log time) go
/// on every row first. Returns the number of rows added.
pub fn push_message(table: &mut TableBuilder, message: &Value, fixed: &[(&str, Cell)]) -> usize {
    let mut row: Vec<(String, Cell)> = fixed
        .iter()
        .map(|(n, c)| (n.to_string(), c.clone()))
        .collect();
    let mut added = 0;
    emit(message, "", &mut row, &mut |r| {
        table.push_row(r.iter().map(|(n, c)| (n.as_str(), c.clone())));
        added += 1;
    });
    added
}

/// Emits the rows of `value` under `prefix`, each extending `row`.
fn emit(value: &Value, prefix: &str, row: &mut Row, out: &mut dyn FnMut(&Row)) {
    let base = row.len();
    let mut arrays: Vec<(String, &Vec<Value>)> = Vec::new();
    collect(value, prefix, row, &mut arrays);
    if arrays.is_empty() {
        out(row);
    } else {
        for (name, elements) in &arrays {
            let index_name = join(name, INDEX_SUFFIX);
            for (i, e) in elements.iter().enumerate() {
                let mark = row.len();
                row.push((index_name.clone(), Cell::Int(i as i64)));
                emit(e, name, row, out);
                row.truncate(mark);
            }
        }
    }
    row.truncate(base);
}

/// Collects the scalar fields of `value` into `row` and its non-empty arrays
/// of objects into `arrays`.
fn collect<'v>(
    value: &'v Value,
    prefix: &str,
    row: &mut Vec<(String, Cell)>,
    arrays: &mut Vec<(String, &'v Vec<Value>)>,
) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                collect(v, &join(prefix, k), row, arrays);
            }
        }
        Value::Array(items) => {
            if items.is_empty() {
                // No element, no row and no type: nothing to record.
            } else if items.iter().all(Value::is_object) {
                arrays.push((prefix.to_string(), items));
            } else if items.iter().all(|v| v.is_number() || v.is_null()) {
                let list = items
                    .iter()
                    .map(|v| v.as_f64().unwrap_or(f64::NAN))
                    .collect();
                row.push((prefix.to_string(), Cell::List(list)));
            } else {
                row.push((prefix.to_string(), Cell::Str(value.to_string())));
            }
        }
        scalar => row.push((prefix.to_string(), scalar_cell(scalar))),
    }
}

/// A JSON scalar as a cell.
fn scalar_cell(v: &Value) -> Cell {
    match v {
        Value::Null => Cell::Null,
        Value::Bool(b) => Cell::Bool(*b),
        Value::Number(n) => match n.as_i64() {
            Some(i) => Cell::Int(i),
            None => Cell::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        Value::String(s) => Cell::Str(s.clone()),
        other => Cell::Str(other.to_string()),
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(json: &str) -> polars::prelude::DataFrame {
        let mut t = TableBuilder::new();
        push_message(
            &mut t,
            &serde_json::from_str(json).unwrap(),
            &[("log_time_ns", Cell::Int(7))],
        );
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
                "carbody.bounce_m",
                "carbody.ok",
                "t_s",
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
}
