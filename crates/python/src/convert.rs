//! Tables into Python: every column of a [`Table`] as a tuple
//! `(name, kind, values, valid)`, the numbers as NumPy arrays handed over
//! without copying (`valid` is None when no value is null, else a boolean
//! array), text as a list of `str | None`, lists of numbers as a 2-D array
//! when every row holds one of the same length, else a list of arrays or
//! None. `railvti/_tables.py` makes the user's arrays and frames of them.

use std::collections::BTreeMap;

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use railvti_log::tables::columns::Nullable;
use railvti_log::tables::{ChannelTable, Table, Values};

/// A numbers column: the values array and the validity (None if all valid).
fn numbers<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    v: Nullable<T>,
) -> (Bound<'py, PyAny>, Bound<'py, PyAny>) {
    let valid = match v.valid {
        Some(valid) => valid.into_pyarray(py).into_any(),
        None => py.None().into_bound(py),
    };
    (v.values.into_pyarray(py).into_any(), valid)
}

/// One column as `(kind, values, valid)`.
fn column<'py>(py: Python<'py>, rows: usize, values: Values) -> PyResult<Bound<'py, PyTuple>> {
    let none = || py.None().into_bound(py);
    let (kind, values, valid) = match values {
        Values::Null(n) => ("null", n.into_pyobject(py)?.into_any(), none()),
        Values::Float(v) => {
            let (a, m) = numbers(py, v);
            ("float", a, m)
        }
        Values::Int(v) => {
            let (a, m) = numbers(py, v);
            ("int", a, m)
        }
        Values::Bool(v) => {
            let all = v.iter().all(Option::is_some);
            let valid = (!all).then(|| v.iter().map(Option::is_some).collect::<Vec<bool>>());
            let values: Vec<bool> = v.iter().map(|b| b.unwrap_or(false)).collect();
            let valid = valid.map_or_else(none, |m| m.into_pyarray(py).into_any());
            ("bool", values.into_pyarray(py).into_any(), valid)
        }
        Values::Str(v) => {
            let list = PyList::new(py, v.iter().map(|s| s.as_deref()))?;
            ("str", list.into_any(), none())
        }
        Values::List(v) => {
            let width = v.first().and_then(|l| l.as_ref().map(Vec::len));
            let rectangular = width.is_some_and(|w| {
                w > 0 && v.iter().all(|l| l.as_ref().is_some_and(|l| l.len() == w))
            });
            if let (true, Some(w)) = (rectangular, width) {
                let flat: Vec<f64> = v.into_iter().flatten().flatten().collect();
                let a = PyArray1::from_vec(py, flat).reshape([rows, w])?;
                ("list2d", a.into_any(), none())
            } else {
                let items = v
                    .into_iter()
                    .map(|l| match l {
                        Some(l) => l.into_pyarray(py).into_any(),
                        None => none(),
                    })
                    .collect::<Vec<_>>();
                ("list", PyList::new(py, items)?.into_any(), none())
            }
        }
    };
    PyTuple::new(py, [kind.into_pyobject(py)?.into_any(), values, valid])
}

/// A table as a list of `(name, kind, values, valid)`.
pub fn table<'py>(py: Python<'py>, t: Table) -> PyResult<Bound<'py, PyList>> {
    let rows = t.rows;
    let out = PyList::empty(py);
    for (name, values) in t.columns {
        let c = column(py, rows, values)?;
        let mut items = vec![name.into_pyobject(py)?.into_any()];
        items.extend(c.iter());
        out.append(PyTuple::new(py, items)?)?;
    }
    Ok(out)
}

/// Channels by topic, each `{"schema", "messages", "rows", "columns"}`.
pub fn channels<'py>(
    py: Python<'py>,
    channels: BTreeMap<String, ChannelTable>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (topic, c) in channels {
        let d = PyDict::new(py);
        d.set_item("schema", c.schema)?;
        d.set_item("messages", c.messages)?;
        d.set_item("rows", c.table.rows)?;
        d.set_item("columns", table(py, c.table)?)?;
        out.set_item(topic, d)?;
    }
    Ok(out)
}
