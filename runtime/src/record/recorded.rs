//! A half's link that also records: every message taken in or sent out goes on, as
//! its bytes behind a [`RecordHeader`], into the half's [`RecordRing`], numbered in one
//! count across both halves so a replay can put them back in order.

use std::sync::atomic::{AtomicU64, Ordering};

use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, Plain, RuntimeStatus, TaskRequest};
use shared::recording::{self, ARRIVAL_NONE, RecordHeader};

use crate::bus::link::{Arrival, ControlLink, IpcError, PerceptionLink};
use crate::record::record_ring::RecordRing;

// Each raw channel's index, fixed at compile time: a push does no lookup.
const FRAMES: u8 = recording::channel(recording::FRAMES);
const JOINT_STATES: u8 = recording::channel(recording::JOINT_STATES);
const TASKS: u8 = recording::channel(recording::TASKS);
const INJECTED: u8 = recording::channel(recording::INJECTED);
const POOL: u8 = recording::channel(recording::POOL);
const COMMANDS: u8 = recording::channel(recording::COMMANDS);
const EXPLANATIONS: u8 = recording::channel(recording::EXPLANATIONS);
const STATUS: u8 = recording::channel(recording::STATUS);

/// `link`, teeing into `ring`.
pub struct Recorded<'a, L> {
    link: &'a mut L,
    ring: &'a RecordRing,
    order: &'a AtomicU64,
    /// The allocator health last recorded (`None`: none yet).
    pool: Option<Option<(u64, u64)>>,
}

impl<'a, L> Recorded<'a, L> {
    /// Wraps `link`; `order` is the count both halves number their records from.
    pub fn new(link: &'a mut L, ring: &'a RecordRing, order: &'a AtomicU64) -> Self {
        Recorded { link, ring, order, pool: None }
    }

    fn put(&self, channel: u8, now_ns: u64, arrival: u8, bytes: &[u8]) {
        let order = self.order.fetch_add(1, Ordering::Relaxed);
        self.ring.push(channel, &RecordHeader { order, now_ns, arrival }, bytes);
    }
}

impl<const SIDE: usize, L: PerceptionLink<SIDE>> PerceptionLink<SIDE> for Recorded<'_, L> {
    fn frame(&mut self, now_ns: u64, into: &mut CameraFrame<SIDE, SIDE>) -> Result<Option<Arrival>, IpcError> {
        let r = self.link.frame(now_ns, into)?;
        if let Some(a) = r {
            self.put(FRAMES, now_ns, a.code(), into.as_bytes());
        }
        Ok(r)
    }

    fn take_over_frames(&mut self) {
        self.link.take_over_frames();
    }

    fn task(&mut self, now_ns: u64) -> Result<Option<(TaskRequest, Arrival)>, IpcError> {
        let r = self.link.task(now_ns)?;
        if let Some((t, a)) = &r {
            self.put(TASKS, now_ns, a.code(), t.as_bytes());
        }
        Ok(r)
    }

    fn take_over_tasks(&mut self) {
        self.link.take_over_tasks();
    }

    fn explanation(&mut self, now_ns: u64, e: &Explanation) -> Result<(), IpcError> {
        self.put(EXPLANATIONS, now_ns, ARRIVAL_NONE, e.as_bytes());
        self.link.explanation(now_ns, e)
    }
}

impl<L: ControlLink> ControlLink for Recorded<'_, L> {
    fn joint_state(&mut self, now_ns: u64) -> Result<Option<(JointState, Arrival)>, IpcError> {
        let r = self.link.joint_state(now_ns)?;
        if let Some((s, a)) = &r {
            self.put(JOINT_STATES, now_ns, a.code(), s.as_bytes());
        }
        Ok(r)
    }

    fn take_over_joints(&mut self) {
        self.link.take_over_joints();
    }

    fn status(&mut self, now_ns: u64, s: &RuntimeStatus) -> Result<(), IpcError> {
        self.put(STATUS, now_ns, ARRIVAL_NONE, s.as_bytes());
        self.link.status(now_ns, s)
    }

    fn command(&mut self, now_ns: u64, c: &JointCommand) -> Result<(), IpcError> {
        self.put(COMMANDS, now_ns, ARRIVAL_NONE, c.as_bytes());
        self.link.command(now_ns, c)
    }

    fn injection(&mut self, now_ns: u64, live: u8) -> u8 {
        let fault = self.link.injection(now_ns, live);
        if fault != 0 {
            self.put(INJECTED, now_ns, ARRIVAL_NONE, &[fault]);
        }
        fault
    }

    fn pool_health(&mut self, now_ns: u64) -> Option<(u64, u64)> {
        let health = self.link.pool_health(now_ns);
        if self.pool != Some(health) {
            // On change only: in steady state it does not change.
            self.pool = Some(health);
            self.put(POOL, now_ns, ARRIVAL_NONE, &recording::pool_bytes(health));
        }
        health
    }

    fn ended(&self) -> bool {
        self.link.ended()
    }
}
