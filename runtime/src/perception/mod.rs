//! The perception half: frames to explanations, task requests to goals and their attempts,
//! and the robot's body for the self-filter.

pub(crate) mod attempt;
pub(crate) mod body_model;
pub(crate) mod perception_half;
