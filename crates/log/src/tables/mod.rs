//! MCAP logs read into plain tables, whatever their schemas: one [`Table`]
//! per JSON channel (nested fields as dotted columns, one row per element of
//! an array of objects; see [`flatten`]) and the metadata records. This is
//! the one definition of a log's columns: `railvti analyze` turns the tables
//! into polars frames, the Python package into NumPy arrays, with the same
//! names and values.

pub mod columns;
pub mod flatten;
pub mod json;
pub mod load;
pub mod records;

pub use columns::{Cell, Table, TableBuilder, Values};
pub use flatten::Flattener;
pub use load::{
    ChannelFilter, ChannelTable, ChannelTables, Damage, LogTables, ReadError, read_log,
};
