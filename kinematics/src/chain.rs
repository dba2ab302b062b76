//! A serial chain read from URDF: the movable joints between two links, fixed joints
//! folded into their neighbours, and joints held at a value folded the same way.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Unit, Vector3};

use crate::arm::Arm;
use crate::body::LinkCapsule;
use crate::error::ChainError;
use crate::joint::{Joint, JointKind, Limits, SoftLimits};
use crate::origin::pose;

/// The chain from `base` to `tip`, with a dynamic number of movable joints. Turn it
/// into a fixed-size [`Arm`] with [`SerialChain::into_arm`].
#[derive(Clone, Debug, PartialEq)]
pub struct SerialChain {
    /// The base link.
    pub base: String,
    /// The tip link.
    pub tip: String,
    /// The movable joints, base first. A joint's `origin` holds every fixed transform
    /// since the previous movable joint.
    pub joints: Vec<Joint>,
    /// Last movable joint's frame to the tip (the base to the tip if none moves).
    pub tip_offset: Isometry3<f64>,
    /// The collision capsules of the links from the base to the tip (the base's own
    /// included), each on the moving frame that carries it.
    pub body: Vec<LinkCapsule>,
    /// Collision shapes of those links that are not capsules or spheres (meshes,
    /// boxes, cylinders): left out of `body`.
    pub unused_collision: usize,
}

impl SerialChain {
    /// Reads a URDF file and extracts the chain from `base` to `tip`.
    pub fn from_urdf_file(path: impl AsRef<Path>, base: &str, tip: &str) -> Result<SerialChain, ChainError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ChainError::Malformed(format!("cannot read {}: {e}", path.display())))?;
        Self::from_urdf_str(&text, base, tip)
    }

    /// Parses URDF text and extracts the chain from `base` to `tip`.
    pub fn from_urdf_str(text: &str, base: &str, tip: &str) -> Result<SerialChain, ChainError> {
        // urdf-rs's XML layer (RustyXML 0.3) panics on some malformed documents (an
        // element with an unbound namespace prefix, found by fuzzing) instead of
        // returning an error; a bad description file must be refused, not crash the
        // process that reads it.
        let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(text))
            .map_err(|_| ChainError::Malformed("the XML parser failed on this document".into()))?;
        let robot = parsed.map_err(|e| ChainError::Malformed(e.to_string()))?;
        Self::from_robot(&robot, base, tip)
    }

    /// Extracts the chain from `base` to `tip` of a parsed robot.
    pub fn from_robot(robot: &urdf_rs::Robot, base: &str, tip: &str) -> Result<SerialChain, ChainError> {
        for link in [base, tip] {
            if !robot.links.iter().any(|l| l.name == link) {
                return Err(ChainError::MissingLink(link.to_string()));
            }
        }
        let path = joints_between(robot, base, tip)?;

        let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut joints = Vec::new();
        let mut pending = Isometry3::identity();
        let (mut body, mut unused_collision) = LinkCapsule::of_link(links[base], None, &pending)?;
        for j in path {
            let origin = pending * pose(&j.origin);
            // The child link's capsules ride on the last movable joint's frame, after
            // the fixed transforms since (or on this joint's, once it is pushed below).
            let child = links.get(j.child.link.as_str()).copied();
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    pending = origin;
                    if let Some(l) = child {
                        let (c, n) = LinkCapsule::of_link(l, joints.len().checked_sub(1), &pending)?;
                        body.extend(c);
                        unused_collision += n;
                    }
                    continue;
                }
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                ref other => {
                    return Err(ChainError::UnsupportedJoint { joint: j.name.clone(), kind: format!("{other:?}") });
                }
            };
            joints.push(movable(j, kind, origin)?);
            pending = Isometry3::identity();
            if let Some(l) = child {
                let (c, n) = LinkCapsule::of_link(l, Some(joints.len() - 1), &pending)?;
                body.extend(c);
                unused_collision += n;
            }
        }
        Ok(SerialChain {
            base: base.to_string(),
            tip: tip.to_string(),
            joints,
            tip_offset: pending,
            body,
            unused_collision,
        })
    }

    /// Holds the movable joint `name` at `value`, folding it into its neighbours (as
    /// `--fixed torso_lift_joint=0.1` does).
    pub fn hold(mut self, name: &str, value: f64) -> Result<SerialChain, ChainError> {
        let i = self.joints.iter().position(|j| j.name == name).ok_or_else(|| ChainError::NotInChain(name.into()))?;
        let j = self.joints.remove(i);
        if !value.is_finite() || !j.limits.contains(value) {
            return Err(ChainError::HeldOutOfLimits { joint: name.into(), value });
        }
        let t = j.transform(value);
        // The held joint's moving frame is now the previous joint's frame times `t`.
        for c in &mut self.body {
            match c.joint {
                Some(k) if k == i => {
                    c.joint = i.checked_sub(1);
                    (c.a, c.b) = (t * c.a, t * c.b);
                }
                Some(k) if k > i => c.joint = Some(k - 1),
                _ => {}
            }
        }
        match self.joints.get_mut(i) {
            Some(next) => next.origin = t * next.origin,
            None => self.tip_offset = t * self.tip_offset,
        }
        Ok(self)
    }

    /// Names of the movable joints, base first.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// The fixed-size arm; refuses a chain with another number of movable joints.
    pub fn into_arm<const N: usize>(self) -> Result<Arm<N>, ChainError> {
        let found = self.joints.len();
        let joints: [Joint; N] = self.joints.try_into().map_err(|_| ChainError::DofMismatch { expected: N, found })?;
        Ok(Arm::new(self.base, self.tip, joints, self.tip_offset).with_body(self.body))
    }
}

