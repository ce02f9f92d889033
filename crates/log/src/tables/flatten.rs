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
//! its field by name (see [`crate::peaks::fields`]).

use std::sync::Arc;

use super::columns::{Cell, Table, TableBuilder};
use super::json::{JsonError, MAX_DEPTH, Next, PlainKey, Reader, Scalar, TOO_DEEP};

pub use crate::peaks::fields::INDEX_SUFFIX;

/// How many distinct values a text leaf remembers for sharing.
const RECENT_TEXTS: usize = 16;

/// Which fields to keep: a leaf (scalar or list) whose dotted path it refuses
/// is skipped without being converted; objects and arrays of objects are
/// always entered. Asked once per path.
pub type Keep<'k> = &'k dyn Fn(&str) -> bool;

/// The table of one channel, built message by message.
///
/// Field names are resolved through a tree of the paths seen so far, whose
/// nodes remember the order of their children: messages of one schema
/// repeat the same keys in the same order, so finding a field's column is one
/// string comparison, and no path string is built or hashed per message.
#[derive(Debug)]
pub struct Flattener {
    table: TableBuilder,
    nodes: Vec<Node>,
    /// Emptied buffers of earlier messages, reused (no allocation per message).
    pool: Pool,
}

/// Buffers handed back by [`emit`] for the next message.
#[derive(Debug, Default)]
struct Pool {
    collected: Vec<Collected>,
    items: Vec<Vec<Collected>>,
    parents: Vec<(usize, Cell)>,
}

/// A child of a [`Node`]: its key and node.
#[derive(Debug)]
struct Child {
    key: Box<str>,
    id: usize,
    /// The key for [`Reader::key_is`], if it can match raw text.
    plain: Option<PlainKey>,
}

#[derive(Debug, Default)]
struct Node {
    /// Dotted path.
    path: String,
    /// Children by key, in order of first appearance.
    children: Vec<Child>,
    /// Where the last child lookup matched.
    hint: usize,
    /// As a leaf: its column, or `None` if not kept (unset: not decided yet).
    leaf: Option<Option<usize>>,
    /// As an array of objects: the column of the element index.
    index: Option<usize>,
    /// As a text leaf: its recent values, shared with the rows that hold
    /// them (each wheel's or body's name repeats in every message).
    texts: Vec<Arc<str>>,
    /// Where in `texts` to look first.
    next_text: usize,
}

impl Default for Flattener {
    fn default() -> Self {
        Self::new()
    }
}

impl Flattener {
    /// An empty table.
    pub fn new() -> Self {
        Self {
            table: TableBuilder::new(),
            nodes: vec![Node::default()],
            pool: Pool::default(),
        }
    }

    /// Rows so far.
    pub fn rows(&self) -> usize {
        self.table.rows()
    }

    /// Parses one JSON message and appends its rows; `fixed` cells (the log
    /// time) go first on every row; only the leaves `keep` accepts are read.
    /// Returns the number of rows added; on a syntax error nothing is added.
    pub fn push(
        &mut self,
        json: &[u8],
        fixed: &[(&str, Cell)],
        keep: Keep<'_>,
    ) -> Result<usize, JsonError> {
        // The fixed columns first (the order columns appear in is the table's).
        let mut parents = std::mem::take(&mut self.pool.parents);
        parents.clear();
        for (n, c) in fixed {
            parents.push((self.table.column_index(n), c.clone()));
        }
        let mut r = Reader::from_bytes(json)?;
        let mut collected = self.pool.collected.pop().unwrap_or_default();
        self.value(&mut r, 0, &mut collected, keep, 0)?;
        r.end()?;
        let rows = emit(&mut self.table, collected, &mut parents, &mut self.pool);
        self.pool.parents = parents;
        Ok(rows)
    }

    /// The finished table.
    pub fn finish(self) -> Table {
        self.table.finish()
    }

    /// The child of node `at` that follows the last one matched, if the
    /// reader's next key is its key (read then, with its `:`).
    fn expected_child(&mut self, at: usize, r: &mut Reader<'_>) -> Option<usize> {
        let node = &mut self.nodes[at];
        let n = node.children.len();
        if n == 0 {
            return None;
        }
        let j = node.hint % n;
        let child = &node.children[j];
        if !child.plain.as_ref().is_some_and(|k| r.key_is(k)) {
            return None;
        }
        node.hint = j + 1;
        Some(child.id)
    }

