//! A system-allocator call in steady state is a fault the status reports (its own test
//! binary: the pool probe is process-wide).

use std::sync::atomic::{AtomicU64, Ordering};

use runtime::Origin;
use runtime::{ControlConfig, ControlHalf, Controller, Handoff, PoolHealth, driver::STEADY_AFTER};
use shared::messages::{FaultCode, JOINTS, JointState, Stamp};

struct Probe(AtomicU64);

impl PoolHealth for Probe {
    fn system_calls(&self) -> u64 {
        self.0.load(Ordering::Relaxed)
    }
    fn carved(&self) -> usize {
        4096
    }
}

static PROBE: Probe = Probe(AtomicU64::new(0));

#[test]
fn a_system_allocator_call_in_steady_state_is_reported() {
    runtime::report_pool(&PROBE);
    let arm = kinematics::pr2::right_arm(0.1).unwrap();
    let config = ControlConfig::for_arm(&arm);
    let q = [-0.3, 0.2, -0.5, -1.2, 0.3, -0.8, 0.1];
    let mut half = ControlHalf::new(Controller::new(arm, config, q), 1_000_000, 100_000_000, 20_000_000, 10);
    let handoff = Handoff::default();
    let cycle = |half: &mut ControlHalf, k: u64| {
        let s = JointState {
            stamp: Stamp::new(k, k * 1_000_000),
            position: q,
            velocity: [0.0; JOINTS],
            effort: [0.0; JOINTS],
        };
        let origin = if k == 1 { Origin::New } else { Origin::Owner };
        half.on_joint_state(&handoff, &s, origin, k * 1_000_000, true).unwrap();
        // The pool's reading, as the cycle's link takes it on the robot.
        half.set_pool_health(runtime::pool_reading());
        half.step(&handoff, k * 1_000_000);
    };
    // Start-up may call the system allocator: not a fault.
    PROBE.0.store(3, Ordering::Relaxed);
    for k in 1..=STEADY_AFTER {
        cycle(&mut half, k);
    }
    PROBE.0.store(0, Ordering::Relaxed);
    for k in STEADY_AFTER + 1..STEADY_AFTER + 100 {
        cycle(&mut half, k);
    }
    let st = half.status(&handoff, STEADY_AFTER * 1_000_000);
    assert_eq!(st.last_fault(), Some(FaultCode::None));
    assert_eq!((st.pool_system_calls, st.pool_carved), (0, 4096));
    PROBE.0.store(1, Ordering::Relaxed);
    cycle(&mut half, STEADY_AFTER + 100);
    let st = half.status(&handoff, (STEADY_AFTER + 100) * 1_000_000);
    assert_eq!(st.last_fault(), Some(FaultCode::Allocation));
    assert_eq!(st.pool_system_calls, 1);
}
