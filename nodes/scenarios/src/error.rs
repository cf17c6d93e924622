//! The crate's errors: they name the file and the reason.

use std::path::{Path, PathBuf};

/// Errors name the file and the reason.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{}: {reason}", path.display())]
    File { path: PathBuf, reason: String },
    #[error("{0}")]
    Usage(String),
}

/// A [`ScenarioError::File`] of `path`.
pub(crate) fn ferr(path: &Path, reason: impl ToString) -> ScenarioError {
    ScenarioError::File {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}
