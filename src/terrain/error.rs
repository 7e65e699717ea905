//! What can go wrong building a terrain: a file that cannot be read, or a
//! value (in a scenario or a heightmap) that is not what was expected.

use std::path::PathBuf;

/// Errors building a height grid.
#[derive(Debug, thiserror::Error)]
pub enum TerrainError {
    /// A heightmap file could not be read.
    #[error("{file}: cannot read heightmap: {message}")]
    Read {
        /// The heightmap file.
        file: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A heightmap's content or a terrain field is not what was expected
    /// (the file is the scenario or the heightmap; the field a terrain field
    /// or the part of the heightmap at fault).
    #[error(transparent)]
    Field(#[from] crate::input::FieldError),
}
