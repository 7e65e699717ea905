//! What can go wrong building a terrain: a file that cannot be read, or a
//! value (in a scenario or a heightmap) that is not what was expected.

use std::path::{Path, PathBuf};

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

/// A heightmap `file` that could not be read, and why.
pub(crate) fn read_err(file: &Path, message: impl Into<String>) -> TerrainError {
    TerrainError::Read {
        file: file.to_path_buf(),
        message: message.into(),
    }
}

/// A `field` of `file` (a terrain field of the scenario, or the part of a
/// heightmap at fault) that is not what was `expected`.
pub(crate) fn field_err(file: &Path, field: &str, expected: impl Into<String>) -> TerrainError {
    TerrainError::Field(crate::input::FieldError {
        file: file.to_path_buf(),
        field: field.into(),
        expected: expected.into(),
    })
}
