//! What the cycles record into: one ring per half (so each ring has one producer) and
//! the order counter both share, so the records of the two halves interleave as they
//! happened. A recorder ([`crate::Recorder`], feature `record`) drains it; the driver
//! knows only this, so a robot binary built without recording has no recorder at all.

use std::sync::atomic::AtomicU64;

use crate::record::record_ring::RecordRing;

/// The two rings and the shared order counter.
pub struct RecordTap {
    frames: RecordRing,
    cycles: RecordRing,
    order: AtomicU64,
}

impl RecordTap {
    /// A tap over `frames` (the perception half's ring) and `cycles` (the control
    /// half's).
    pub fn new(frames: RecordRing, cycles: RecordRing) -> RecordTap {
        RecordTap { frames, cycles, order: AtomicU64::new(0) }
    }

    /// The perception half's ring.
    pub fn frames_ring(&self) -> &RecordRing {
        &self.frames
    }

    /// The control half's ring.
    pub fn cycles_ring(&self) -> &RecordRing {
        &self.cycles
    }

    /// The counter that orders both halves' records.
    pub fn order(&self) -> &AtomicU64 {
        &self.order
    }

    /// Records the rings had no room for.
    pub fn dropped(&self) -> u64 {
        self.frames.dropped() + self.cycles.dropped()
    }
}
