//! Absolute deadlines for a periodic cycle (`CLOCK_MONOTONIC`): the runtime's control
//! thread and the simulator's arm and camera loops all wake on one of these, so a
//! cycle does not drift by its own run time and an overrun skips the deadlines it
//! missed instead of running them back to back.

use crate::schedule::clock::{monotonic_ns, sleep_until};

/// A period and the next deadline.
#[derive(Clone, Copy, Debug)]
pub struct Ticker {
    period_ns: u64,
    next_ns: u64,
}

/// One wake-up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// When the cycle started.
    pub start_ns: u64,
    /// How late it started after its deadline.
    pub late_ns: u64,
}

impl Ticker {
    /// A ticker of `period_ns` whose first deadline is `first_ns`.
    pub fn new(period_ns: u64, first_ns: u64) -> Ticker {
        Ticker { period_ns: period_ns.max(1), next_ns: first_ns }
    }

    /// The period.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Sleeps until the next deadline.
    pub fn wait(&mut self) -> Tick {
        sleep_until(self.next_ns);
        let start_ns = monotonic_ns();
        Tick { start_ns, late_ns: start_ns.saturating_sub(self.next_ns) }
    }

    /// Ends the cycle that began at the last [`Ticker::wait`], at `end_ns`; returns the
    /// deadlines it missed (0 when it ended in time). Missed deadlines are skipped.
    pub fn end(&mut self, end_ns: u64) -> u64 {
        self.next_ns += self.period_ns;
        if end_ns <= self.next_ns {
            return 0;
        }
        let over = end_ns - self.next_ns;
        self.next_ns = end_ns + self.period_ns - over % self.period_ns;
        over / self.period_ns + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_overrun_skips_the_deadlines_it_missed() {
        let mut t = Ticker::new(1000, 10_000);
        assert_eq!(t.end(10_500), 0);
        assert_eq!(t.next_ns, 11_000);
        // Ran to 13,400: the deadlines 12,000 and 13,000 are gone, the next is 14,000.
        assert_eq!(t.end(13_400), 2);
        assert_eq!(t.next_ns, 14_000);
        assert_eq!(t.end(15_000), 0);
        assert_eq!(t.next_ns, 15_000);
    }

    #[test]
    fn it_wakes_at_its_deadline() {
        let t0 = monotonic_ns();
        let mut t = Ticker::new(1_000_000, t0 + 1_000_000);
        let tick = t.wait();
        assert!(tick.start_ns >= t0 + 1_000_000);
    }
}
