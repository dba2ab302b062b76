//! Zero system allocations in steady state, over IPC and with the dependencies: the
//! runtime's lockstep cycles and the simulator in one process, with the pool allocator
//! armed after start-up; 10,000 periods with a frame on each (so 10,000 control cycles,
//! each a clarabel IK solve and a Ruckig update, and 10,000 perception cycles) while the
//! arm repeats a task, with iceoryx2's per-message loans on both sides, make no call to
//! the system allocator. The pool serves what the dependencies allocate.

use std::path::Path;

use hil_sim::Hil;
use hil_sim::load_model;
use hil_sim::{RuntimeThread, lockstep_config, trial_setup};
use runtime::PoolAllocator;

#[global_allocator]
static POOL: PoolAllocator<{ 16 << 20 }> = PoolAllocator::new();

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

#[test]
fn ten_thousand_periods_over_ipc_never_call_the_system_allocator() {
    let mut config = lockstep_config(&format!("xnr-test-{}-pool", std::process::id()));
    // A frame every period: both loops run 10,000 times.
    config.rates.perception_hz = config.rates.control_hz;
    let model = load_model(Path::new(MODEL)).unwrap();
    let _runtime = RuntimeThread::start(&config, model).unwrap();
    let s = trial_setup(&config.arm().unwrap(), shared::dataset::RobotTask::In, 5202, 0).unwrap();
    let mut hil = Hil::new(&config, s.scene.clone(), s.q0).unwrap();
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.held = Some(s.target);
    hil.run(100).unwrap();
    hil.request(&s.instruction).unwrap();
    hil.run(100).unwrap();
    POOL.arm();
    runtime::report_pool(&POOL);
    // Start-up ends once the armed cycles have freed what warm-up left behind.
    hil.run(100).unwrap();
    let warm = POOL.system_calls();
    POOL.reset_counters();
    let (frames, explanations) = (hil.frames_sent, hil.explanations);
    hil.run(10_000).unwrap();
    let (system, pooled) = (POOL.system_calls(), POOL.pool_allocations());
    assert_eq!(hil.frames_sent - frames, 10_000);
    assert_eq!(hil.explanations - explanations, 10_000, "every frame explained");
    let st = hil.status.unwrap();
    assert!(st.control_cycles >= 10_300 && st.perception_cycles >= 10_300, "{st:?}");
    assert!(pooled >= 10_000, "the dependencies allocate on the cycle; the pool served {pooled}");
    assert_eq!(system, 0, "system allocator calls in 10,000 periods (warm-up made {warm})");
    // The status carries the pool's health: no system call since the reset, blocks carved,
    // and no allocation fault.
    assert_eq!(st.pool_system_calls, 0, "{st:?}");
    assert!(st.pool_carved > 0 && st.pool_carved == POOL.carved() as u64, "{st:?}");
    assert_ne!(st.last_fault(), Some(shared::messages::FaultCode::Allocation));
}
