//! A row-wise builder of a polars [`DataFrame`] whose columns are discovered
//! as rows arrive: a row may lack columns (they become null) or bring new
//! ones (earlier rows get null). Each column keeps the narrowest type that
//! holds all its values: bool, i64, f64 (an integer column widens when a
//! float arrives), list of f64, and text for anything mixed.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::Arc;

use polars::prelude::*;

use super::error::{AnalyzeError, polars_err};

pub use railvti_log::peaks::Cell;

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

/// The storage of one column.
#[derive(Debug)]
enum Values {
    /// Only nulls so far (the count).
    Null(usize),
    Bool(Vec<Option<bool>>),
    Int(Nullable<i64>),
    Float(Nullable<f64>),
    Str(Vec<Option<Arc<str>>>),
    List(Vec<Option<Vec<f64>>>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::Null(n) => *n,
            Values::Bool(v) => v.len(),
            Values::Int(v) => v.len(),
            Values::Float(v) => v.len(),
            Values::Str(v) => v.len(),
            Values::List(v) => v.len(),
        }
    }

    fn push_null(&mut self) {
        match self {
            Values::Null(n) => *n += 1,
            Values::Bool(v) => v.push(None),
            Values::Int(v) => v.push_null(),
            Values::Float(v) => v.push_null(),
            Values::Str(v) => v.push(None),
            Values::List(v) => v.push(None),
        }
    }

    /// Turns the column into text (the type of a mixed column).
    fn make_text(&mut self) {
        let texts: Vec<Option<Arc<str>>> = match std::mem::replace(self, Values::Null(0)) {
            Values::Null(n) => vec![None; n],
            Values::Bool(v) => v
                .into_iter()
                .map(|x| x.map(|b| b.to_string().into()))
                .collect(),
            Values::Int(v) => v.iter().map(|x| x.map(|i| i.to_string().into())).collect(),
            Values::Float(v) => v.iter().map(|x| x.map(|f| f.to_string().into())).collect(),
            Values::Str(v) => v,
            Values::List(v) => v
                .into_iter()
                .map(|x| x.map(|l| format!("{l:?}").into()))
                .collect(),
        };
        *self = Values::Str(texts);
    }

    fn push(&mut self, cell: Cell) {
        match (&mut *self, cell) {
            (_, Cell::Null) => self.push_null(),
            (Values::Null(n), cell) => {
                let n = *n;
                *self = match cell {
                    Cell::Bool(b) => Values::Bool(with_last(n, b)),
                    Cell::Int(i) => Values::Int(Nullable::with_last(n, i)),
                    Cell::Float(f) => Values::Float(Nullable::with_last(n, f)),
                    Cell::Str(s) => Values::Str(with_last(n, s)),
                    Cell::List(l) => Values::List(with_last(n, l)),
                    Cell::Null => unreachable!("handled above"),
                };
            }
            (Values::Bool(v), Cell::Bool(b)) => v.push(Some(b)),
            (Values::Int(v), Cell::Int(i)) => v.push(i),
            (Values::Float(v), Cell::Float(f)) => v.push(f),
            (Values::Float(v), Cell::Int(i)) => v.push(i as f64),
            (Values::Int(v), Cell::Float(f)) => {
                let mut widened = v.map(|i| i as f64);
                widened.push(f);
                *self = Values::Float(widened);
            }
            (Values::Str(v), Cell::Str(s)) => v.push(Some(s)),
            (Values::Str(v), cell) => v.push(cell.to_text().map(Into::into)),
            (Values::List(v), Cell::List(l)) => v.push(Some(l)),
            (_, cell) => {
                self.make_text();
                if let Values::Str(v) = self {
                    v.push(cell.to_text().map(Into::into));
                }
            }
        }
    }

    fn into_column(self, name: &str) -> PolarsResult<Column> {
        let name = PlSmallStr::from(name);
        Ok(match self {
            Values::Null(n) => Column::full_null(name, n, &DataType::Null),
            Values::Bool(v) => Column::new(name, v),
            Values::Int(v) => v.into_column(name),
            Values::Float(v) => v.into_column(name),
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
        })
    }
}

/// The numbers of a column, and which are null: `valid` is made only when
/// the first null arrives, so a column without nulls is one plain vector
/// (handed to polars as it is).
#[derive(Debug)]
struct Nullable<T> {
    values: Vec<T>,
    valid: Option<Vec<bool>>,
}

impl<T: Copy + Default> Nullable<T> {
    /// `nulls` nulls, then `value`.
    fn with_last(nulls: usize, value: T) -> Self {
        let mut v = Self {
            values: vec![T::default(); nulls],
            valid: (nulls > 0).then(|| vec![false; nulls]),
        };
        v.push(value);
        v
    }

    fn len(&self) -> usize {
        self.values.len()
    }

    #[inline]
    fn push(&mut self, value: T) {
        self.values.push(value);
        if let Some(valid) = &mut self.valid {
            valid.push(true);
        }
    }

    fn push_null(&mut self) {
        let n = self.values.len();
        self.valid.get_or_insert_with(|| vec![true; n]).push(false);
        self.values.push(T::default());
    }

