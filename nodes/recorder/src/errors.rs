//! Errors of the recorder.

use std::path::PathBuf;

use thiserror::Error;

/// Why recording could not start or had to stop.
#[derive(Debug, Error)]
pub enum RecorderError {
    /// A parameter or command-line option is wrong (exit code 2).
    #[error("parameter '{param}': {reason}")]
    Config { param: String, reason: String },
    /// The ROS arguments or parameter files are wrong (exit code 2).
    #[error(transparent)]
    Runtime(#[from] coop_runtime::RuntimeError),
    /// The bag could not be created or written (names the path).
    #[error("bag {dir}: {source}")]
    Bag {
        dir: PathBuf,
        #[source]
        source: coop_msgs::bag::BagError,
    },
    /// DDS entities could not be created.
    #[error("DDS: {0}")]
    Dds(String),
    /// A `.msg` search directory could not be read.
    #[error("{path}: cannot read message definitions: {reason}")]
    MsgPath { path: PathBuf, reason: String },
    /// The summary file could not be written.
    #[error("{path}: cannot write the recording summary: {reason}")]
    SummaryFile { path: PathBuf, reason: String },
}

impl RecorderError {
    pub(crate) fn config(param: &str, reason: impl Into<String>) -> Self {
        RecorderError::Config {
            param: param.to_string(),
            reason: reason.into(),
        }
    }

    pub(crate) fn dds(e: impl std::fmt::Debug) -> Self {
        RecorderError::Dds(format!("{e:?}"))
    }

    /// Process exit code for this error: 2 for bad configuration, 1 for anything else.
    pub fn exit_code(&self) -> i32 {
        match self {
            RecorderError::Config { .. } | RecorderError::Runtime(_) => 2,
            RecorderError::MsgPath { .. } => 2,
            RecorderError::Bag { .. }
            | RecorderError::Dds(_)
            | RecorderError::SummaryFile { .. } => 1,
        }
    }
}
