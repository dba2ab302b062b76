//! Why a chain could not be built from a robot description.

use std::fmt;

/// A robot description that does not give the chain asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainError {
    /// The file is not valid URDF (XML or schema error), with the parser's message.
    Malformed(String),
    /// No link of this name.
    MissingLink(String),
    /// The tip is not below the base in the kinematic tree: the path between them would
    /// go up one branch and down another.
    NotBelow {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A joint type a serial arm chain cannot hold (floating, planar, spherical).
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint named to hold at a value is not a movable joint of the chain.
    NotInChain(String),
    /// The chain has another number of movable joints than the type asks for.
    DofMismatch {
        /// Joints the type holds.
        expected: usize,
        /// Movable joints in the chain.
        found: usize,
    },
    /// A joint's axis has zero length or a value is not finite.
    BadJoint(String),
    /// A joint held at a value outside its limits.
    HeldOutOfLimits {
        /// The joint.
        joint: String,
        /// The value asked for.
        value: f64,
    },
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ChainError::Malformed(m) => write!(f, "malformed URDF: {m}"),
            ChainError::MissingLink(l) => write!(f, "no link named {l:?} in the robot description"),
            ChainError::NotBelow { base, tip } => {
                write!(f, "link {tip:?} is not below {base:?}: the path between them branches")
            }
            ChainError::UnsupportedJoint { joint, kind } => {
                write!(f, "joint {joint:?} has type {kind}, which a serial chain cannot hold")
            }
            ChainError::NotInChain(j) => write!(f, "joint {j:?} is not a movable joint of the chain"),
            ChainError::DofMismatch { expected, found } => {
                write!(f, "chain has {found} movable joints, {expected} expected")
            }
            ChainError::BadJoint(j) => {
                write!(f, "joint {j:?} has a zero axis, a non-finite value, inverted position limits or no velocity")
            }
            ChainError::HeldOutOfLimits { joint, value } => {
                write!(f, "joint {joint:?} cannot be held at {value}: outside its limits")
            }
        }
    }
}

impl std::error::Error for ChainError {}
