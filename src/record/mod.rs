//! Run outputs written to files: the MCAP recording (Foxglove well-known
//! schemas for frames and scene, JSON channels for per-wheel and body state)
//! and the optional CSV time series (tidy: body rows and wheel rows). What is measured lives in
//! [`crate::metrics`]; this module only writes it.

mod csv;
mod mcap;
pub mod provenance;

pub use csv::{BODY_COLUMNS, CsvWriter, WHEEL_COLUMNS, field as csv_field, wheels_path};
pub use mcap::{MESSAGE_INDEX_CHANNELS, McapRecorder, RecordError, channel_count};