    /// The child `key` of node `at`, created if new.
    fn child(&mut self, at: usize, key: &str) -> usize {
        let node = &mut self.nodes[at];
        let n = node.children.len();
        for k in 0..n {
            let j = (node.hint + k) % n;
            if &*node.children[j].key == key {
                node.hint = j + 1;
                return node.children[j].id;
            }
        }
        let path = if node.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", node.path)
        };
        let id = self.nodes.len();
        self.nodes.push(Node {
            path,
            ..Node::default()
        });
        let node = &mut self.nodes[at];
        node.children.push(Child {
            key: key.into(),
            id,
            plain: PlainKey::new(key),
        });
        node.hint = node.children.len();
        id
    }

    /// The column of leaf `at`, `None` if not kept.
    #[inline]
    fn leaf(&mut self, at: usize, keep: Keep<'_>) -> Option<usize> {
        match self.nodes[at].leaf {
            Some(d) => d,
            None => self.decide_leaf(at, keep),
        }
    }

    /// [`Flattener::leaf`] the first time: asks `keep`.
    #[cold]
    fn decide_leaf(&mut self, at: usize, keep: Keep<'_>) -> Option<usize> {
        let name = if at == 0 {
            "value".to_string()
        } else {
            self.nodes[at].path.clone()
        };
        let d = keep(&name).then(|| self.table.column_index(&name));
        self.nodes[at].leaf = Some(d);
        d
    }

    /// `s` as the text of leaf `at`: one of its recent values again if it is
    /// one (the names of up to [`RECENT_TEXTS`] wheels or bodies, in turn).
    fn text(&mut self, at: usize, s: &str) -> Arc<str> {
        let node = &mut self.nodes[at];
        let texts = &mut node.texts;
        // The names come in turn: the one after the last found, first.
        let n = texts.len();
        for k in 0..n {
            let j = (node.next_text + k) % n;
            if &*texts[j] == s {
                node.next_text = j + 1;
                return texts[j].clone();
            }
        }
        let t: Arc<str> = Arc::from(s);
        if n == RECENT_TEXTS {
            texts.remove(0);
        }
        texts.push(t.clone());
        node.next_text = texts.len();
        t
    }

    /// The element-index column of array `at`.
    fn index_column(&mut self, at: usize) -> usize {
        if let Some(i) = self.nodes[at].index {
            return i;
        }
        let p = &self.nodes[at].path;
        let name = if p.is_empty() {
            INDEX_SUFFIX.to_string()
        } else {
            format!("{p}.{INDEX_SUFFIX}")
        };
        let i = self.table.column_index(&name);
        self.nodes[at].index = Some(i);
        i
    }

    /// Reads the value at node `at` into `into`.
    /// `depth`: arrays and objects around it, at most [`MAX_DEPTH`].
    #[inline(always)]
    fn value(
        &mut self,
        r: &mut Reader<'_>,
        at: usize,
        into: &mut Collected,
        keep: Keep<'_>,
        depth: usize,
    ) -> Result<(), JsonError> {
        match r.peek()? {
            Next::Object | Next::Array if depth >= MAX_DEPTH => Err(JsonError {
                at: r.offset(),
                expected: TOO_DEEP,
            }),
            Next::Object => self.object(r, at, into, keep, depth),
            Next::Array => self.array(r, at, into, keep, depth),
            next => self.scalar(r, at, next, into, keep),
        }
    }

    /// Reads the scalar at leaf `at`, which [`Reader::peek`] called `next`.
    #[inline(always)]
    fn scalar(
        &mut self,
        r: &mut Reader<'_>,
        at: usize,
        next: Next,
        into: &mut Collected,
        keep: Keep<'_>,
    ) -> Result<(), JsonError> {
        let Some(i) = self.leaf(at, keep) else {
            return r.skip_after_peek(next);
        };
        let cell = match r.scalar_after_peek(next)? {
            Scalar::Null => Cell::Null,
            Scalar::Bool(b) => Cell::Bool(b),
            Scalar::Int(i) => Cell::Int(i),
            Scalar::Float(f) => Cell::Float(f),
            Scalar::Str(s) => Cell::Str(self.text(at, &s)),
        };
        into.scalars.push((i, cell));
        Ok(())
    }

    fn object(
        &mut self,
        r: &mut Reader<'_>,
        at: usize,
        into: &mut Collected,
        keep: Keep<'_>,
        depth: usize,
    ) -> Result<(), JsonError> {
        r.begin_object()?;
        let mut first = true;
        while r.next_member(first)? {
            first = false;
            let child = match self.expected_child(at, r) {
                Some(child) => child,
                None => {
                    let key = r.key()?;
                    self.child(at, &key)
                }
            };
            self.value(r, child, into, keep, depth + 1)?;
        }
        Ok(())
    }

    fn array(
        &mut self,
        r: &mut Reader<'_>,
        at: usize,
        into: &mut Collected,
        keep: Keep<'_>,
        depth: usize,
    ) -> Result<(), JsonError> {
        let start = r.offset();
        r.begin_array()?;
        if !r.next_element(true)? {
            // No element, no row and no type: nothing to record.
            return Ok(());
        }
        match r.peek()? {
            Next::Object => {
                let index = self.index_column(at);
                let mut items = self.pool.items.pop().unwrap_or_default();
                let mut first = true;
                while first || r.next_element(false)? {
                    first = false;
                    if r.peek()? != Next::Object {
                        return self.as_text(r, at, start, into, keep);
                    }
                    let mut c = self.pool.collected.pop().unwrap_or_default();
                    if depth + 1 >= MAX_DEPTH {
                        return Err(JsonError {
                            at: r.offset(),
                            expected: TOO_DEEP,
                        });
                    }
                    self.object(r, at, &mut c, keep, depth + 1)?;
                    items.push(c);
                }
                into.arrays.push((index, items));
                Ok(())
            }
            Next::Number | Next::Null => {
                let Some(i) = self.leaf(at, keep) else {
                    r.rewind(start);
                    return r.skip();
                };
                let mut list = Vec::new();
                let mut first = true;
                while first || r.next_element(false)? {
                    first = false;
                    match r.peek()? {
                        Next::Number | Next::Null => list.push(match r.scalar()? {
                            Scalar::Int(i) => i as f64,
                            Scalar::Float(f) => f,
                            _ => f64::NAN,
                        }),
                        _ => return self.as_text(r, at, start, into, keep),
                    }
                }
                into.scalars.push((i, Cell::List(list)));
                Ok(())
            }
            _ => self.as_text(r, at, start, into, keep),
        }
    }

    /// Keeps the array starting at `start` as its JSON text.
    fn as_text(
        &mut self,
        r: &mut Reader<'_>,
        at: usize,
        start: usize,
        into: &mut Collected,
        keep: Keep<'_>,
    ) -> Result<(), JsonError> {
        r.rewind(start);
        r.skip()?;
        if let Some(i) = self.leaf(at, keep) {
            into.scalars
                .push((i, Cell::Str(r.since(start).trim().into())));
        }
        Ok(())
    }
}

