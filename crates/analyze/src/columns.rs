//! Typed access to the columns of a channel table: numbers (any numeric
//! type, scaled), text, booleans, lists of numbers, the time of each row and
//! the element (wheel, probe, body) each row belongs to.

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

use polars::prelude::*;

use super::error::{AnalyzeError, polars_err};
use super::load::LOG_TIME_COLUMN;
use super::table::NameMap;
use railvti_log::peaks::fields::{self, Field};
use railvti_log::tables::flatten::INDEX_SUFFIX;

/// A channel table with the helpers the peaks need.
pub struct Channel<'a> {
    /// The table.
    pub df: &'a DataFrame,
    /// Its topic (for messages).
    pub topic: &'a str,
    names: Vec<&'a str>,
    located: RefCell<HashMap<String, Rc<Located>>>,
}

/// For each row: the element it belongs to (see [`Channel::elements`]) and
/// its position (see [`Channel::positions_for`]).
#[derive(Debug)]
pub struct Located {
    /// Element of each row (rows of one element share one text).
    pub elements: Vec<Option<Arc<str>>>,
    /// Position of each row, m.
    pub x_m: Vec<Option<f64>>,
}

impl<'a> Channel<'a> {
    /// Wraps a table.
    pub fn new(df: &'a DataFrame, topic: &'a str) -> Self {
        let names = df
            .get_column_names()
            .into_iter()
            .map(|s| s.as_str())
            .collect();
        Self {
            df,
            topic,
            names,
            located: RefCell::new(HashMap::new()),
        }
    }

    /// Column names.
    pub fn names(&self) -> &[&'a str] {
        &self.names
    }

    /// The column holding `field`, and its factor.
    pub fn find(&self, field: &Field) -> Option<(&'a str, f64)> {
        field.find(&self.names)
    }

    fn err(&self, what: &str) -> impl FnOnce(PolarsError) -> AnalyzeError {
        polars_err(format!("reading `{what}` of channel `{}`", self.topic))
    }

    /// A numeric (or boolean) column as scaled f64, nulls as `None`.
    pub fn f64s(&self, name: &str, scale: f64) -> Result<Vec<Option<f64>>, AnalyzeError> {
        let s = self
            .df
            .column(name)
            .map_err(self.err(name))?
            .as_materialized_series();
        let s = s.cast(&DataType::Float64).map_err(self.err(name))?;
        Ok(s.f64()
            .map_err(self.err(name))?
            .iter()
            .map(|v| v.map(|v| v * scale))
            .collect())
    }

    /// A column as text, nulls as `None`.
    pub fn texts(&self, name: &str) -> Result<Vec<Option<String>>, AnalyzeError> {
        let s = self
            .df
            .column(name)
            .map_err(self.err(name))?
            .as_materialized_series();
        let s = s.cast(&DataType::String).map_err(self.err(name))?;
        Ok(s.str()
            .map_err(self.err(name))?
            .iter()
            .map(|v| v.map(str::to_string))
            .collect())
    }

    /// A boolean column (numbers: non-zero is true), nulls as `None`.
    pub fn bools(&self, name: &str) -> Result<Vec<Option<bool>>, AnalyzeError> {
        let s = self
            .df
            .column(name)
            .map_err(self.err(name))?
            .as_materialized_series();
        let s = s.cast(&DataType::Boolean).map_err(self.err(name))?;
        Ok(s.bool().map_err(self.err(name))?.iter().collect())
    }

    /// A list-of-numbers column, each row scaled (`None` for a null row).
    pub fn lists(&self, name: &str, scale: f64) -> Result<Vec<Option<Vec<f64>>>, AnalyzeError> {
        let c = self.df.column(name).map_err(self.err(name))?;
        let l = c.list().map_err(self.err(name))?;
        let mut out = Vec::with_capacity(l.len());
        for s in l.amortized_iter() {
            out.push(match s {
                None => None,
                Some(s) => {
                    let s = s
                        .as_ref()
                        .cast(&DataType::Float64)
                        .map_err(self.err(name))?;
                    Some(
                        s.f64()
                            .map_err(self.err(name))?
                            .iter()
                            .map(|v| v.map_or(f64::NAN, |v| v * scale))
                            .collect(),
                    )
                }
            });
        }
        Ok(out)
    }

    /// Whether the column is a list.
    pub fn is_list(&self, name: &str) -> bool {
        self.df
            .column(name)
            .is_ok_and(|c| matches!(c.dtype(), DataType::List(_)))
    }

    /// Whether the column is numeric.
    pub fn is_numeric(&self, name: &str) -> bool {
        self.df
            .column(name)
            .is_ok_and(|c| c.dtype().is_primitive_numeric())
    }

    /// The simulated time of each row, s: the `t_s` field, else the log time.
    pub fn times(&self) -> Result<Vec<f64>, AnalyzeError> {
        let (name, scale) = match self.find(&fields::TIME) {
            Some(found) => found,
            None => (LOG_TIME_COLUMN, 1e-9),
        };
        if !self.names.contains(&name) {
            return Ok(vec![f64::NAN; self.df.height()]);
        }
        Ok(self
            .f64s(name, scale)?
            .into_iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect())
    }

    /// The array (dotted prefix) a column belongs to: `wheels` for
    /// `wheels.force_n` if `wheels.index` exists; `""` for message fields.
    pub fn array_of(&self, column: &str) -> String {
        let mut best = String::new();
        let mut prefix = String::new();
        for part in column.split('.') {
            if !prefix.is_empty()
                && self
                    .names
                    .contains(&format!("{prefix}.{INDEX_SUFFIX}").as_str())
            {
                best = prefix.clone();
            }
            if !prefix.is_empty() {
                prefix.push('.');
            }
            prefix.push_str(part);
        }
        best
    }

