//! Tables into polars: a [`Table`] (built row by row by the log crate's
//! [`TableBuilder`], the one definition of a log's columns) becomes a
//! [`DataFrame`] column by column, without copying columns that hold no null.

use polars::prelude::*;

use super::error::{AnalyzeError, polars_err};

pub use railvti_log::tables::columns::{Fnv, NameMap, Nullable};
pub use railvti_log::tables::{Cell, Table, TableBuilder, Values};

/// Reads a polars value back into a cell (lists of numbers are kept, other
/// nested values become text).
pub fn cell_from_any(v: &AnyValue<'_>) -> Cell {
    match v {
        AnyValue::Null => Cell::Null,
        AnyValue::Boolean(b) => Cell::Bool(*b),
        AnyValue::String(s) => Cell::Str((*s).into()),
        AnyValue::StringOwned(s) => Cell::Str(s.as_str().into()),
        AnyValue::Float64(f) => Cell::Float(*f),
        AnyValue::Float32(f) => Cell::Float(*f as f64),
        AnyValue::Int64(i) => Cell::Int(*i),
        AnyValue::Int32(i) => Cell::Int(*i as i64),
        AnyValue::UInt32(i) => Cell::Int(*i as i64),
        AnyValue::UInt64(i) => Cell::Int(*i as i64),
        AnyValue::List(s) => match s.cast(&DataType::Float64) {
            Ok(s) => Cell::List(
                s.f64()
                    .map(|c| c.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
                    .unwrap_or_default(),
            ),
            Err(_) => Cell::Str(format!("{s:?}").into()),
        },
        other => Cell::Str(format!("{other}").into()),
    }
}

/// A column of numbers: the vector as it is when no value is null.
fn numbers<T>(name: PlSmallStr, v: Nullable<T>) -> Column
where
    T: Copy + Default,
    Series: NamedFrom<Vec<T>, [T]> + NamedFrom<Vec<Option<T>>, [Option<T>]>,
{
    match &v.valid {
        None => Column::new(name, v.values),
        Some(_) => Column::new(name, v.iter().collect::<Vec<_>>()),
    }
}

fn column(name: &str, values: Values) -> Column {
    let name = PlSmallStr::from(name);
    match values {
        Values::Null(n) => Column::full_null(name, n, &DataType::Null),
        Values::Bool(v) => Column::new(name, v),
        Values::Int(v) => numbers(name, v),
        Values::Float(v) => numbers(name, v),
        Values::Str(v) => Column::new(name, v.iter().map(|s| s.as_deref()).collect::<Vec<_>>()),
        Values::List(v) => {
            let values: usize = v.iter().map(|l| l.as_ref().map_or(0, Vec::len)).sum();
            let mut b = ListPrimitiveChunkedBuilder::<Float64Type>::new(
                name,
                v.len(),
                values,
                DataType::Float64,
            );
            for l in &v {
                match l {
                    Some(l) => b.append_slice(l),
                    None => b.append_null(),
                }
            }
            b.finish().into_series().into_column()
        }
    }
}

/// The frame of `table` (`what` names it in an error).
pub fn frame(table: Table, what: &str) -> Result<DataFrame, AnalyzeError> {
    let columns = table
        .columns
        .into_iter()
        .map(|(n, v)| column(&n, v))
        .collect();
    DataFrame::new(table.rows, columns).map_err(polars_err(format!("building the {what} table")))
}

/// [`TableBuilder::finish`] into a [`DataFrame`].
pub trait FinishFrame {
    /// The finished frame, columns in order of first appearance.
    fn finish_frame(self, what: &str) -> Result<DataFrame, AnalyzeError>;
}

impl FinishFrame for TableBuilder {
    fn finish_frame(self, what: &str) -> Result<DataFrame, AnalyzeError> {
        frame(self.finish(), what)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_keep_their_nulls_and_types_in_polars() {
        let mut t = TableBuilder::new();
        t.push_row([("a", Cell::Int(1))]);
        t.push_row([("a", Cell::Null), ("b", Cell::Float(0.5))]);
        t.push_row([("a", Cell::Float(2.5)), ("c", Cell::Int(3))]);
        t.push_row([("b", Cell::Float(f64::NAN)), ("c", Cell::Str("x".into()))]);
        let df = t.finish_frame("test").unwrap();
        let a: Vec<Option<f64>> = df.column("a").unwrap().f64().unwrap().iter().collect();
        assert_eq!(a, [Some(1.0), None, Some(2.5), None]);
        let b: Vec<Option<f64>> = df.column("b").unwrap().f64().unwrap().iter().collect();
        assert_eq!(b[..3], [None, Some(0.5), None]);
        assert!(b[3].unwrap().is_nan(), "NaN is a value, not a null");
        let c: Vec<Option<&str>> = df.column("c").unwrap().str().unwrap().iter().collect();
        assert_eq!(c, [None, None, Some("3"), Some("x")]);
        // A column without nulls has no validity to carry.
        let mut t = TableBuilder::new();
        for k in 0..3 {
            t.push_row([("n", Cell::Int(k))]);
        }
        let df = t.finish_frame("test").unwrap();
        assert_eq!(df.column("n").unwrap().null_count(), 0);
        let n: Vec<Option<i64>> = df.column("n").unwrap().i64().unwrap().iter().collect();
        assert_eq!(n, [Some(0), Some(1), Some(2)]);
    }

    use railvti_log::tables::Flattener;

    fn rows(json: &str) -> DataFrame {
        let mut f = Flattener::new();
        f.push(json.as_bytes(), &[("log_time_ns", Cell::Int(7))], &|_| true)
            .unwrap();
        frame(f.finish(), "test").unwrap()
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
    fn keys_in_another_order_or_new_keys_still_find_their_columns() {
        let mut f = Flattener::new();
        for json in [
            r#"{"a": 1, "b": {"x": 2, "y": "p"}}"#,
            r#"{"b": {"y": "q", "x": 3}, "a": 4}"#,
            r#"{"a": 5, "c": 6, "b": {"x": 7, "y": "q"}}"#,
            r#"{"a": 8, "b": {"x": 9, "y": "q"}}"#,
        ] {
            f.push(json.as_bytes(), &[], &|_| true).unwrap();
        }
        let df = frame(f.finish(), "test").unwrap();
        let ints =
            |c: &str| -> Vec<Option<i64>> { df.column(c).unwrap().i64().unwrap().iter().collect() };
        assert_eq!(ints("a"), [Some(1), Some(4), Some(5), Some(8)]);
        assert_eq!(ints("b.x"), [Some(2), Some(3), Some(7), Some(9)]);
        assert_eq!(ints("c"), [None, None, Some(6), None]);
        let texts: Vec<Option<&str>> = df.column("b.y").unwrap().str().unwrap().iter().collect();
        assert_eq!(texts, [Some("p"), Some("q"), Some("q"), Some("q")]);
    }

    /// The JSON text of key `k`, written plainly or with every letter escaped.
    fn key_text(k: &str, escaped: bool) -> String {
        if escaped {
            k.chars().map(|c| format!("\\u{:04x}", c as u32)).collect()
        } else {
            k.to_string()
        }
    }

    proptest::proptest! {
        /// Messages whose keys come in any order, sometimes escaped, sometimes
        /// missing: every value lands in its column, whichever path (fast
        /// match or lookup) found it.
        #[test]
        fn every_value_finds_its_column_whatever_the_key_order_and_escapes(
            messages in proptest::collection::vec(
                proptest::collection::vec((0usize..5, proptest::bool::ANY, -1000i64..1000), 0..8),
                1..20,
            )
        ) {
            const KEYS: [&str; 5] = ["a", "b", "ab", "x_m", "force_n"];
            let mut f = Flattener::new();
            let mut expected: Vec<Vec<Option<i64>>> = vec![Vec::new(); KEYS.len()];
            for members in &messages {
                let mut seen = [None; KEYS.len()];
                let mut json = String::from("{");
                for (n, (k, escaped, v)) in members.iter().enumerate() {
                    if n > 0 {
                        json.push(',');
                    }
                    json.push_str(&format!("\"{}\": {v}", key_text(KEYS[*k], *escaped)));
                    // A key given twice keeps its first value (see TableBuilder::set_at).
                    seen[*k].get_or_insert(*v);
                }
                json.push('}');
                f.push(json.as_bytes(), &[], &|_| true).unwrap();
                for (col, v) in expected.iter_mut().zip(seen) {
                    col.push(v);
                }
            }
            let df = frame(f.finish(), "test").unwrap();
            for (k, want) in KEYS.iter().zip(&expected) {
                let got: Vec<Option<i64>> = match df.column(k) {
                    Ok(c) => c.cast(&polars::prelude::DataType::Int64).unwrap().i64().unwrap().iter().collect(),
                    Err(_) => vec![None; df.height()],
                };
                proptest::prop_assert_eq!(&got, want, "column {}", k);
            }
        }
    }

    proptest::proptest! {
        /// A damaged message (bytes changed, cut short) is an error or a row,
        /// never a panic, also after good messages set up the fast paths.
        #[test]
        fn damaged_messages_never_panic(
            edits in proptest::collection::vec((0usize..400, proptest::num::u8::ANY), 1..6),
            cut in 0usize..400,
        ) {
            let good = r#"{"timestamp":{"sec":0,"nsec":5},"t_s":0.5,"wheels":[{"wheel":"car1.wheel1","x_m":25.5,"force_n":97854.75,"in_contact":true},{"wheel":"w\u00e9","x_m":-1e-3,"force_n":null,"in_contact":false}],"w_m":[1.5,-2,3e2]}"#;
            let mut f = Flattener::new();
            f.push(good.as_bytes(), &[], &|_| true).unwrap();
            let mut bad = good.as_bytes().to_vec();
            for (at, byte) in edits {
                let n = bad.len();
                bad[at % n] = byte;
            }
            bad.truncate(cut.max(1));
            let _ = f.push(&bad, &[], &|_| true);
            f.push(good.as_bytes(), &[], &|_| true).unwrap();
            proptest::prop_assert!(frame(f.finish(), "test").is_ok());
        }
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
        assert_eq!(tags.as_deref(), Some(r#"["a", 1, null]"#));
        assert_eq!(
            df.column("m").unwrap().str().unwrap().get(0),
            Some("[[1, 2], [3]]")
        );
        let mut f = Flattener::new();
        assert!(f.push(b"{\"a\": 1", &[], &|_| true).is_err());
        assert!(f.push(b"{\"a\": 1} x", &[], &|_| true).is_err());
        assert_eq!(f.rows(), 0);
    }

    #[test]
    fn unwanted_leaves_are_skipped() {
        let mut f = Flattener::new();
        let keep = |p: &str| !p.ends_with("_m");
        let json = br#"{"t_s": 1, "x_m": [1, 2], "w": {"a_m": 1, "b": 2}, "wheels": [{"x_m": 1, "f": 2}]}"#;
        assert_eq!(f.push(json, &[], &keep).unwrap(), 1);
        let df = frame(f.finish(), "test").unwrap();
        let names: Vec<String> = df
            .get_column_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(names, ["t_s", "w.b", "wheels.index", "wheels.f"]);
    }
}
