//! Explaining a demonstration online: segments, committed symbols, plan steps, and the task essence over demonstrations.

pub(crate) mod essence;
pub(crate) mod explain;
