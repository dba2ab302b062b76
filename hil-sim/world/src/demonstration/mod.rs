//! Demonstrations with their ground truth: scripts played frame by frame, natural
//! chained and repetitive sets, scripts files, the set writer.

pub(crate) mod demos;
pub(crate) mod natural;
pub(crate) mod natural_repetitive;
pub(crate) mod script;
pub(crate) mod script_file;
