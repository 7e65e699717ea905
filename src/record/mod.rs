//! Run outputs: the MCAP recording (Foxglove well-known schemas for frames
//! and scene, JSON channels for per-wheel and body state), the same
//! channels served live over the Foxglove WebSocket protocol, and the
//! optional CSV time series (tidy: body rows and wheel rows). What is
//! measured lives in [`crate::metrics`]; this module only writes it.

mod csv;
mod error;
pub(crate) mod layout;
pub(crate) mod live;
mod live_gate;
mod mcap_file;
pub(crate) mod mcap_read;
mod proto_channel;
pub mod provenance;
mod recorder;
pub(crate) mod ruts;
mod scene;
pub(crate) use scene::SURFACE_PALETTE;
pub(crate) mod schemas;

#[cfg(test)]
pub(crate) use csv::{BODY_COLUMNS, WHEEL_COLUMNS};
pub(crate) use csv::{CsvWriter, field as csv_field, wheels_path};
pub use error::RecordError;
pub use live::{LiveError, LiveOptions};
pub(crate) use recorder::Recorder;
