//! A table of the scenario file whose meaning belongs to another crate:
//! `[output]`, which the log crate reads and validates (`railvti_log::OutputSettings`).
//! Core keeps it as written, its keys sorted (as TOML tables are here), so a
//! table written into a resolved scenario and read back is the same table.

use serde::{Deserialize, Serialize};

/// The entries of a scenario table owned by another crate, sorted by key.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ForeignTable(toml::Table);

impl ForeignTable {
    /// The table with these entries (a later entry replaces an earlier one
    /// of the same key).
    pub fn from_entries(entries: impl IntoIterator<Item = (String, toml::Value)>) -> Self {
        Self(entries.into_iter().collect())
    }

    /// The entries as a TOML table, for its owner to deserialize.
    pub fn to_table(&self) -> toml::Table {
        self.0.clone()
    }

    /// The value under `key`.
    pub fn get(&self, key: &str) -> Option<&toml::Value> {
        self.0.get(key)
    }

    /// True when the table has no entry.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_written_and_read_back_is_the_same_table() {
        #[derive(Serialize, Deserialize)]
        struct Doc {
            t: ForeignTable,
        }
        let t = ForeignTable::from_entries([
            ("z".to_string(), toml::Value::Integer(1)),
            ("a".to_string(), toml::Value::Float(2.5)),
        ]);
        let text = toml::to_string(&Doc { t: t.clone() }).unwrap();
        assert_eq!(text, "[t]\na = 2.5\nz = 1\n");
        let back: Doc = toml::from_str(&text).unwrap();
        assert_eq!(back.t, t);
        assert_eq!(back.t.get("a"), Some(&toml::Value::Float(2.5)));
        assert_eq!(back.t.get("missing"), None);
    }
}
