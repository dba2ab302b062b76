//! Joint state from the arm and joint commands to it, for the 7 arm joints in chain order.

use super::{JOINTS, Message, MessageError, Stamp, finite};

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
}

impl Message for JointCommand {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        finite("position", &self.position)?;
        finite("velocity", &self.velocity)?;
        finite("acceleration", &self.acceleration)
    }
}
