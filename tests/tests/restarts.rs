//! Restarts leak nothing: the simulator process and the runtime restarted over and over
//! in one process (as the fault campaign and the soak do) leave the live heap where it
//! was. The soak's pool grows a little in its restart minutes; this test separates a
//! leak (live bytes that stay) from the pool's size classes being refilled
//! (fragmentation, bytes carved but free).

use std::path::Path;
use std::time::Duration;

use hil_sim::{Hil, RuntimeThread, load_model, lockstep_config, trial_setup};
use shared::dataset::RobotTask;

/// The system allocator, counting the bytes live (the testkit's probe).
#[global_allocator]
static ALLOCATOR: tests::CountingAllocator = tests::CountingAllocator::new();

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

#[test]
fn restarting_the_simulator_and_the_runtime_leaves_the_live_heap_flat() {
    let config = lockstep_config(&format!("xnr-test-{}-restarts", std::process::id()));
    let model = || load_model(Path::new(MODEL)).unwrap();
    let s = trial_setup(&config.arm().unwrap(), RobotTask::On, 5000, 0).unwrap();
    let mut runtime = RuntimeThread::start(&config, model()).unwrap();
    let mut hil = Hil::new(&config, s.scene.clone(), s.q0).unwrap();
    hil.run(300).unwrap();
    let mut live = Vec::new();
    for _ in 0..8 {
        hil.restart_process().unwrap();
        hil.reconnect(50, Duration::from_millis(100)).unwrap();
        hil.run(100).unwrap();
        runtime.request_stop();
        while hil.step().is_ok() {}
        runtime.join().unwrap();
        runtime = RuntimeThread::start(&config, model()).unwrap();
        hil.reconnect(50, Duration::from_millis(100)).unwrap();
        hil.run(100).unwrap();
        live.push(ALLOCATOR.live_bytes());
    }
    // The first cycle settles what lives once per process (iceoryx2's and the
    // logger's); after it, one node, its ports and a model buffer each time would be
    // tens of KiB. 4 KiB over 7 cycles allows a registry vector's capacity doubling
    // (measured: 1.5 KiB over 7 cycles, in steps of 256, 512 and 1024 bytes).
    let growth = live[live.len() - 1] - live[0];
    eprintln!("live heap after each restart cycle: {live:?} (growth {growth} B)");
    assert!(growth <= 4096, "the live heap grew {growth} B over 7 restart cycles: {live:?}");
}
