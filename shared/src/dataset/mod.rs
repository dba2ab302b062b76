//! The dataset contract: what the world writes and the trainer reads (the artifact's
//! counterpart in the other direction).
//!
//! A dataset or demo set is a directory. `frames.bin` is a 64-byte header followed by
//! fixed-size records, so a reader can map or read it once and index any frame without
//! decoding the others (format version 1):
//!
//! ```text
//! header: magic b"XNRFRAME" | version u16 | side u16 | max objects u8 | pairs u8 |
//!         groups u8 | kind u8 | frames u32 | record length u32 | seed u64 |
//!         reserved (26 bytes, zero) | CRC-32 of bytes 0..60 (u32)
//! record: rgb (side*side*3 u8) | depth (side*side f32, m) | instance (side*side u8) |
//!         objects u8 | moving bitmask u8 | flags u8 | reserved u8 |
//!         4 objects x 40 bytes | 12 pairs x 9 bytes + 4 reserved | pose 6 x f32 |
//!         12 descriptions x 160 bytes (UTF-8, zero padded) | CRC-32 of the record (u32)
//! object: id, shape, colour, size, material (u8 codes), 3 reserved, centre 3 x f32,
//!         radius f32, yaw f32, facing 3 x f32
//! pair:   target id u8, referent id u8, one relation code per concept group (7 x u8,
//!         0xFF = unknown)
//! ```
//!
//! All numbers little-endian. Per-object masks are the instance image compared with the
//! object's id (exact, and a quarter of the size of four mask planes). A demo set adds
//! `demos.json`, its index ([`DemoIndex`]).
//!
//! - [`Header`], [`Record`], [`FramesView`] (no_std): borrowing, validating views.
//! - [`Frame`], [`Image`], [`Frames`], [`write_frames`] (std): owned frames and files.
//! - [`DemoIndex`], [`DemoInfo`], [`PlanStep`], [`SetKind`], [`Split`], [`Behaviour`],
//!   [`RobotTask`] (std): a demo set's typed index; [`DemoSet`] reads one.

mod record;
pub use record::{FramesView, Header, HeaderError, ObjectRecord, Record, RecordError};

#[cfg(feature = "std")]
mod demo_index;
#[cfg(feature = "std")]
mod file;
#[cfg(feature = "std")]
mod frame;
#[cfg(feature = "std")]
pub use demo_index::{
    Behaviour, DemoIndex, DemoInfo, DemoSet, DemoSetError, MIN_HOLD, PlanStep, RobotTask, SetKind, Split, UnknownWord,
    VISIBLE_ENOUGH,
};
#[cfg(feature = "std")]
pub use file::{Frames, FramesError, write_frames};
#[cfg(feature = "std")]
pub use frame::{EncodeError, Frame, Image};

use crate::concept::ConceptGroup;
use crate::messages::INSTRUCTION_CAPACITY;

/// The first bytes of `frames.bin`.
pub const MAGIC: [u8; 8] = *b"XNRFRAME";
/// The format version written and read.
pub const VERSION: u16 = 1;
/// Header length.
pub const HEADER_LEN: usize = 64;
/// Most objects a frame records.
pub const MAX_FRAME_OBJECTS: usize = 4;
/// Ordered pairs a frame records.
pub const PAIRS: usize = MAX_FRAME_OBJECTS * (MAX_FRAME_OBJECTS - 1);
/// Bytes of one object in a record.
pub(crate) const OBJECT_LEN: usize = 40;
/// Bytes of one pair in a record.
pub(crate) const PAIR_LEN: usize = 2 + ConceptGroup::COUNT;
/// Bytes of one pair's description.
pub const DESCRIPTION_LEN: usize = INSTRUCTION_CAPACITY;

/// What a frames file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Independent scenes (a dataset).
    Dataset = 1,
    /// Frames of demonstrations (see the set's `demos.json`).
    Demos = 2,
}

/// Bytes of one record at a side.
pub const fn record_len(side: usize) -> usize {
    let n = side * side;
    n * 3 + n * 4 + n + 4 + MAX_FRAME_OBJECTS * OBJECT_LEN + PAIRS * PAIR_LEN + 4 + 24 + PAIRS * DESCRIPTION_LEN + 4
}

/// Where each part of a record starts, at a side (the one place the layout is spelled).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Layout {
    pub(crate) n: usize,
    pub(crate) depth: usize,
    pub(crate) instance: usize,
    pub(crate) counts: usize,
    pub(crate) objects: usize,
    pub(crate) pairs: usize,
    pub(crate) pose: usize,
    pub(crate) descriptions: usize,
    pub(crate) crc: usize,
}

impl Layout {
    pub(crate) const fn at(side: usize) -> Layout {
        let n = side * side;
        let counts = 8 * n;
        let objects = counts + 4;
        let pairs = objects + MAX_FRAME_OBJECTS * OBJECT_LEN;
        let pose = pairs + PAIRS * PAIR_LEN + 4;
        let descriptions = pose + 24;
        let crc = descriptions + PAIRS * DESCRIPTION_LEN;
        Layout { n, depth: 3 * n, instance: 7 * n, counts, objects, pairs, pose, descriptions, crc }
    }
}

pub(crate) fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

pub(crate) fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}