    fn iter(&self) -> impl Iterator<Item = Option<T>> + '_ {
        self.values.iter().enumerate().map(|(k, &v)| {
            self.valid
                .as_ref()
                .is_none_or(|valid| valid[k])
                .then_some(v)
        })
    }

    fn map<U: Copy + Default>(&self, f: impl Fn(T) -> U) -> Nullable<U> {
        Nullable {
            values: self.values.iter().map(|&v| f(v)).collect(),
            valid: self.valid.clone(),
        }
    }
}

impl<T: Copy + Default> Nullable<T>
where
    Series: NamedFrom<Vec<T>, [T]> + NamedFrom<Vec<Option<T>>, [Option<T>]>,
{
    fn into_column(self, name: PlSmallStr) -> Column {
        match &self.valid {
            None => Column::new(name, self.values),
            Some(_) => Column::new(name, self.iter().collect::<Vec<_>>()),
        }
    }
}

fn with_last<T: Clone>(nulls: usize, value: T) -> Vec<Option<T>> {
    let mut v = vec![None; nulls];
    v.push(Some(value));
    v
}

/// FNV-1a: a fast hash for the short column names looked up per field.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// A map keyed by column names.
pub type NameMap<V> = HashMap<String, V, BuildHasherDefault<Fnv>>;

/// Builds a [`DataFrame`] row by row.
#[derive(Debug, Default)]
pub struct TableBuilder {
    names: Vec<String>,
    index: NameMap<usize>,
    /// Per leaf path: its column, or `None` if the projection drops it.
    leaves: NameMap<Option<usize>>,
    columns: Vec<Values>,
    rows: usize,
    /// Columns set in the row being built.
    filled: usize,
}

impl TableBuilder {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Rows so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The index of column `name`, created (null so far) if new.
    pub fn column_index(&mut self, name: &str) -> usize {
        match self.index.get(name) {
            Some(&i) => i,
            None => {
                self.names.push(name.to_string());
                self.columns.push(Values::Null(self.rows));
                self.index.insert(name.to_string(), self.columns.len() - 1);
                self.columns.len() - 1
            }
        }
    }

    /// The column of the leaf at `path`, or `None` if `keep` refuses it; the
    /// decision is taken once per path.
    pub fn leaf(&mut self, path: &str, keep: &dyn Fn(&str) -> bool) -> Option<usize> {
        if let Some(&d) = self.leaves.get(path) {
            return d;
        }
        let d = keep(path).then(|| self.column_index(path));
        self.leaves.insert(path.to_string(), d);
        d
    }

    /// Sets column `i` (from [`TableBuilder::column_index`]) in the row being
    /// built. A column set twice in one row keeps the first value.
    pub fn set_at(&mut self, i: usize, cell: Cell) {
        let col = &mut self.columns[i];
        if col.len() == self.rows {
            col.push(cell);
            self.filled += 1;
        }
    }

    /// Sets `name` in the row being built (call [`TableBuilder::end_row`] after
    /// the row's cells). A name set twice in one row keeps the first value.
    pub fn set(&mut self, name: &str, cell: Cell) {
        let i = self.column_index(name);
        self.set_at(i, cell);
    }

    /// Closes the row: columns it did not set get null.
    pub fn end_row(&mut self) {
        self.rows += 1;
        if std::mem::take(&mut self.filled) < self.columns.len() {
            for c in &mut self.columns {
                if c.len() < self.rows {
                    c.push_null();
                }
            }
        }
    }

    /// Adds a whole row.
    pub fn push_row<'a>(&mut self, cells: impl IntoIterator<Item = (&'a str, Cell)>) {
        for (name, cell) in cells {
            self.set(name, cell);
        }
        self.end_row();
    }

    /// The finished frame, columns in order of first appearance.
    pub fn finish(self, what: &str) -> Result<DataFrame, AnalyzeError> {
        let rows = self.rows;
        let columns = self
            .names
            .iter()
            .zip(self.columns)
            .map(|(n, v)| v.into_column(n))
            .collect::<PolarsResult<Vec<_>>>()
            .map_err(polars_err(format!("building the {what} table")))?;
        DataFrame::new(rows, columns).map_err(polars_err(format!("building the {what} table")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_keep_their_nulls_and_widen_or_turn_to_text() {
        let mut t = TableBuilder::new();
        t.push_row([("a", Cell::Int(1))]);
        t.push_row([("a", Cell::Null), ("b", Cell::Float(0.5))]);
        t.push_row([("a", Cell::Float(2.5)), ("c", Cell::Int(3))]);
        t.push_row([("b", Cell::Float(f64::NAN)), ("c", Cell::Str("x".into()))]);
        let df = t.finish("test").unwrap();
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
        let df = t.finish("test").unwrap();
        assert_eq!(df.column("n").unwrap().null_count(), 0);
        let n: Vec<Option<i64>> = df.column("n").unwrap().i64().unwrap().iter().collect();
        assert_eq!(n, [Some(0), Some(1), Some(2)]);
    }
}
