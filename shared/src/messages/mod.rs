//! IPC message types for iceoryx2: `#[repr(C)]`, fixed size, plain data (no pointers,
//! no enums, no `bool`: every field is valid for any bit pattern, because a peer process
//! writes them), each with `validate()` that rejects what the receiver must not act on.
//!
//! With the `zero-copy` feature each type implements iceoryx2's `ZeroCopySend`.

mod bytes;
mod camera;
mod error;
mod explanation;
mod joint;
mod stamp;
mod status;
mod task;

pub use bytes::{LengthError, Plain};
pub use camera::{CameraFrame, Frame64, Frame128, Intrinsics, ObjectEntry, ObjectTable};
pub use error::MessageError;
pub use explanation::{Explanation, PairExplanation, PlanStep, REFUSAL_CAPACITY, Refusal};
pub use joint::{Gripper, JointCommand, JointState};
pub use stamp::Stamp;
pub use status::{FaultCode, FaultCounters, RuntimeMode, RuntimeStatus, TaskOutcome};
pub use task::TaskRequest;

/// Joints of the PR2 arm.
pub const JOINTS: usize = 7;
/// Most objects a frame's table lists.
pub const MAX_OBJECTS: usize = 8;
/// Most (target, referent) pairs an explanation reports (4 objects, 12 ordered pairs).
pub const MAX_PAIRS: usize = 12;
/// Most plan steps an explanation carries.
pub const MAX_PLAN_STEPS: usize = 32;
/// Bytes of instruction text a task request carries.
pub const INSTRUCTION_CAPACITY: usize = 160;
/// The code that marks "no label" / "unknown" in a `u8` code field.
pub const NONE_CODE: u8 = 0xFF;
/// Instance id of pixels that belong to no object.
pub const BACKGROUND_ID: u8 = 0;

/// A message that can be checked on receipt.
pub trait Message {
    /// Its sequence number and time stamp.
    fn stamp(&self) -> Stamp;

    /// Checks every field; `previous` is the stamp of the last message accepted on the
    /// same service, and this one must come strictly after it.
    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError>;
}

pub(crate) fn finite(field: &'static str, values: &[f64]) -> Result<(), MessageError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(MessageError::NonFinite { field, index }),
        None => Ok(()),
    }
}

#[cfg(feature = "zero-copy")]
mod zero_copy {
    use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

    use super::*;

    // SAFETY (for every impl below): each type is `#[repr(C)]`, holds only integers,
    // floats and arrays of them (no pointers, references, enums or bools, so every bit
    // pattern is a valid value and nothing points outside the shared segment), and has
    // the same layout in every process built from this crate.
    // SAFETY: see above.
    unsafe impl<const W: usize, const H: usize> ZeroCopySend for CameraFrame<W, H> {}
    // SAFETY: see above.
    unsafe impl ZeroCopySend for JointState {}
    // SAFETY: see above.
    unsafe impl ZeroCopySend for JointCommand {}
    // SAFETY: see above.
    unsafe impl ZeroCopySend for TaskRequest {}
    // SAFETY: see above.
    unsafe impl ZeroCopySend for Explanation {}
    // SAFETY: see above.
    unsafe impl ZeroCopySend for RuntimeStatus {}
}
