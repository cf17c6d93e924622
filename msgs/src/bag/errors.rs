//! Errors of the bag writer.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// A bag could not be created or written. Every failure to write is reported, never dropped.
#[derive(Debug, Error)]
pub enum BagError {
    #[error("{path}: cannot {op}: {source}")]
    Io {
        path: PathBuf,
        op: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("{0}: bag directory exists and is not empty")]
    NotEmpty(PathBuf),
    #[error("{path}: MCAP: {source}")]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    #[error("topic `{0}` was added twice")]
    DuplicateTopic(String),
    #[error("topic `{topic}`: {reason}")]
    BadTopic { topic: String, reason: String },
    #[error("topic `{0}` was not added to the bag")]
    UnknownTopic(String),
    #[error("topic `{topic}`: a payload of {len} bytes is not CDR with an encapsulation header")]
    BadPayload { topic: String, len: usize },
    #[error("encoding a message: {0}")]
    Encode(String),
    #[error("the bag was already finished")]
    Finished,
}

impl BagError {
    pub(crate) fn io(path: &Path, op: &'static str, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            op,
            source,
        }
    }
    pub(crate) fn mcap(path: &Path, source: mcap::McapError) -> Self {
        Self::Mcap {
            path: path.to_path_buf(),
            source,
        }
    }
}
