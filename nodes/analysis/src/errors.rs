//! Errors of the analysis: every one names the file (and element or topic) and the reason.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error("{path}: {what}: {source}")]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a bag: {reason}")]
    NotABag { path: PathBuf, reason: String },
    #[error("{path}: MCAP: {reason}")]
    Mcap { path: PathBuf, reason: String },
    #[error("{path}: topic {topic}: {reason}")]
    Topic {
        path: PathBuf,
        topic: String,
        reason: String,
    },
    #[error("{path}: {element}: {reason}")]
    Params {
        path: PathBuf,
        element: String,
        reason: String,
    },
    #[error("argument {arg}: {reason}")]
    Args { arg: String, reason: String },
    #[error("analysis: {0}")]
    Data(String),
    #[error("{path}: plot: {reason}")]
    Plot { path: PathBuf, reason: String },
    #[error("{path}: JSON: {source}")]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
}

impl AnalysisError {
    pub(crate) fn io(path: impl Into<PathBuf>, what: &'static str, source: std::io::Error) -> Self {
        AnalysisError::Io {
            path: path.into(),
            what,
            source,
        }
    }
    pub(crate) fn params(
        path: impl Into<PathBuf>,
        element: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        AnalysisError::Params {
            path: path.into(),
            element: element.into(),
            reason: reason.into(),
        }
    }
}
