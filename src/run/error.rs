//! What can stop a run.

use std::path::PathBuf;

use crate::metrics::RunSummary;
use crate::sim::SimError;

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad scenario.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// World could not be built.
    #[error(transparent)]
    Sim(Box<SimError>),
    /// Recording failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// A plot could not be written.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Output I/O failed.
    #[error("{file}: {source}")]
    Io {
        /// File.
        file: PathBuf,
        /// Error.
        source: std::io::Error,
    },
    /// The output folder is in use or cannot be made.
    #[error(transparent)]
    Out(#[from] crate::out_dir::OutError),
    /// An output of code that embeds terrasim (a [`super::sink::Sink`] of its own) failed.
    #[error("output `{name}`: {message}")]
    Output {
        /// The output.
        name: String,
        /// What went wrong.
        message: String,
    },
    /// The simulation diverged; outputs up to that point were written.
    #[error("{error} (outputs so far are in {out})")]
    Diverged {
        /// The divergence.
        error: Box<SimError>,
        /// Output folder.
        out: PathBuf,
        /// Summary up to the divergence.
        summary: Box<RunSummary>,
    },
}

impl From<SimError> for RunError {
    fn from(e: SimError) -> Self {
        Self::Sim(Box::new(e))
    }
}
