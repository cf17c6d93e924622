//! Errors of the benchmark (each names the file or option and the reason).

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("{0}")]
    Usage(String),
    #[error("{file}: {reason}")]
    Io { file: PathBuf, reason: String },
    #[error("{file}: {reason}")]
    Json { file: PathBuf, reason: String },
    #[error("case {case}: {reason}")]
    Case { case: String, reason: String },
    #[error("results schema: {0}")]
    Schema(String),
}

impl BenchError {
    pub fn io(file: &Path, e: std::io::Error) -> BenchError {
        BenchError::Io {
            file: file.to_path_buf(),
            reason: e.to_string(),
        }
    }
}
