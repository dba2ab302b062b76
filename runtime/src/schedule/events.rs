//! Events from the control cycle to the log without allocating or blocking: a
//! single-producer, single-consumer ring of fixed words in atomics. The cycle pushes
//! (when the ring is full the event is dropped and counted, never waited for); a thread
//! that may allocate drains the ring into `tracing` events.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use shared::messages::FaultCode;

/// Events the ring holds before it drops.
pub const EVENTS: usize = 64;

/// What the control cycle reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RtEvent {
    /// The envelope latched `cause` and brakes (at `at_ns`, the cycle's time).
    Latched {
        /// The cause.
        cause: FaultCode,
        /// The cycle's time (ns).
        at_ns: u64,
        /// Whether the arm was commanded to move (a brake to run), or already at rest.
        moving: bool,
    },
    /// The latch cleared: the arm may move again.
    Cleared {
        /// The cycle's time (ns).
        at_ns: u64,
    },
}

impl RtEvent {
    fn pack(self) -> (u64, u64) {
        match self {
            RtEvent::Latched { cause, at_ns, moving } => {
                (u64::from(moving) << 16 | 1 << 8 | u64::from(cause.code()), at_ns)
            }
            RtEvent::Cleared { at_ns } => (2 << 8, at_ns),
        }
    }

    fn unpack(word: u64, at_ns: u64) -> Option<RtEvent> {
        let moving = word >> 16 & 1 == 1;
        match word >> 8 & 0xff {
            1 => Some(RtEvent::Latched { cause: FaultCode::from_code((word & 0xff) as u8)?, at_ns, moving }),
            2 => Some(RtEvent::Cleared { at_ns }),
            _ => None,
        }
    }

    /// Writes the event to the log: a brake while the arm moves is a warning; a latch
    /// on an arm already at rest (a restarted arm stream re-synchronising, a camera
    /// timeout while holding) and its clearing are routine, at debug.
    pub fn log(self) {
        match self {
            RtEvent::Latched { cause, at_ns, moving: true } => {
                tracing::warn!(cause = cause.word(), at_ns, "brake: latched while moving, bringing the arm to rest")
            }
            RtEvent::Latched { cause, at_ns, moving: false } => {
                tracing::debug!(cause = cause.word(), at_ns, "latched at rest: holding")
            }
            RtEvent::Cleared { at_ns } => tracing::debug!(at_ns, "latch cleared, the arm may move"),
        }
    }
}

/// The ring: one producer (the control cycle), one consumer (a logging thread).
#[derive(Debug)]
pub struct EventRing {
    kind: [AtomicU64; EVENTS],
    at: [AtomicU64; EVENTS],
    /// Events pushed (the producer's cursor).
    head: AtomicUsize,
    /// Events taken (the consumer's cursor).
    tail: AtomicUsize,
    dropped: AtomicU64,
}

impl Default for EventRing {
    fn default() -> EventRing {
        EventRing {
            kind: [const { AtomicU64::new(0) }; EVENTS],
            at: [const { AtomicU64::new(0) }; EVENTS],
            head: AtomicUsize::new(0),
            tail: AtomicUsize::new(0),
            dropped: AtomicU64::new(0),
        }
    }
}

impl EventRing {
    /// Pushes `e` (producer only); a full ring drops it and counts.
    pub fn push(&self, e: RtEvent) {
        let head = self.head.load(Ordering::Relaxed);
        if head.wrapping_sub(self.tail.load(Ordering::Acquire)) >= EVENTS {
            self.dropped.fetch_add(1, Ordering::Relaxed);
            return;
        }
        let (kind, at) = e.pack();
        self.kind[head % EVENTS].store(kind, Ordering::Relaxed);
        self.at[head % EVENTS].store(at, Ordering::Relaxed);
        // Publishes the slot's words with the cursor.
        self.head.store(head.wrapping_add(1), Ordering::Release);
    }

    /// Whether an event waits (a relaxed load: cheap enough for every cycle).
    pub fn pending(&self) -> bool {
        self.head.load(Ordering::Relaxed) != self.tail.load(Ordering::Relaxed)
    }

    /// Takes the oldest event (consumer only).
    pub fn pop(&self) -> Option<RtEvent> {
        let tail = self.tail.load(Ordering::Relaxed);
        if tail == self.head.load(Ordering::Acquire) {
            return None;
        }
        let e = RtEvent::unpack(
            self.kind[tail % EVENTS].load(Ordering::Relaxed),
            self.at[tail % EVENTS].load(Ordering::Relaxed),
        );
        // Hands the slot back only after reading it.
        self.tail.store(tail.wrapping_add(1), Ordering::Release);
        e
    }

    /// Events dropped because the ring was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Writes every waiting event to the log (consumer only), and a warning for any
    /// dropped since the last call.
    pub fn log_all(&self, dropped_before: &mut u64) {
        while let Some(e) = self.pop() {
            e.log();
        }
        let dropped = self.dropped();
        if dropped > *dropped_before {
            tracing::warn!(dropped = dropped - *dropped_before, "events dropped: the log fell behind the cycle");
            *dropped_before = dropped;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_come_out_in_order_and_a_full_ring_drops_and_counts() {
        let r = EventRing::default();
        assert!(!r.pending() && r.pop().is_none());
        r.push(RtEvent::Latched { cause: FaultCode::FrameTimeout, at_ns: 5, moving: true });
        r.push(RtEvent::Cleared { at_ns: 9 });
        r.push(RtEvent::Latched { cause: FaultCode::BadJointState, at_ns: 11, moving: false });
        assert!(r.pending());
        assert_eq!(r.pop(), Some(RtEvent::Latched { cause: FaultCode::FrameTimeout, at_ns: 5, moving: true }));
        assert_eq!(r.pop(), Some(RtEvent::Cleared { at_ns: 9 }));
        assert_eq!(r.pop(), Some(RtEvent::Latched { cause: FaultCode::BadJointState, at_ns: 11, moving: false }));
        assert_eq!(r.pop(), None);
        for k in 0..EVENTS as u64 + 3 {
            r.push(RtEvent::Cleared { at_ns: k });
        }
        assert_eq!(r.dropped(), 3);
        let got: Vec<_> = std::iter::from_fn(|| r.pop()).collect();
        assert_eq!(got.len(), EVENTS);
        assert_eq!(got[0], RtEvent::Cleared { at_ns: 0 });
        assert_eq!(got[EVENTS - 1], RtEvent::Cleared { at_ns: EVENTS as u64 - 1 });
    }

    #[test]
    fn one_producer_and_one_consumer_on_two_threads_lose_nothing_they_did_not_count() {
        let r = EventRing::default();
        let n = 100_000u64;
        let mut got = Vec::new();
        std::thread::scope(|s| {
            s.spawn(|| {
                for k in 0..n {
                    r.push(RtEvent::Cleared { at_ns: k });
                }
            });
            let mut last = None;
            while got.len() as u64 + r.dropped() < n {
                if let Some(RtEvent::Cleared { at_ns }) = r.pop() {
                    assert!(last.is_none_or(|l| at_ns > l), "out of order: {at_ns} after {last:?}");
                    last = Some(at_ns);
                    got.push(at_ns);
                }
            }
        });
        assert_eq!(got.len() as u64 + r.dropped(), n);
    }
}
