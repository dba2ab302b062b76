//! CI's version of the soak (`hil-sim soak --minutes 60`): two simulated minutes of the
//! closed loop in lockstep, a task every 10 s, one fault of the campaign in the second
//! minute, with this test process's allocator armed as the robot binary's is. Every
//! command's stamp is exact, no limit is broken, and after the first minute the system
//! allocator is not called and the pool does not grow.

use std::path::Path;

use runtime::PoolAllocator;

#[global_allocator]
static POOL: PoolAllocator<{ 256 << 20 }> = PoolAllocator::new();

#[test]
fn two_simulated_minutes_keep_exact_stamps_the_limits_and_a_flat_pool() {
    let out = tests::TempDir::new("soak");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/models/robot-full.xnr");
    let prefix = format!("xnr-test-{}-soak", std::process::id());
    POOL.arm();
    let r = hil_sim::run_soak(2.0, 7000, &model, out.path(), &prefix, Some(&POOL)).unwrap();
    assert_eq!(r.periods, 120_002, "{r:?}");
    assert_eq!(r.stamp_errors, 0, "{r:?}");
    assert_eq!(r.violations, 0, "{r:?}");
    assert_eq!(r.tasks, 12, "{r:?}");
    assert_eq!(r.minutes.len(), 2, "{r:?}");
    assert_eq!(r.minutes[1].fault.as_deref(), Some("frame-drop/single"));
    assert_eq!(r.steady_system_calls, Some(0), "{r:?}");
    assert!(out.path().join("soak.json").exists());
}
