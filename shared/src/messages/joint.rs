//! Joint state from the arm and joint commands to it, for the 7 arm joints in chain
//! order, with the gripper's command beside the arm's.

use super::{JOINTS, Message, MessageError, Stamp, finite};
use crate::vocab_enum::vocab_enum;

vocab_enum! {
    /// What the gripper should do (the arm holds the target when a task starts).
    pub enum Gripper {
        /// Closed on what it holds (or on nothing).
        Closed = "closed",
        /// Open: what it held is released.
        Open = "open",
    }
}

/// Measured joint state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct JointState {
    /// Sequence and measurement time.
    pub stamp: Stamp,
    /// Positions (rad).
    pub position: [f64; JOINTS],
    /// Velocities (rad/s).
    pub velocity: [f64; JOINTS],
    /// Efforts (N m).
    pub effort: [f64; JOINTS],
}

impl Message for JointState {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        finite("position", &self.position)?;
        finite("velocity", &self.velocity)?;
        finite("effort", &self.effort)
    }
}

/// One jerk-limited set point for the arm.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct JointCommand {
    /// Sequence and the time the command is for.
    pub stamp: Stamp,
    /// Positions (rad).
    pub position: [f64; JOINTS],
    /// Velocities (rad/s).
    pub velocity: [f64; JOINTS],
    /// Accelerations (rad/s^2).
    pub acceleration: [f64; JOINTS],
    /// A [`Gripper`] code (the default, 0, is closed).
    pub gripper: u8,
    /// Zero.
    pub reserved: [u8; 7],
}

impl JointCommand {
    /// The gripper command, if the code is valid.
    pub fn gripper(&self) -> Option<Gripper> {
        Gripper::from_code(self.gripper)
    }
}

impl Message for JointCommand {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        finite("position", &self.position)?;
        finite("velocity", &self.velocity)?;
        finite("acceleration", &self.acceleration)?;
        if self.gripper().is_none() {
            return Err(MessageError::OutOfRange { field: "gripper", index: 0 });
        }
        Ok(())
    }
}
