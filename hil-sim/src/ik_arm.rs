//! The PR2 arm placed by the project's own IK (kinematics' QP step), from a nominal
//! posture: the [`ArmPoser`] that renders a robot demo's arm, and the joints the
//! runtime would read at each frame of such a demo.

use kinematics::{Arm, IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, pr2};
use nalgebra::Isometry3;
use shared::dataset::Frame;
use shared::messages::JOINTS;
use world::ArmPoser;

/// A nominal arm posture the grasp IK starts from.
pub const Q_NOMINAL: [f64; JOINTS] = [-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0];

/// The shipped PR2 description's right arm, reaching from the last joints.
pub struct IkArm {
    arm: Arm<JOINTS>,
    ik: IkSolver<JOINTS>,
    q: JointVector<JOINTS>,
}

impl IkArm {
    /// The arm at [`Q_NOMINAL`].
    pub fn new() -> IkArm {
        // The project's own description, shipped in the kinematics crate and read by
        // its tests: it does not fail.
        let arm = pr2::right_arm(pr2::DEFAULT_TORSO).expect("the shipped PR2 description");
        let ik = IkSolver::new(&arm, IkSettings::default());
        IkArm { arm, ik, q: JointVector::from_column_slice(&Q_NOMINAL) }
    }

    /// As an [`world::ArmSource`] gives it.
    pub fn boxed() -> Box<dyn ArmPoser> {
        Box::new(IkArm::new())
    }
}

impl Default for IkArm {
    fn default() -> IkArm {
        IkArm::new()
    }
}

impl ArmPoser for IkArm {
    fn start(&mut self) {
        self.q = JointVector::from_column_slice(&Q_NOMINAL);
    }

    fn reach(&mut self, tool: &Isometry3<f64>) -> ([f64; JOINTS], bool) {
        let r = self.ik.reach(&self.arm, &self.q, tool, &ReachSettings::default());
        self.q = r.q;
        (std::array::from_fn(|d| self.q[d]), r.status == ReachStatus::Reached)
    }

    fn arm(&self) -> &Arm<JOINTS> {
        &self.arm
    }
}

/// The arm's joints at each frame of a robot demo rendered with the arm: IK to each
/// frame's gripper pose from the last frame's joints, as the recorder placed it.
pub fn arm_joints(frames: &[Frame]) -> Vec<[f64; JOINTS]> {
    let mut a = IkArm::new();
    frames.iter().map(|f| a.reach(&kinematics::pose_of(&f.pose)).0).collect()
}
