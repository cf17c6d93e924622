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
    /// A weighted pseudo-inverse of the grasp matrix (25) does not exist for the given metric.
    #[error("weighted pseudo-inverse of G: {reason}")]
    SingularGrasp { reason: String },
    /// A team's wrenches do not fit the team (the team maths of [`crate::team`], sized at run time).
    #[error(
        "team wrench split: {grasps} grasp points, {wrenches} wrenches and room for {outputs} results; \
         expected the same number of each, at least one"
    )]
    TeamSize {
        grasps: usize,
        wrenches: usize,
        outputs: usize,
    },
    /// A requested object rotational impedance (27) is lower than the translational arm impedances
    /// already give through the grasp spread (see [`crate::object_impedance`]).
    #[error(
        "object rotational {quantity} too low about axis ({:.3}, {:.3}, {:.3}): requested {requested:.4}, \
         the grasp spread already gives {bound:.4} (every arm would need a negative rotational {quantity}); \
         raise the rotational {quantity} to at least {bound:.4} about that axis or lower the translational one",
        axis[0], axis[1], axis[2]
    )]
    BelowGraspSpread {
        /// `"M"`, `"D"` or `"K"`.
        quantity: String,
        /// Object-frame direction in which the requested rotational block is too low.
        axis: [f64; 3],
        /// `u^T X_rr u` requested in that direction.
        requested: f64,
        /// `u^T (sum_i -S(rho_i) A_i S(rho_i)) u`: what the translational blocks already give.
        bound: f64,
    },
}

impl ControlError {
    pub(crate) fn param(name: &str, reason: impl Into<String>) -> Self {
        ControlError::InvalidParameter {
            name: name.to_string(),
            reason: reason.into(),
        }
    }
}
