//! The allocator health a run's status reports is the machine's, not the messages':
//! a recording holds each reading the control cycle took (on change), and a replay
//! reads them back, so even the status's pool figures replay bit for bit. Its own test
//! binary: it registers a process-wide pool health, which would leak into other tests.

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use hil_sim::{Hil, MODEL_GROUPS, MODEL_SIDE, RuntimeThread, load_model, lockstep_config, trial_setup};
use runtime::replay::{Recording, replay};
use runtime::{FaultInjection, PoolHealth};
use runtime_core::Model;
use shared::dataset::RobotTask;
use shared::recording::{self, RAW_CHANNELS};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

/// A pool whose figures the test sets.
struct Fake(AtomicU64);

impl PoolHealth for Fake {
    fn system_calls(&self) -> u64 {
        0
    }
    fn carved(&self) -> usize {
        self.0.load(Ordering::Relaxed) as usize
    }
}

static POOL: Fake = Fake(AtomicU64::new(1024));

#[test]
fn the_pool_readings_a_status_reports_are_recorded_and_replayed() {
    runtime::report_pool(&POOL);
    let dir = tests::TempDir::new("replay-pool");
    let file = dir.join("run.mcap");
    let mut config = lockstep_config(&format!("xnr-test-{}-pool", std::process::id()));
    let m = load_model(Path::new(MODEL)).unwrap();
    let recorder = hil_sim::recorder(&mut config, Path::new(MODEL), &m, &file).unwrap();
    let mut runtime =
        RuntimeThread::start_recorded(&config, m, Arc::new(FaultInjection::new()), Some(recorder.clone())).unwrap();
    let arm = config.arm().unwrap();
    let setup = trial_setup(&arm, RobotTask::On, 5004, 0).unwrap();
    let mut hil = Hil::new(&config, setup.scene.clone(), setup.q0).unwrap();
    hil.run(700).unwrap();
    POOL.0.store(4096, Ordering::Relaxed);
    hil.run(700).unwrap();
    assert_eq!(hil.status.unwrap().pool_carved, 4096);
    drop(hil);
    runtime.stop_and_join().unwrap();
    recorder.finish().unwrap();

    let r = Recording::read(&file).unwrap();
    let isa = runtime_core::Isa::named(r.isa().unwrap()).unwrap();
    let load = || {
        let bytes = std::fs::read(MODEL).unwrap();
        Model::<MODEL_SIDE, MODEL_GROUPS>::load(&shared::artifact::Artifact::decode(&bytes).unwrap(), isa).unwrap()
    };
    let pools: Vec<_> = r.records.iter().filter(|x| RAW_CHANNELS[x.channel] == recording::POOL).collect();
    assert_eq!(pools.len(), 2, "one reading at the start, one when it changed");
    let config = r.config().unwrap();
    let report = replay(&config, load(), r).unwrap();
    assert_eq!(report.first_difference, None, "{report:?}");

    // Without the readings the replay's status tells another pool: found, and named.
    let mut without = Recording::read(&file).unwrap();
    without.records.retain(|x| RAW_CHANNELS[x.channel] != recording::POOL);
    let d = replay(&config, load(), without).unwrap().first_difference.unwrap();
    assert_eq!(d.topic, recording::STATUS);
    assert!(d.field.starts_with("pool_carved: recorded 1024"), "{d}");
}
