//! Errors of this crate.

use thiserror::Error;

/// A `.msg` text or `ros2msg` definition could not be parsed or resolved.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum SchemaError {
    #[error("line {line}: {reason}")]
    Syntax { line: usize, reason: String },
    #[error("bad type name `{0}` (expected pkg/Type or pkg/msg/Type)")]
    BadTypeName(String),
    #[error("unknown message type `{0}`")]
    Unknown(String),
    #[error("type `{0}` appears twice in the definition")]
    Duplicate(String),
    #[error("type `{0}`: nesting too deep (cycle?)")]
    TooDeep(String),
}

/// CDR encoding or decoding failed.
#[derive(Debug, Error)]
pub enum CdrError {
    #[error("CDR payload of {0} bytes is shorter than the 4-byte encapsulation header")]
    TooShort(usize),
    #[error(
        "unsupported CDR encapsulation {0:02x} {1:02x} (expected CDR_LE 00 01 or CDR_BE 00 00)"
    )]
    Encapsulation(u8, u8),
    #[error("CDR: {0}")]
    Codec(#[from] cdr_encoding::Error),
}
