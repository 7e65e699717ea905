//! What a recording's failure says: the error, and an error's chain of
//! causes in words (a full disk said as such).

use std::path::{Path, PathBuf};

use super::live::LiveError;

/// A recording failure.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The MCAP file could not be written.
    #[error("{file}: cannot write MCAP: {message}")]
    Write {
        /// The MCAP file.
        file: PathBuf,
        /// What failed.
        message: String,
    },
    /// The live server could not start.
    #[error(transparent)]
    Live(#[from] LiveError),
}

/// A write to `file` failed with `e`.
pub(super) fn record_err<E: std::error::Error + 'static>(file: &Path, e: E) -> RecordError {
    RecordError::Write {
        file: file.to_path_buf(),
        message: describe(&e),
    }
}

/// An error with its causes; a full disk said in words (the MCAP writer's
/// own message is only "I/O error from writing").
pub(super) fn describe(e: &(dyn std::error::Error + 'static)) -> String {
    let mut message = e.to_string();
    let mut full = false;
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(c) = cause {
        if !std::ptr::addr_eq(c, e) {
            message += &format!(": {c}");
        }
        full |= c
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::StorageFull);
        cause = c.source();
    }
    if full {
        format!("the disk is full ({message})")
    } else {
        message
    }
}