    /// The element each row belongs to within `array` (its name, else its
    /// index), `None` for rows of other arrays. For `array == ""`, every row is
    /// the single element `""`.
    pub fn elements(&self, array: &str) -> Result<Vec<Option<Arc<str>>>, AnalyzeError> {
        if array.is_empty() {
            return Ok(vec![Some(Arc::from("")); self.df.height()]);
        }
        let index_name = format!("{array}.{INDEX_SUFFIX}");
        let in_array: Vec<bool> = self
            .df
            .column(&index_name)
            .map_err(self.err(&index_name))?
            .as_materialized_series()
            .is_not_null()
            .iter()
            .map(|b| b == Some(true))
            .collect();
        let name = fields::ELEMENT_NAME
            .iter()
            .map(|candidate| format!("{array}.{candidate}"))
            .find(|name| self.names.contains(&name.as_str()));
        let name_texts = match &name {
            Some(n) => Some(
                (self.df.column(n))
                    .and_then(|c| c.cast(&DataType::String))
                    .map_err(self.err(n))?,
            ),
            None => None,
        };
        let names: Vec<Option<&str>> = match (&name, &name_texts) {
            (Some(n), Some(c)) => c.str().map_err(self.err(n))?.iter().collect(),
            _ => vec![None; in_array.len()],
        };
        // The index as text only if some element has no name.
        let unnamed = in_array.iter().zip(&names).any(|(&a, n)| a && n.is_none());
        let index = if unnamed {
            self.texts(&index_name)?
        } else {
            Vec::new()
        };
        // One shared text per element: the rows repeat a handful of names,
        // in turn, so the element after the last one found is tried first.
        let mut seen: Vec<Arc<str>> = Vec::new();
        let mut position: NameMap<usize> = NameMap::default();
        let mut next = 0;
        let mut label = |s: &str| -> Arc<str> {
            if let Some(a) = seen.get(next)
                && &**a == s
            {
                next = (next + 1) % seen.len();
                return a.clone();
            }
            let at = *position.entry(s.to_string()).or_insert_with(|| {
                seen.push(Arc::from(s));
                seen.len() - 1
            });
            next = (at + 1) % seen.len();
            seen[at].clone()
        };
        Ok(in_array
            .iter()
            .zip(names)
            .enumerate()
            .map(|(row, (&a, n))| {
                if !a {
                    return None;
                }
                match n {
                    Some(n) => Some(label(n)),
                    None => index.get(row).and_then(|i| i.as_deref()).map(&mut label),
                }
            })
            .collect())
    }

    /// A position per row for `column`: the `x_m` of the same element (or of the message).
    pub fn positions_for(&self, column: &str) -> Result<Vec<Option<f64>>, AnalyzeError> {
        let array = self.array_of(column);
        let candidates: Vec<&str> = self
            .names
            .iter()
            .copied()
            .filter(|n| self.array_of(n) == array && !self.is_list(n))
            .map(|n| n.rsplit('.').next().unwrap_or(n))
            .collect();
        match fields::X_M.find(&candidates) {
            Some((last, scale)) => {
                let full = if array.is_empty() {
                    last.to_string()
                } else {
                    format!("{array}.{last}")
                };
                if self.names.contains(&full.as_str()) {
                    self.f64s(&full, scale)
                } else {
                    Ok(vec![None; self.df.height()])
                }
            }
            None => Ok(vec![None; self.df.height()]),
        }
    }

    /// Elements and positions of the rows of `column`'s array, computed once per array.
    pub fn locate(&self, column: &str) -> Result<Rc<Located>, AnalyzeError> {
        let array = self.array_of(column);
        if let Some(l) = self.located.borrow().get(&array) {
            return Ok(l.clone());
        }
        let l = Rc::new(Located {
            elements: self.elements(&array)?,
            x_m: self.positions_for(column)?,
        });
        self.located.borrow_mut().insert(array, l.clone());
        Ok(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::frame;
    use railvti_log::tables::Flattener;

    #[test]
    fn elements_are_named_else_indexed_and_rows_of_other_arrays_have_none() {
        let mut f = Flattener::new();
        for json in [
            r#"{"wheels": [{"wheel": "w1", "force_n": 1}, {"force_n": 2}], "probes": [{"name": "p", "v": 3}]}"#,
            r#"{"wheels": [{"wheel": "w1", "force_n": 4}, {"wheel": "w2", "force_n": 5}]}"#,
        ] {
            f.push(json.as_bytes(), &[], &|_| true).unwrap();
        }
        let df = frame(f.finish(), "test").unwrap();
        let ch = Channel::new(&df, "/t");
        let wheels = ch.elements("wheels").unwrap();
        let text: Vec<Option<&str>> = wheels.iter().map(|e| e.as_deref()).collect();
        assert_eq!(text, [Some("w1"), Some("1"), None, Some("w1"), Some("w2")]);
        let (a, b) = (wheels[0].as_ref().unwrap(), wheels[3].as_ref().unwrap());
        assert!(Arc::ptr_eq(a, b), "one text per element");
        let probes = ch.elements("probes").unwrap();
        let text: Vec<Option<&str>> = probes.iter().map(|e| e.as_deref()).collect();
        assert_eq!(text, [None, None, Some("p"), None, None]);
        assert!(
            ch.elements("")
                .unwrap()
                .iter()
                .all(|e| e.as_deref() == Some(""))
        );
    }
}