/// The joints from `base` down to `tip`, base first.
fn joints_between<'r>(robot: &'r urdf_rs::Robot, base: &str, tip: &str) -> Result<Vec<&'r urdf_rs::Joint>, ChainError> {
    let parent_joint: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    // Walk up from the tip; reaching the root without meeting the base means the
    // tip hangs off another branch.
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(j) = parent_joint.get(link) else {
            return Err(ChainError::NotBelow { base: base.to_string(), tip: tip.to_string() });
        };
        path.push(*j);
        link = j.parent.link.as_str();
        if path.len() > robot.joints.len() {
            return Err(ChainError::Malformed("the joints form a cycle".into()));
        }
    }
    path.reverse();
    Ok(path)
}

/// A movable joint of the chain, its limits checked.
fn movable(j: &urdf_rs::Joint, kind: JointKind, origin: Isometry3<f64>) -> Result<Joint, ChainError> {
    let axis = Vector3::from(*j.axis.xyz);
    let finite = axis.iter().all(|v| v.is_finite())
        && [j.limit.lower, j.limit.upper, j.limit.velocity, j.limit.effort].iter().all(|v| v.is_finite());
    // Inverted position limits (lower above upper) or a velocity limit that is not
    // positive leave nothing a controller could command; clamping to them panics.
    let ordered = kind == JointKind::Continuous || j.limit.lower <= j.limit.upper;
    if !finite || axis.norm() < 1e-12 || !ordered || j.limit.velocity <= 0.0 {
        return Err(ChainError::BadJoint(j.name.clone()));
    }
    let position = (kind != JointKind::Continuous).then_some((j.limit.lower, j.limit.upper));
    let soft = j.safety_controller.as_ref().map(|s| SoftLimits {
        position: (kind != JointKind::Continuous).then_some((s.soft_lower_limit, s.soft_upper_limit)),
        k_position: s.k_position,
        k_velocity: s.k_velocity,
    });
    Ok(Joint {
        name: j.name.clone(),
        kind,
        axis: Unit::new_normalize(axis),
        origin,
        limits: Limits { position, velocity: j.limit.velocity, effort: j.limit.effort, soft },
    })
}
