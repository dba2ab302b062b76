//! The two schedules that run the halves (lockstep, real time) and what they share:
//! deadlines and the clock, the lock-free hand-off and event ring, timings, real-time
//! setup, the allocator pool, injected faults.

pub(crate) mod clock;
pub mod driver;
pub(crate) mod events;
pub(crate) mod handoff;
pub(crate) mod injection;
pub(crate) mod pool;
pub(crate) mod realtime_setup;
pub(crate) mod ticker;
pub(crate) mod timings;
