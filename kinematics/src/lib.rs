//! Kinematics of the PR2's right arm.
//!
//! - [`chain`]: a serial chain between two links of a URDF (urdf-rs), fixed joints
//!   folded, joints held at a value folded the same way.
//! - [`arm`]: the fixed-size arm: FK and the 6 x N geometric Jacobian, no allocation.
//! - [`pose`]: the 6-D pose error.
//! - [`ik`]: one differential IK step as a QP in clarabel, set up once, updated in place.
//! - [`reach`]: repeated steps until a pose is reached, or the closest pose found.
//! - [`pr2`]: the project's own PR2 right-arm description, used by default.

pub mod arm;
pub mod chain;
pub mod error;
pub mod ik;
pub mod joint;
pub mod pose;
pub mod pr2;
pub mod reach;

pub use arm::{Arm, Jacobian, JointVector};
pub use chain::SerialChain;
pub use error::ChainError;
pub use ik::{IkSettings, IkSolver, Step, StepStatus};
pub use joint::{Joint, JointKind, Limits, SoftLimits};
pub use pose::{error_norms, pose_error};
pub use reach::{Reach, ReachSettings, ReachStatus};
