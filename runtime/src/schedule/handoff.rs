//! What the two halves hand each other: perception writes goals, the gripper it wants
//! and frame times; control reads them and writes back which goal it reached or
//! dropped; both count into the status. One thread shares it in lockstep, two in real
//! time. Every field is an atomic, so neither half can block the other: the goal pose
//! is a sequence lock (one writer, perception; one reader, control), which a preempted
//! writer cannot stall the way a mutex would stall the 1 kHz loop under SCHED_FIFO.

use crate::schedule::events::EventRing;
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering, fence};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use shared::messages::{FaultCode, Gripper, JOINTS};

/// Seven `f64` behind a sequence lock (a goal pose's 3 translation and 4 quaternion
/// components, or the arm's 7 measured joints), as bits. The sequence is odd while a
/// write is in progress.
#[derive(Debug, Default)]
struct SeqSlot {
    sequence: AtomicU64,
    bits: [AtomicU64; 7],
}

impl SeqSlot {
    /// Writes `v` (one writer only).
    fn write(&self, v: [f64; 7]) {
        let s = self.sequence.load(Ordering::Relaxed);
        self.sequence.store(s.wrapping_add(1), Ordering::Relaxed);
        fence(Ordering::Release);
        for (slot, x) in self.bits.iter().zip(v) {
            slot.store(x.to_bits(), Ordering::Relaxed);
        }
        self.sequence.store(s.wrapping_add(2), Ordering::Release);
    }

    /// The last value written, consistent (retries while a write is under way, which
    /// takes seven stores).
    fn read(&self) -> [f64; 7] {
        loop {
            let before = self.sequence.load(Ordering::Acquire);
            if before % 2 == 1 {
                std::hint::spin_loop();
                continue;
            }
            let v: [f64; 7] = std::array::from_fn(|i| f64::from_bits(self.bits[i].load(Ordering::Relaxed)));
            fence(Ordering::Acquire);
            if self.sequence.load(Ordering::Relaxed) == before {
                return v;
            }
        }
    }

    fn write_pose(&self, goal: &Isometry3<f64>) {
        let t = goal.translation.vector;
        let q = goal.rotation.quaternion().coords;
        self.write([t.x, t.y, t.z, q.x, q.y, q.z, q.w]);
    }

    fn read_pose(&self) -> Isometry3<f64> {
        let v = self.read();
        let rotation = UnitQuaternion::new_unchecked(Quaternion::new(v[6], v[3], v[4], v[5]));
        Isometry3::from_parts(Translation3::new(v[0], v[1], v[2]), rotation)
    }
}

/// What the two halves share (see the module docs).
#[derive(Debug, Default)]
pub struct Handoff {
    goal: SeqSlot,
    /// The arm's joints as last measured (control writes each accepted joint state;
    /// perception's self-filter places the body there).
    measured: SeqSlot,
    measured_count: AtomicU64,
    /// Sequence of the last goal handed over (0: none yet).
    pub(crate) goal_sequence: AtomicU64,
    /// Capture stamp of the last accepted frame, for the watchdog (0: none yet).
    pub(crate) last_frame_ns: AtomicU64,
    /// Stamp time of the last accepted frame, for frame-to-command latency.
    pub(crate) last_frame_stamp_ns: AtomicU64,
    pub(crate) frames_accepted: AtomicU64,
    pub(crate) perception_cycles: AtomicU64,
    pub(crate) perception_overruns: AtomicU64,
    pub(crate) rejected_frames: AtomicU64,
    /// Samples perception ignored (a camera publisher that does not own the service).
    pub(crate) ignored_samples: AtomicU64,
    pub(crate) rejected_tasks: AtomicU64,
    /// The most recent fault of either half.
    pub(crate) last_fault: AtomicU8,
    /// The [`Gripper`] code perception wants; control sends it with every command.
    pub(crate) gripper: AtomicU8,
    /// Sequence of the last goal the arm reached and rests at (control writes).
    pub(crate) reached_goal: AtomicU64,
    /// Sequence of the last goal a fault dropped (control writes).
    pub(crate) dropped_goal: AtomicU64,
    /// The last task's [`TaskOutcome`](shared::messages::TaskOutcome) code and attempts
    /// (perception writes).
    pub(crate) task_outcome: AtomicU8,
    pub(crate) task_attempts: AtomicU8,
    /// What the control cycle reports to the log.
    pub events: EventRing,
}

impl Handoff {
    /// Hands `goal` to control; returns its sequence.
    pub fn set_goal(&self, goal: Isometry3<f64>) -> u64 {
        self.goal.write_pose(&goal);
        self.goal_sequence.fetch_add(1, Ordering::AcqRel) + 1
    }

    /// The last goal handed over, if any.
    pub(crate) fn goal(&self) -> Option<Isometry3<f64>> {
        (self.goal_sequence.load(Ordering::Acquire) != 0).then(|| self.goal.read_pose())
    }

    /// The arm's joints were measured at `q` (control, on each accepted joint state).
    pub(crate) fn set_measured(&self, q: &[f64; JOINTS]) {
        self.measured.write(*q);
        self.measured_count.fetch_add(1, Ordering::Release);
    }

    /// The arm's joints as last measured, if ever.
    pub(crate) fn measured(&self) -> Option<[f64; JOINTS]> {
        (self.measured_count.load(Ordering::Acquire) != 0).then(|| self.measured.read())
    }

    /// The gripper perception last asked for.
    pub(crate) fn gripper(&self) -> Gripper {
        Gripper::from_code(self.gripper.load(Ordering::Acquire)).unwrap_or(Gripper::Closed)
    }

    pub(crate) fn set_gripper(&self, g: Gripper) {
        self.gripper.store(g.code(), Ordering::Release);
    }

    pub(crate) fn fault(&self, f: FaultCode) {
        self.last_fault.store(f.code(), Ordering::Relaxed);
    }

    /// Counts a perception cycle that overran the camera period.
    pub fn note_perception_overrun(&self) {
        self.perception_overruns.fetch_add(1, Ordering::Relaxed);
    }

    /// A valid frame captured at `stamp_ns` was accepted: the watchdog counts from its
    /// capture.
    pub fn accept_frame(&self, stamp_ns: u64) {
        self.last_frame_ns.store(stamp_ns.max(1), Ordering::Release);
        self.last_frame_stamp_ns.store(stamp_ns, Ordering::Release);
        self.frames_accepted.fetch_add(1, Ordering::AcqRel);
    }

    /// Frames accepted so far.
    pub fn frames_accepted(&self) -> u64 {
        self.frames_accepted.load(Ordering::Acquire)
    }

    /// Stamp time of the last accepted frame.
    pub fn last_frame_stamp_ns(&self) -> u64 {
        self.last_frame_stamp_ns.load(Ordering::Acquire)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_goal_reads_back_as_written_even_while_another_is_written() {
        let h = Handoff::default();
        assert!(h.goal().is_none());
        let a =
            Isometry3::from_parts(Translation3::new(0.5, -0.2, 0.9), UnitQuaternion::from_euler_angles(0.1, 1.5, -0.3));
        assert_eq!(h.set_goal(a), 1);
        assert_eq!(h.goal(), Some(a));
        let b = Isometry3::from_parts(Translation3::new(1.0, 2.0, 3.0), UnitQuaternion::identity());
        std::thread::scope(|s| {
            s.spawn(|| {
                for k in 0..20_000 {
                    h.set_goal(if k % 2 == 0 { a } else { b });
                }
            });
            for _ in 0..20_000 {
                let g = h.goal().unwrap();
                assert!(g == a || g == b, "a torn read: {g:?}");
            }
        });
    }
}
