//! What recording costs the cycles in allocations: nothing. Every message a half takes
//! in or sends out through a recording link is copied into a ring slot allocated at
//! start-up, and a full ring drops (and counts) instead of growing; counted by a
//! counting global allocator while the halves' traffic goes through.

use std::sync::atomic::AtomicU64;

use runtime::{Arrival, ControlLink, PerceptionLink, RecordRing, Recorded};
use runtime::{IpcError, Origin};
use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, RuntimeStatus, Stamp, TaskRequest};

#[global_allocator]
static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();

/// A bus that always has a message and takes every one.
struct Bus(u64);

impl ControlLink for Bus {
    fn joint_state(&mut self, now_ns: u64) -> Result<Option<(JointState, Arrival)>, IpcError> {
        self.0 += 1;
        let s = JointState { stamp: Stamp::new(self.0, now_ns), ..JointState::default() };
        Ok(Some((s, Arrival { origin: Origin::Owner, owner_present: true })))
    }
    fn take_over_joints(&mut self) {}
    fn status(&mut self, _: u64, _: &RuntimeStatus) -> Result<(), IpcError> {
        Ok(())
    }
    fn command(&mut self, _: u64, _: &JointCommand) -> Result<(), IpcError> {
        Ok(())
    }
}

impl PerceptionLink<64> for Bus {
    fn frame(&mut self, now_ns: u64, into: &mut CameraFrame<64, 64>) -> Result<Option<Arrival>, IpcError> {
        into.stamp = Stamp::new(now_ns, now_ns);
        Ok(Some(Arrival::OWNER))
    }
    fn take_over_frames(&mut self) {}
    fn task(&mut self, _: u64) -> Result<Option<(TaskRequest, Arrival)>, IpcError> {
        Ok(None)
    }
    fn take_over_tasks(&mut self) {}
    fn explanation(&mut self, _: u64, _: &Explanation) -> Result<(), IpcError> {
        Ok(())
    }
}

#[test]
fn recording_the_halves_traffic_allocates_nothing_and_a_full_ring_drops() {
    let cycles = RecordRing::new(4096, 256);
    let frames = RecordRing::new(8, std::mem::size_of::<CameraFrame<64, 64>>());
    let order = AtomicU64::new(0);
    let (mut bus, mut other) = (Bus(0), Bus(0));
    let mut frame = Box::new(CameraFrame::<64, 64>::zeroed());
    let (status, command, explanation) = (RuntimeStatus::default(), JointCommand::default(), Explanation::default());
    let mut control = Recorded::new(&mut bus, &cycles, &order);
    let mut perception = Recorded::new(&mut other, &frames, &order);
    PROBE.start();
    for now in 0..3000u64 {
        control.joint_state(now).unwrap();
        control.command(now, &command).unwrap();
        if now % 10 == 0 {
            control.status(now, &status).unwrap();
        }
        if now % 33 == 0 {
            PerceptionLink::<64>::frame(&mut perception, now, &mut frame).unwrap();
            PerceptionLink::<64>::explanation(&mut perception, now, &explanation).unwrap();
        }
    }
    let counts = PROBE.stop();
    assert_eq!(counts, (0, 0), "recording allocated (allocations, frees)");
    // Nobody drained the rings: what did not fit was dropped and counted.
    assert_eq!(cycles.dropped(), 3000 * 2 + 300 - 4096);
    assert_eq!(frames.dropped(), 2 * 91 - 8);
    let mut n = 0;
    while cycles.pop(|_, _| n += 1) {}
    assert_eq!(n, 4096);
}
