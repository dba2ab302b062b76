//! The closed loop in real time: the runtime's real-time cycles (control thread at
//! 1 kHz on absolute deadlines, perception thread on the camera's frames) and the
//! real-time simulator (`hil_sim::realtime`: arm thread at 1 kHz, camera thread
//! rendering at 30 Hz) in one process,
//! talking only over iceoryx2, for `--seconds` (default 60) of wall clock. Every 5 s
//! the world restarts with a fresh trial (new arm and camera streams: the runtime
//! re-synchronises) and the task is requested, so the arm alternates between tracking
//! (an IK solve per cycle) and holding.
//!
//! Prints median / p99 / p99.9 / max of each loop's run time, the control cycle's start
//! jitter, overruns, and frame-to-command latency (frame stamp on the shared monotonic
//! clock to the first command published after the frame was explained), and writes
//! them to `out/bench/realtime.json`.
//!
//! `cargo bench -p hil-sim --bench realtime [-- --seconds N]`

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use hil_sim::repeat::{GROUPS, SIDE, load_model};
use runtime::config::{ClockMode, Config};
use runtime::driver::{self, Hooks, Summary};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args
        .iter()
        .position(|a| a == "--seconds")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let mut config = Config { clock: ClockMode::RealTime, ..Config::default() };
    config.services.prefix = format!("xnr-bench-{}", std::process::id());
    config.realtime.lock_memory = false;
    let model = load_model(std::path::Path::new(hil_sim::demo::SHIPPED_ROBOT_MODEL)).expect("the shipped model");
    let setups = hil_sim::realtime::setups(&config, seconds).unwrap();

    let stop = Arc::new(AtomicBool::new(false));
    let ready = Arc::new(AtomicBool::new(false));
    let runtime = {
        let (c, s, r) = (config.clone(), stop.clone(), ready.clone());
        std::thread::spawn(move || {
            let signal = || r.store(true, Ordering::Release);
            let hooks = Hooks { ready: &signal, steady: &|| {}, stopping: &|| {} };
            driver::run::<SIDE, GROUPS>(&c, model, &s, &hooks, 200_000).unwrap()
        })
    };
    while !ready.load(Ordering::Acquire) {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    eprintln!("real-time closed loop for {seconds} s ({} trials of 5 s)", setups.len());
    let sim = hil_sim::realtime::run(&config, seconds, &setups).unwrap();
    stop.store(true, Ordering::Relaxed);
    let t = runtime.join().unwrap();

    let ms = |ns: u64| ns as f64 / 1e6;
    let row = |name: &str, s: Summary| {
        println!(
            "{name:<34} {:>8} {:>9.3} {:>9.3} {:>9.3} {:>9.3}",
            s.count,
            ms(s.median),
            ms(s.p99),
            ms(s.p999),
            ms(s.max)
        );
    };
    println!(
        "\nreal-time closed loop, {seconds} s, this machine ({} CPUs)",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!("{:<34} {:>8} {:>9} {:>9} {:>9} {:>9}", "(ms)", "count", "median", "p99", "p99.9", "max");
    let rows = [
        ("control cycle run time", t.control.summary()),
        ("control cycle start jitter", t.control_jitter.summary()),
        ("perception cycle run time", t.perception.summary()),
        ("frame to command", t.frame_to_command.summary()),
    ];
    for (n, s) in rows {
        row(n, s);
    }
    println!(
        "overruns: control {} of {}, perception {} of {}; commands received {}, limit violations {}",
        t.control_overruns,
        t.control.len(),
        t.perception_overruns,
        t.perception.len(),
        sim.commands,
        sim.violations
    );
    if let Some(v) = &sim.first_violation {
        println!("first limit violation: {v}");
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../out/bench");
    std::fs::create_dir_all(&out).unwrap();
    let json = serde_json::json!({
        "seconds": seconds,
        "control_ns": rows[0].1, "control_jitter_ns": rows[1].1, "perception_ns": rows[2].1,
        "frame_to_command_ns": rows[3].1,
        "control_overruns": t.control_overruns, "perception_overruns": t.perception_overruns,
        "commands": sim.commands, "limit_violations": sim.violations,
    });
    std::fs::write(out.join("realtime.json"), serde_json::to_string_pretty(&json).unwrap() + "\n").unwrap();
    println!("wrote {}", out.join("realtime.json").display());
}
