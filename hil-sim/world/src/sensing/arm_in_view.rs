//! The arm that holds a robot demo's moved object, as the world renders it: at each
//! frame, joints that put the tool at the frame's gripper pose, and the fingers closed
//! on the object's sides. Reaching a pose is the robot's own kinematics (a QP IK, with
//! a solver the world does not build), so the joints come from an [`ArmPoser`] the
//! simulator gives.

use nalgebra::Isometry3;
use shared::messages::{Gripper, JOINTS};

use crate::geometry::scene::SceneObject;
use crate::sensing::robot_body::{BodyPart, finger_gap, robot_parts};

/// Joints for a tool pose, from the last ones: what a demo's arm needs of IK.
pub trait ArmPoser {
    /// Back to the joints a demo starts from.
    fn start(&mut self);
    /// Joints that put the tool at `tool`, starting from the last ones; where the pose
    /// is out of reach, the closest found. Returns them and whether it reached.
    fn reach(&mut self, tool: &Isometry3<f64>) -> ([f64; JOINTS], bool);
    /// The arm, for forward kinematics of its links.
    fn arm(&self) -> &kinematics::Arm<JOINTS>;
}

/// Makes the poser of a set's recorder (a function, so set options stay plain data).
pub type ArmSource = fn() -> Box<dyn ArmPoser>;

/// A recorder's arm: its poser and the parts drawn this frame.
pub(crate) struct ArmInView {
    poser: Box<dyn ArmPoser>,
    parts: Vec<BodyPart>,
    /// Frames whose gripper pose was out of reach (drawn where IK got to).
    pub(crate) unreached: usize,
}

impl ArmInView {
    pub(crate) fn new(poser: Box<dyn ArmPoser>) -> ArmInView {
        ArmInView { poser, parts: Vec::new(), unreached: 0 }
    }

    /// A new demo: the arm back at its start.
    pub(crate) fn start(&mut self) {
        self.poser.start();
    }

    /// The arm holding `held` with the tool at `pose`.
    pub(crate) fn place(&mut self, pose: &[f32; 6], held: &SceneObject) -> &[BodyPart] {
        let (q, reached) = self.poser.reach(&kinematics::pose_of(pose));
        self.unreached += usize::from(!reached);
        let gap = finger_gap(Gripper::Closed, Some(held.radius));
        robot_parts(self.poser.arm(), &q, gap, &mut self.parts);
        &self.parts
    }
}
