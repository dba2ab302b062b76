//! Every IPC message as the bytes it is in shared memory, and back: what a recording
//! stores so that a replay sees exactly what the runtime saw. The types are `#[repr(C)]`
//! with their padding spelled out as reserved fields (checked below at compile time:
//! a field added without its padding fails the build), so their bytes are all
//! initialised; every bit pattern is a valid value (see the module above), so any bytes
//! of the right length are a message, which `validate()` then judges as on receipt.

use core::mem::size_of;

use super::{
    CameraFrame, Explanation, FaultCounters, Intrinsics, JointCommand, JointState, ObjectEntry, ObjectTable,
    PairExplanation, PlanStep, REFUSAL_CAPACITY, Refusal, RuntimeStatus, Stamp, TaskRequest,
};
use crate::messages::{INSTRUCTION_CAPACITY, JOINTS, MAX_OBJECTS, MAX_PAIRS, MAX_PLAN_STEPS};
use crate::spec::MAX_GROUPS;

/// Bytes of the wrong length for the message they are read as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LengthError {
    /// The message type.
    pub message: &'static str,
    /// Its size.
    pub expected: usize,
    /// The bytes given.
    pub found: usize,
}

impl core::fmt::Display for LengthError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} is {} bytes, got {}", self.message, self.expected, self.found)
    }
}

#[cfg(feature = "std")]
impl std::error::Error for LengthError {}

/// A message whose bytes are all initialised and whose every bit pattern is valid.
///
/// # Safety
/// The implementing type must be `#[repr(C)]` without padding (every byte belongs to a
/// field) and hold only integers, floats and arrays of them.
pub unsafe trait Plain: Sized {
    /// The type's name, for errors and a recording's schema.
    const NAME: &'static str;
    /// A compile-time check of the type's layout, evaluated by every method (a generic
    /// type whose padding depends on its parameters asserts it here).
    const NO_PADDING: () = ();

    /// The message's bytes (native byte order; recordings say which).
    fn as_bytes(&self) -> &[u8] {
        let () = Self::NO_PADDING;
        // SAFETY: `Self` has no padding and only plain fields (the trait's contract), so
        // all `size_of::<Self>()` bytes behind `self` are initialised and borrowed with it.
        unsafe { core::slice::from_raw_parts((self as *const Self).cast::<u8>(), size_of::<Self>()) }
    }

    /// Overwrites `self` with `bytes` (in place: a frame is too large for the stack).
    fn copy_from_bytes(&mut self, bytes: &[u8]) -> Result<(), LengthError> {
        let () = Self::NO_PADDING;
        if bytes.len() != size_of::<Self>() {
            return Err(LengthError { message: Self::NAME, expected: size_of::<Self>(), found: bytes.len() });
        }
        // SAFETY: `bytes` has exactly the size of `Self` and does not overlap `self` (it
        // is borrowed shared while `self` is borrowed mutably); every bit pattern is a
        // valid `Self` (the trait's contract).
        unsafe { core::ptr::copy_nonoverlapping(bytes.as_ptr(), (self as *mut Self).cast::<u8>(), bytes.len()) };
        Ok(())
    }
}

/// Fails the build when `T`'s size is not the sum of its fields' sizes (padding).
macro_rules! no_padding {
    ($t:ty, $($field:ty),+) => {
        const _: () = assert!(size_of::<$t>() == 0 $(+ size_of::<$field>())+, "padding in a message type");
    };
}

no_padding!(Stamp, u64, u64);
no_padding!(Intrinsics, [f32; 4]);
no_padding!(ObjectEntry, [u8; 5], [u8; 3]);
no_padding!(ObjectTable, u8, [u8; 7], [ObjectEntry; MAX_OBJECTS]);
no_padding!(PairExplanation, [u8; 4], [u8; MAX_GROUPS], [u8; 2], [f32; MAX_GROUPS]);
no_padding!(PlanStep, u64, [u8; 4], [u8; 4]);
no_padding!(Refusal, Stamp, u16, [u8; 6], [u8; REFUSAL_CAPACITY]);
no_padding!(
    Explanation,
    Stamp,
    u64,
    [u8; 2],
    [u8; 6],
    [PairExplanation; MAX_PAIRS],
    [PlanStep; MAX_PLAN_STEPS],
    Refusal
);
no_padding!(JointState, Stamp, [[f64; JOINTS]; 3]);
no_padding!(JointCommand, Stamp, [[f64; JOINTS]; 3], u8, [u8; 7]);
no_padding!(FaultCounters, [u64; 8]);
no_padding!(RuntimeStatus, Stamp, [u8; 5], [u8; 3], [u64; 4], FaultCounters, [u64; 3]);
no_padding!(TaskRequest, Stamp, u16, [u8; 6], [u8; INSTRUCTION_CAPACITY]);

// SAFETY: checked free of padding above; integers and arrays of them.
unsafe impl Plain for JointState {
    const NAME: &'static str = "JointState";
}
// SAFETY: checked free of padding above; integers, floats and arrays of them.
unsafe impl Plain for JointCommand {
    const NAME: &'static str = "JointCommand";
}
// SAFETY: checked free of padding above; integers and arrays of them.
unsafe impl Plain for TaskRequest {
    const NAME: &'static str = "TaskRequest";
}
// SAFETY: checked free of padding above; integers and arrays of them.
unsafe impl Plain for ObjectTable {
    const NAME: &'static str = "ObjectTable";
}
// SAFETY: checked free of padding above; integers, floats and arrays of them.
unsafe impl Plain for Explanation {
    const NAME: &'static str = "Explanation";
}
// SAFETY: checked free of padding above; integers and arrays of them.
unsafe impl Plain for RuntimeStatus {
    const NAME: &'static str = "RuntimeStatus";
}

// SAFETY: `NO_PADDING` (evaluated for each `W`, `H` used, by every method) checks
// there is none; integers, floats and arrays of them.
unsafe impl<const W: usize, const H: usize> Plain for CameraFrame<W, H> {
    const NAME: &'static str = "CameraFrame";
    /// Stamp, intrinsics and table (104 bytes, a multiple of 8), then 8 bytes a pixel:
    /// nothing between or after the fields for any `W`, `H`.
    const NO_PADDING: () =
        assert!(size_of::<Self>() == CameraFrame::<W, H>::PIXELS_AT + W * H * (4 + 3 + 1), "padding in CameraFrame");
}

impl<const W: usize, const H: usize> CameraFrame<W, H> {
    /// Where the table's bytes start (after the stamp and intrinsics).
    pub const TABLE_AT: usize = size_of::<Stamp>() + size_of::<Intrinsics>();
    /// Where the pixels' bytes start (depth, then rgb, then instance ids).
    pub const PIXELS_AT: usize = Self::TABLE_AT + size_of::<ObjectTable>();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_comes_back_from_its_bytes_and_wrong_lengths_are_named() {
        let mut s = JointState { stamp: Stamp::new(7, 11), ..JointState::default() };
        s.position[3] = -0.25;
        let mut back = JointState::default();
        back.copy_from_bytes(s.as_bytes()).unwrap();
        assert_eq!(back, s);
        let e = back.copy_from_bytes(&s.as_bytes()[1..]).unwrap_err();
        assert_eq!((e.message, e.found), ("JointState", size_of::<JointState>() - 1));
    }
}