/// What one JSON object holds, with its columns resolved.
#[derive(Debug, Default)]
struct Collected {
    /// Scalar and list fields (column, value).
    scalars: Vec<(usize, Cell)>,
    /// Arrays of objects, each with its index column.
    arrays: Vec<(usize, Vec<Collected>)>,
}

/// Writes the rows of `c`, each starting with the `parents`' cells, and
/// hands its emptied buffers back to `pool`.
fn emit(
    table: &mut TableBuilder,
    mut c: Collected,
    parents: &mut Vec<(usize, Cell)>,
    pool: &mut Pool,
) -> usize {
    let rows = if c.arrays.iter().all(|(_, items)| items.is_empty()) {
        for (i, cell) in parents.iter() {
            table.set_at(*i, cell.clone());
        }
        for (i, cell) in c.scalars.drain(..) {
            table.set_at(i, cell);
        }
        table.end_row();
        1
    } else {
        let mark = parents.len();
        parents.append(&mut c.scalars);
        let mut rows = 0;
        for (index_col, mut items) in c.arrays.drain(..) {
            for (k, e) in items.drain(..).enumerate() {
                parents.push((index_col, Cell::Int(k as i64)));
                rows += emit(table, e, parents, pool);
                parents.pop();
            }
            pool.items.push(items);
        }
        parents.truncate(mark);
        rows
    };
    c.arrays.clear();
    pool.collected.push(c);
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_taken_in_turn_are_shared_not_copied() {
        let mut f = Flattener::new();
        let names: Vec<String> = (0..RECENT_TEXTS).map(|k| format!("wheel{k}")).collect();
        let first: Vec<Arc<str>> = names.iter().map(|n| f.text(0, n)).collect();
        for (n, t) in names.iter().zip(&first) {
            assert!(Arc::ptr_eq(&f.text(0, n), t), "{n} copied");
        }
        // One name too many: the oldest is forgotten, the others still shared.
        let extra = f.text(0, "one more");
        assert_eq!(&*extra, "one more");
        assert!(!Arc::ptr_eq(&f.text(0, &names[0]), &first[0]));
        assert!(Arc::ptr_eq(&f.text(0, &names[2]), &first[2]));
    }
}
