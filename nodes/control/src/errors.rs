//! Errors of the control crate: every refusal names the offending quantity and the reason.

use thiserror::Error;

/// Errors raised when building parameters or checking them (never on the per-cycle path).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControlError {
    /// A parameter is not finite, has the wrong sign or an impossible value.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter { name: String, reason: String },
    /// The discretised impedance (28) is not stable.
    #[error("unstable impedance: {reason}")]
    UnstableImpedance { reason: String },
    /// A requested object impedance (27) cannot be realised by the grasp.
    #[error("object impedance not realisable: {reason}")]
    Unrealisable { reason: String },
    /// A trajectory description is malformed.
    #[error("invalid trajectory: {reason}")]
    InvalidTrajectory { reason: String },
    /// A kinematic model could not be used.
    #[error("kinematics: {reason}")]
    Kinematics { reason: String },
}

impl ControlError {
    pub(crate) fn param(name: &str, reason: impl Into<String>) -> Self {
        ControlError::InvalidParameter {
            name: name.to_string(),
            reason: reason.into(),
        }
    }
}
