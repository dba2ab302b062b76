//! Kinematics of the PR2's right arm, from its URDF.
//!
//! | concept | where |
//! |---|---|
//! | a serial chain between two URDF links, fixed joints folded, held joints folded the same way | [`SerialChain`] |
//! | the fixed-size arm: forward kinematics and the 6 x N geometric Jacobian, no allocation | [`Arm`], [`Jacobian`] |
//! | the links' collision capsules, placed in the base frame at a joint position | [`LinkCapsule`], [`Arm::place_body`] |
//! | a joint, its kind and limits | [`Joint`], [`Limits`] |
//! | the pose convention (x, y, z, roll, pitch, yaw as six numbers); the 6-D pose error | [`pose_of`]; [`pose_error`] |
//! | one differential IK step as a QP (clarabel; feature `ik`, on by default), set up once, updated in place | [`IkSolver`], [`Step`] |
//! | steps repeated until a pose is reached (with seeded restarts), or the closest found | [`Reach`], [`restart_position`] |
//! | the project's own PR2 right-arm description | [`pr2::right_arm`] |
//!
//! IK reaches a pose the arm can take:
//!
//! ```
//! use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, pr2};
//! let arm = pr2::right_arm(pr2::DEFAULT_TORSO)?;
//! let goal = arm.fk(&JointVector::<7>::from_column_slice(&[-0.4, 0.3, -1.2, -1.0, 0.4, -0.9, 0.1]));
//! let mut ik = IkSolver::new(&arm, IkSettings::default());
//! let start = JointVector::<7>::from_column_slice(&[0.0, 0.0, 0.0, -0.5, 0.0, -0.5, 0.0]);
//! let r = ik.reach(&arm, &start, &goal, &ReachSettings::default());
//! assert_eq!(r.status, ReachStatus::Reached);
//! # Ok::<(), kinematics::ChainError>(())
//! ```
#![forbid(unsafe_code)]
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

mod arm;
mod body;
mod chain;
mod error;
#[cfg(feature = "ik")]
mod ik;
mod joint;
mod origin;
mod pose;
pub mod pr2;
#[cfg(feature = "ik")]
mod reach;

pub use arm::{Arm, Jacobian, JointVector};
pub use body::LinkCapsule;
pub use chain::SerialChain;
pub use error::ChainError;
#[cfg(feature = "ik")]
pub use ik::{IkSettings, IkSolver, Step, StepStatus};
pub use joint::{Joint, JointKind, Limits, SoftLimits};
pub use pose::{error_norms, pose_error, pose_of};
#[cfg(feature = "ik")]
pub use reach::{Reach, ReachSettings, ReachStatus, restart_position};
