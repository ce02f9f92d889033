//! A row-wise builder of a table whose columns are discovered as rows
//! arrive: a row may lack columns (they become null) or bring new ones
//! (earlier rows get null). Each column keeps the narrowest type that holds
//! all its values: bool, i64, f64 (an integer column widens when a float
//! arrives), list of f64, and text for anything mixed. The finished
//! [`Table`] is plain vectors: `railvti analyze` hands them to polars, the
//! Python package to NumPy.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::Arc;

pub use crate::peaks::Cell;

/// The values of one column, by type.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Only nulls (the count).
    Null(usize),
    /// Booleans.
    Bool(Vec<Option<bool>>),
    /// Integers.
    Int(Nullable<i64>),
    /// Numbers.
    Float(Nullable<f64>),
    /// Text (also any mixed column).
    Str(Vec<Option<Arc<str>>>),
    /// Lists of numbers (a null inside a list is NaN).
    List(Vec<Option<Vec<f64>>>),
}

impl Values {
    /// Rows.
    pub fn len(&self) -> usize {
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

    /// Whether the column has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The numbers of a column, and which are null: `valid` is made only when
/// the first null arrives, so a column without nulls is one plain vector
/// (handed on as it is).
#[derive(Clone, Debug, PartialEq)]
pub struct Nullable<T> {
    /// The values (a default where null).
    pub values: Vec<T>,
    /// Which values are set, if any is null.
    pub valid: Option<Vec<bool>>,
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

    /// The values, `None` where null.
    pub fn iter(&self) -> impl Iterator<Item = Option<T>> + '_ {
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

/// Builds a [`Table`] row by row.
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

    /// The finished table, columns in order of first appearance.
    pub fn finish(self) -> Table {
        Table {
            rows: self.rows,
            columns: self.names.into_iter().zip(self.columns).collect(),
        }
    }
}

/// A finished table: named columns of equal length, in order of first
/// appearance.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Rows.
    pub rows: usize,
    /// Name and values of every column.
    pub columns: Vec<(String, Values)>,
}

impl Table {
    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<&Values> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The column names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|(n, _)| n.as_str())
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
        let t = t.finish();
        assert_eq!(t.rows, 4);
        let Some(Values::Float(a)) = t.column("a") else {
            panic!("a is not a float column: {:?}", t.column("a"))
        };
        assert_eq!(
            a.iter().collect::<Vec<_>>(),
            [Some(1.0), None, Some(2.5), None]
        );
        let Some(Values::Float(b)) = t.column("b") else {
            panic!("b is not a float column")
        };
        let b: Vec<_> = b.iter().collect();
        assert_eq!(b[..3], [None, Some(0.5), None]);
        assert!(b[3].unwrap().is_nan(), "NaN is a value, not a null");
        let Some(Values::Str(c)) = t.column("c") else {
            panic!("c is not text")
        };
        let c: Vec<Option<&str>> = c.iter().map(|s| s.as_deref()).collect();
        assert_eq!(c, [None, None, Some("3"), Some("x")]);
        // A column without nulls has no validity to carry.
        let mut t = TableBuilder::new();
        for k in 0..3 {
            t.push_row([("n", Cell::Int(k))]);
        }
        let t = t.finish();
        let Some(Values::Int(n)) = t.column("n") else {
            panic!("n is not an integer column")
        };
        assert_eq!(
            (n.values.as_slice(), n.valid.is_none()),
            (&[0, 1, 2][..], true)
        );
    }
}
