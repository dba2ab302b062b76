//! The queue from a cycle to the recording's writer thread: a single-producer,
//! single-consumer ring of fixed-size byte slots, allocated at start-up. A push copies
//! a record into the next free slot or, when the ring is full, drops it and counts: the
//! cycle never waits and never allocates for the recording.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use shared::recording::RecordHeader;

/// One producer (a half's cycle), one consumer (the writer thread).
pub struct RecordRing {
    slot: usize,
    slots: usize,
    bytes: Box<[UnsafeCell<u8>]>,
    /// Per slot: the channel (high 32 bits) and the record's length.
    meta: Box<[AtomicU64]>,
    head: AtomicUsize,
    tail: AtomicUsize,
    dropped: AtomicU64,
}

// SAFETY: a slot's bytes are written only by the producer while the slot is free (not
// yet published through `head`) and read only by the consumer after it was published
// (`head` Release / Acquire) and before it is freed (`tail`); the cursors and `meta`
// are atomics.
unsafe impl Sync for RecordRing {}

impl RecordRing {
    /// `slots` slots of `payload` bytes (after a [`RecordHeader`]) each.
    pub fn new(slots: usize, payload: usize) -> RecordRing {
        let slot = RecordHeader::LEN + payload;
        RecordRing {
            slot,
            slots,
            bytes: (0..slots * slot).map(|_| UnsafeCell::new(0)).collect(),
            meta: (0..slots).map(|_| AtomicU64::new(0)).collect(),
            head: AtomicUsize::new(0),
            tail: AtomicUsize::new(0),
            dropped: AtomicU64::new(0),
        }
    }

    /// Copies a record (producer only); a full ring, or a record larger than a slot,
    /// drops it and counts. Returns whether it was queued.
    pub fn push(&self, channel: u8, header: &RecordHeader, payload: &[u8]) -> bool {
        let len = RecordHeader::LEN + payload.len();
        let head = self.head.load(Ordering::Relaxed);
        if len > self.slot || head.wrapping_sub(self.tail.load(Ordering::Acquire)) >= self.slots {
            self.dropped.fetch_add(1, Ordering::Relaxed);
            return false;
        }
        let i = head % self.slots;
        let h = header.to_bytes();
        // SAFETY: slot `i` is free (fewer than `slots` records are queued), so the
        // consumer does not read it until `head` is published below; `len <= slot`, so
        // both copies stay inside it; `raw_get` keeps the whole slice's provenance.
        unsafe {
            let base = UnsafeCell::raw_get(self.bytes.as_ptr()).add(i * self.slot);
            std::ptr::copy_nonoverlapping(h.as_ptr(), base, h.len());
            std::ptr::copy_nonoverlapping(payload.as_ptr(), base.add(h.len()), payload.len());
        }
        self.meta[i].store(u64::from(channel) << 32 | len as u64, Ordering::Relaxed);
        // Publishes the slot's bytes with the cursor.
        self.head.store(head.wrapping_add(1), Ordering::Release);
        true
    }

    /// Hands the oldest record to `f` and frees its slot (consumer only); false when
    /// the ring is empty.
    pub fn pop(&self, f: impl FnOnce(u8, &[u8])) -> bool {
        let tail = self.tail.load(Ordering::Relaxed);
        if tail == self.head.load(Ordering::Acquire) {
            return false;
        }
        let i = tail % self.slots;
        let meta = self.meta[i].load(Ordering::Relaxed);
        let len = (meta & 0xffff_ffff) as usize;
        // SAFETY: the slot was published by the producer (`head` Acquire above) and is
        // not written again until `tail` moves past it below; `len <= slot`.
        let record = unsafe {
            std::slice::from_raw_parts(UnsafeCell::raw_get(self.bytes.as_ptr()).add(i * self.slot).cast_const(), len)
        };
        f((meta >> 32) as u8, record);
        self.tail.store(tail.wrapping_add(1), Ordering::Release);
        true
    }

    /// Records dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_come_out_in_order_and_a_full_ring_drops_and_counts() {
        let ring = RecordRing::new(2, 4);
        let h = |order| RecordHeader { order, now_ns: order * 10, arrival: 0 };
        assert!(ring.push(1, &h(0), &[1, 2]));
        assert!(ring.push(2, &h(1), &[3, 4, 5, 6]));
        assert!(!ring.push(3, &h(2), &[7]), "full");
        assert!(!RecordRing::new(2, 4).push(0, &h(0), &[0; 5]), "larger than a slot");
        assert_eq!(ring.dropped(), 1);
        let mut out = Vec::new();
        let mut take = |c: u8, r: &[u8]| out.push((c, RecordHeader::split(r).map(|(h, p)| (h.order, p.to_vec()))));
        while ring.pop(&mut take) {}
        assert_eq!(out, [(1, Some((0, vec![1, 2]))), (2, Some((1, vec![3, 4, 5, 6])))]);
        assert!(ring.push(3, &h(2), &[7]), "freed");
    }
}
