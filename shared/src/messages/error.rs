//! Why a received message was refused.

use core::fmt;

use crate::instruction::ParseErrorKind;

/// A message field that the receiver must not act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MessageError {
    /// A NaN or infinite value.
    NonFinite {
        /// Which field.
        field: &'static str,
        /// Index of the first bad element (0 for a scalar).
        index: usize,
    },
    /// A value outside its range (an unknown code, a negative depth, a zero focal length).
    OutOfRange {
        /// Which field.
        field: &'static str,
        /// Index of the element.
        index: usize,
    },
    /// A count larger than its array.
    CountExceeded {
        /// Which field.
        field: &'static str,
        /// The count.
        count: usize,
        /// The capacity.
        capacity: usize,
    },
    /// The sequence number or time stamp did not increase.
    NonIncreasing {
        /// "sequence" or "timestamp_ns".
        field: &'static str,
        /// The value of the last accepted message.
        previous: u64,
        /// The value of this one.
        found: u64,
    },
    /// A pixel of the instance image names an object that is not in the frame's table.
    UnknownObjectId {
        /// The id.
        id: u8,
        /// Index of the first such pixel (row-major).
        pixel: usize,
    },
    /// An object of the table has no pixel in the instance image.
    EmptyMask {
        /// The id.
        id: u8,
    },
    /// Two objects of the table share an id.
    DuplicateObjectId {
        /// The id.
        id: u8,
    },
    /// An explanation pair names the same object twice, or a plan step changes group.
    Inconsistent {
        /// Which field.
        field: &'static str,
        /// Index of the element.
        index: usize,
    },
    /// The task request's text is not UTF-8.
    NotUtf8 {
        /// Byte offset of the first bad byte.
        offset: usize,
    },
    /// The task request's text does not parse as an instruction.
    BadInstruction {
        /// What the parser found wrong.
        kind: ParseErrorKind,
        /// Byte offset of the offending word.
        offset: usize,
    },
}

impl fmt::Display for MessageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MessageError::*;
        match self {
            NonFinite { field, index } => write!(f, "{field}[{index}] is NaN or infinite"),
            OutOfRange { field, index } => write!(f, "{field}[{index}] is out of range"),
            CountExceeded { field, count, capacity } => write!(f, "{field} = {count} exceeds capacity {capacity}"),
            NonIncreasing { field, previous, found } => {
                write!(f, "{field} {found} does not come after {previous} (stale or replayed message)")
            }
            UnknownObjectId { id, pixel } => {
                write!(f, "pixel {pixel} has object id {id}, which the frame does not list")
            }
            EmptyMask { id } => write!(f, "object {id} has an empty mask"),
            DuplicateObjectId { id } => write!(f, "object id {id} is listed twice"),
            Inconsistent { field, index } => write!(f, "{field}[{index}] is inconsistent"),
            NotUtf8 { offset } => write!(f, "instruction is not UTF-8 at byte {offset}"),
            BadInstruction { kind, offset } => write!(f, "instruction does not parse at byte {offset}: {kind:?}"),
        }
    }
}

impl core::error::Error for MessageError {}
