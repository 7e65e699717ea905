//! Run outputs written to files: the MCAP recording (Foxglove well-known
//! schemas for frames and scene, JSON channels for per-wheel and body state)
//! and the optional CSV time series. What is measured lives in
//! [`crate::metrics`]; this module only writes it.

mod csv;
mod mcap;
pub mod provenance;

pub use csv::CsvWriter;
pub use mcap::{MESSAGE_INDEX_CHANNELS, McapRecorder, RecordError, channel_count};
