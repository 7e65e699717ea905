//! Run outputs: the MCAP recording (Foxglove well-known schemas for frames
//! and scene, JSON channels for per-wheel and body state), the same
//! channels served live over the Foxglove WebSocket protocol, and the
//! optional CSV time series (tidy: body rows and wheel rows). What is
//! measured lives in [`crate::metrics`]; this module only writes it.

mod csv;
mod error;
pub mod layout;
pub mod live;
mod live_gate;
mod mcap_file;
pub mod mcap_read;
mod proto_channel;
pub mod provenance;
mod recorder;
pub mod ruts;
mod scene;
pub use scene::{SURFACE_COLOUR_NAMES, SURFACE_PALETTE};
pub mod schemas;

pub use csv::{BODY_COLUMNS, CsvWriter, WHEEL_COLUMNS, field as csv_field, wheels_path};
pub use error::RecordError;
pub use live::{LiveError, LiveOptions, LiveSink};
pub use recorder::{MESSAGE_INDEX_CHANNELS, Recorder, channel_count};
