//! Restarts leak nothing: the simulator process and the runtime restarted over and over
//! in one process (as the fault campaign and the soak do) leave the live heap where it
//! was. The soak's pool grows a little in its restart minutes; this test separates a
//! leak (live bytes that stay) from the pool's size classes being refilled
//! (fragmentation, bytes carved but free).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicIsize, Ordering};
use std::time::Duration;

use hil_sim::{Hil, RuntimeThread, load_model, lockstep_config, trial_setup};
use shared::dataset::RobotTask;

/// The system allocator, counting the bytes live.
struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is
// only arithmetic on the sizes the caller passes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LIVE.fetch_add(l.size() as isize, Ordering::Relaxed);
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(l) }
    }

    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size() as isize, Ordering::Relaxed);
        // SAFETY: `p` came from `alloc`/`realloc` above with this layout.
        unsafe { System.dealloc(p, l) }
    }

    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        LIVE.fetch_add(new as isize - l.size() as isize, Ordering::Relaxed);
        // SAFETY: forwarded with the caller's pointer, layout and size.
        unsafe { System.realloc(p, l, new) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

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
        live.push(LIVE.load(Ordering::Relaxed));
    }
    // The first cycle settles what lives once per process (iceoryx2's and the
    // logger's); after it, one node, its ports and a model buffer each time would be
    // tens of KiB. 4 KiB over 7 cycles allows a registry vector's capacity doubling
    // (measured: 1.5 KiB over 7 cycles, in steps of 256, 512 and 1024 bytes).
    let growth = live[live.len() - 1] - live[0];
    eprintln!("live heap after each restart cycle: {live:?} (growth {growth} B)");
    assert!(growth <= 4096, "the live heap grew {growth} B over 7 restart cycles: {live:?}");
}
