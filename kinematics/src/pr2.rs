//! The project's own PR2 right-arm description, shipped in the crate and used by
//! default: `base_link` -> `torso_lift_link` (prismatic) -> 7 arm joints ->
//! `r_gripper_tool_frame`.

use crate::arm::Arm;
use crate::chain::SerialChain;
use crate::error::ChainError;
use shared::messages::JOINTS;

/// The URDF text of the description (`robots/pr2_right_arm.urdf`).
pub const URDF: &str = include_str!("../robots/pr2_right_arm.urdf");
/// The base link of poses the runtime works in.
pub const BASE: &str = "base_link";
/// The first link of the arm proper.
pub const TORSO: &str = "torso_lift_link";
/// The gripper's tool frame.
pub const TIP: &str = "r_gripper_tool_frame";
/// The torso joint, held at a fixed height while the arm moves.
pub const TORSO_JOINT: &str = "torso_lift_joint";
/// The torso height the reference vectors (and the simulator) use.
pub const DEFAULT_TORSO: f64 = 0.1;
/// The arm's 7 joints, in chain order.
pub const ARM_JOINTS: [&str; JOINTS] = [
    "r_shoulder_pan_joint",
    "r_shoulder_lift_joint",
    "r_upper_arm_roll_joint",
    "r_elbow_flex_joint",
    "r_forearm_roll_joint",
    "r_wrist_flex_joint",
    "r_wrist_roll_joint",
];

/// The 7-joint right arm from `base_link` to the tool frame, torso held at `torso` m.
pub fn right_arm(torso: f64) -> Result<Arm<JOINTS>, ChainError> {
    SerialChain::from_urdf_str(URDF, BASE, TIP)?.hold(TORSO_JOINT, torso)?.into_arm()
}
