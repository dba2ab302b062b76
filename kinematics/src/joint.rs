//! One movable joint of a chain: its kind, axis, fixed origin and limits.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// How a joint moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis within position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis within position limits.
    Prismatic,
}

/// The `<safety_controller>` soft limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftLimits {
    /// Soft position limits; `None` for a continuous joint.
    pub position: Option<(f64, f64)>,
    /// Position gain.
    pub k_position: f64,
    /// Velocity gain.
    pub k_velocity: f64,
}

/// A joint's limits. Continuous joints have no position limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Hard position limits (rad or m); `None` for a continuous joint.
    pub position: Option<(f64, f64)>,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
    /// Effort limit (N m or N).
    pub effort: f64,
    /// Soft limits, when the description has a safety controller.
    pub soft: Option<SoftLimits>,
}

impl Limits {
    /// True when `q` is within the hard position limits (always for continuous joints).
    pub fn contains(&self, q: f64) -> bool {
        self.position.is_none_or(|(lo, hi)| (lo..=hi).contains(&q))
    }
}

/// A movable joint and the fixed transform from the previous joint's frame to its own.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Previous frame to this joint's frame at q = 0 (fixed joints folded in).
    pub origin: Isometry3<f64>,
    /// Limits.
    pub limits: Limits,
}

impl Joint {
    /// The joint's own motion at position `q`.
    pub fn motion(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&self.axis, q))
            }
            JointKind::Prismatic => {
                Isometry3::from_parts(Translation3::from(self.axis.into_inner() * q), UnitQuaternion::identity())
            }
        }
    }

    /// `origin * motion(q)`: previous frame to the frame after this joint.
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        self.origin * self.motion(q)
    }
}
