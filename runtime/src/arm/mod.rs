//! The control half and what guards the arm: joint state and goal to a command (QP IK +
//! Ruckig), the command envelope, the solver-free brake, the joint-state watchdog.

pub(crate) mod brake;
pub(crate) mod control;
pub(crate) mod control_half;
pub(crate) mod envelope;
pub(crate) mod watchdog;
