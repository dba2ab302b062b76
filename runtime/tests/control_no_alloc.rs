//! What the control cycle allocates, counted after warm-up by a counting global
//! allocator. A brake, with its latch reported to the log's event ring, allocates
//! nothing. A tracking cycle allocates exactly one block and frees it again: clarabel
//! 0.11's `solve` resets its profiling timers, which drops and re-creates one nested
//! timer map per solve, and clarabel has no switch for them. The robot binary's
//! lock-free pool serves that block without a system call (`pool_ipc`), so the cycle
//! neither locks nor grows; an allocation-free IK solve needs a clarabel without
//! timers or another QP solver.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use runtime::Origin;
use runtime::{ControlConfig, ControlHalf, Controller, Handoff};
use shared::messages::{JOINTS, JointState, Stamp};

#[global_allocator]
static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();

const Q0: [f64; JOINTS] = [-0.3, 0.2, -0.5, -1.2, 0.3, -0.8, 0.1];
const DT_NS: u64 = 1_000_000;

#[test]
fn a_brake_allocates_nothing_and_tracking_only_clarabels_timer_map() {
    let arm = kinematics::pr2::right_arm(0.1).unwrap();
    let config = ControlConfig::for_arm(&arm);
    let mut half = ControlHalf::new(Controller::new(arm, config, Q0), DT_NS, 100_000_000, 20_000_000, 10);
    let handoff = Handoff::default();
    let (mut now, mut seq, mut q, mut v) = (1, 0, Q0, [0.0; JOINTS]);
    // One period: the owner's joint state (the arm exactly where it was commanded), a
    // fresh frame, one counted cycle; returns the commanded velocity.
    let mut step = |half: &mut ControlHalf, origin| {
        now += DT_NS;
        seq += 1;
        handoff.accept_frame(now);
        let s = JointState { stamp: Stamp::new(seq, now), position: q, velocity: v, effort: [0.0; JOINTS] };
        half.on_joint_state(&handoff, &s, origin, now, true).unwrap();
        if let Some(c) = half.step(&handoff, now) {
            (q, v) = (c.position, c.velocity);
        }
        v
    };
    step(&mut half, Origin::New);
    handoff.set_goal(Isometry3::from_parts(Translation3::new(0.55, -0.45, 0.75), UnitQuaternion::identity()));
    for _ in 0..200 {
        step(&mut half, Origin::Owner);
    }
    PROBE.start();
    let mut moving = [0.0; JOINTS];
    for _ in 0..300 {
        moving = step(&mut half, Origin::Owner);
    }
    let tracking = PROBE.stop();
    assert!(moving.iter().any(|v| v.abs() > 0.05), "the arm should be moving: {moving:?}");
    half.controller_mut().inject_trajectory_fault();
    // The cycle the fault strikes still solves its IK step; the brake starts there.
    step(&mut half, Origin::Owner);
    assert!(half.braking());
    PROBE.start();
    for _ in 0..1500 {
        step(&mut half, Origin::Owner);
    }
    let braking = PROBE.stop();
    assert!(handoff.events.pending(), "the latch was reported");
    // At most clarabel's one block per IK solve, every one freed (an allocation-free
    // solver would pass too).
    assert!(tracking.0 <= 300 && tracking.0 == tracking.1, "tracking allocated (allocations, frees) {tracking:?}");
    assert_eq!(braking, (0, 0), "braking cycles allocated (allocations, frees)");
}
