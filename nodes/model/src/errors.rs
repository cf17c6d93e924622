//! Errors of model construction. Every message names the file (or `<string>`), the URDF element and the reason.

use thiserror::Error;

/// Why a URDF could not be turned into a [`crate::Model`].
#[derive(Debug, Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("{file}: cannot read file: {source}")]
    Io {
        /// File name.
        file: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Malformed XML or a URDF element that does not parse (e.g. an unknown joint type, a missing attribute).
    #[error("{file}: malformed URDF: {reason}")]
    Xml {
        /// File name.
        file: String,
        /// Parser message.
        reason: String,
    },
    /// A joint type this crate does not model.
    #[error("{file}: joint `{joint}`: joint type `{kind}` is unsupported (only revolute, continuous, prismatic and fixed)")]
    UnsupportedJoint {
        /// File name.
        file: String,
        /// Joint name.
        joint: String,
        /// The offending type or feature.
        kind: String,
    },
    /// A joint names a link that does not exist.
    #[error("{file}: joint `{joint}`: {role} link `{link}` does not exist")]
    MissingLink {
        /// File name.
        file: String,
        /// Joint name.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// Link name.
        link: String,
    },
    /// Two elements with the same name.
    #[error("{file}: {element} `{name}` is defined twice")]
    Duplicate {
        /// File name.
        file: String,
        /// "link" or "joint".
        element: &'static str,
        /// Name.
        name: String,
    },
    /// The links and joints do not form a tree (a link with two parents, a cycle, several roots).
    #[error("{file}: {element}: not a tree: {reason}")]
    NotATree {
        /// File name.
        file: String,
        /// The element where it was detected, e.g. "link `a`".
        element: String,
        /// Reason.
        reason: String,
    },
    /// A joint axis of (near) zero length.
    #[error("{file}: joint `{joint}`: axis has zero length")]
    ZeroAxis {
        /// File name.
        file: String,
        /// Joint name.
        joint: String,
    },
    /// A mass that is negative or not finite, or zero with a non-zero rotational inertia.
    #[error("{file}: link `{link}`: bad mass {mass}: {reason}")]
    BadMass {
        /// File name.
        file: String,
        /// Link name.
        link: String,
        /// The mass.
        mass: f64,
        /// Reason.
        reason: String,
    },
    /// A rotational inertia that is not positive definite or violates the triangle inequality.
    #[error("{file}: link `{link}`: invalid inertia tensor: {reason}")]
    BadInertia {
        /// File name.
        file: String,
        /// Link name.
        link: String,
        /// Reason.
        reason: String,
    },
    /// A value that is not finite or out of range (origin, limit, ...).
    #[error("{file}: {element}: {reason}")]
    BadValue {
        /// File name.
        file: String,
        /// Element, e.g. "joint `j1` `<limit>`".
        element: String,
        /// Reason.
        reason: String,
    },
    /// A link named by the caller (chain end points) is not in the URDF.
    #[error("{file}: link `{link}` does not exist")]
    UnknownLink {
        /// File name.
        file: String,
        /// Link name.
        link: String,
    },
    /// `from_urdf_chain`: the root link is not an ancestor of the tip link.
    #[error("{file}: link `{root}` is not an ancestor of link `{tip}`: no chain between them")]
    NoChain {
        /// File name.
        file: String,
        /// Requested root.
        root: String,
        /// Requested tip.
        tip: String,
    },
}
