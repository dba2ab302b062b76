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
//! them to `out/bench/realtime.json`, with their histograms in `out/bench/realtime.svg`
//! and as an HdrHistogram interval log in `out/bench/realtime.hlog`. The figures cover
//! every sample of the run.
//!
//! `cargo bench -p hil-sim --bench realtime [-- --seconds N]`

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use hil_sim::{MODEL_GROUPS, MODEL_SIDE, load_model};
use runtime::Summary;
use runtime::config::{ClockMode, Config};
use runtime::driver::{self, Hooks};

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
    let model = load_model(&hil_sim::shipped_robot_model()).expect("the shipped model");
    let setups = hil_sim::realtime_setups(&config, seconds).unwrap();

    let stop = Arc::new(AtomicBool::new(false));
    let ready = Arc::new(AtomicBool::new(false));
    let runtime = {
        let (c, s, r) = (config.clone(), stop.clone(), ready.clone());
        std::thread::spawn(move || {
            let signal = || r.store(true, Ordering::Release);
            let hooks = Hooks { ready: &signal, steady: &|| {}, stopping: &|| {}, inject: None, record: None };
            driver::run::<MODEL_SIDE, MODEL_GROUPS>(&c, model, &s, &hooks).unwrap()
        })
    };
    while !ready.load(Ordering::Acquire) {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    eprintln!("real-time closed loop for {seconds} s ({} trials of 5 s)", setups.len());
    let sim = hil_sim::run_realtime_world(&config, seconds, &setups).unwrap();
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
        "overruns: control {} of {}, perception {} of {}; commands received {} ({} dropped by the arm's queue), limit violations {}",
        t.control_overruns,
        t.control.len(),
        t.perception_overruns,
        t.perception.len(),
        sim.commands,
        sim.dropped,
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
        "commands": sim.commands, "dropped_commands": sim.dropped, "limit_violations": sim.violations,
    });
    std::fs::write(out.join("realtime.json"), serde_json::to_string_pretty(&json).unwrap() + "\n").unwrap();
    println!("wrote {}", out.join("realtime.json").display());
    let svg = histograms(&[
        ("control cycle run time", &t.control),
        ("control cycle start jitter", &t.control_jitter),
        ("perception cycle run time", &t.perception),
        ("frame to command", &t.frame_to_command),
    ]);
    std::fs::write(out.join("realtime.svg"), svg).unwrap();
    println!("wrote {}", out.join("realtime.svg").display());
    let mut hlog = std::fs::File::create(out.join("realtime.hlog")).unwrap();
    t.write_log(&mut hlog, std::time::Duration::from_secs_f64(seconds)).unwrap();
    println!("wrote {} (HdrHistogram interval log)", out.join("realtime.hlog").display());
}

/// One panel per series: a histogram of the samples (ms) up to their p99.9 (the rest in
/// the last bin), counts on a log scale, the median and p99 marked.
fn histograms(series: &[(&str, &runtime::Series)]) -> String {
    const W: f64 = 520.0;
    const H: f64 = 170.0;
    const BINS: usize = 60;
    let mut svg = format!(
        "<svg xmlns='http://www.w3.org/2000/svg' width='{W}' height='{}' font-family='sans-serif' font-size='11'>\n",
        H * series.len() as f64
    );
    for (k, (name, series)) in series.iter().enumerate() {
        let y0 = H * k as f64;
        let h = series.histogram();
        if h.is_empty() {
            continue;
        }
        let at = |q: f64| h.value_at_quantile(q) as f64 / 1e6;
        let top = at(0.999).max(1e-3);
        let mut bins = [0u64; BINS];
        for v in h.iter_recorded() {
            let b = ((v.value_iterated_to() as f64 / 1e6 / top) * BINS as f64) as usize;
            bins[b.min(BINS - 1)] += v.count_at_value();
        }
        let peak = (*bins.iter().max().unwrap() as f64 + 1.0).log10();
        let (px, pw, ph) = (50.0, W - 70.0, H - 55.0);
        svg += &format!(
            "<text x='{px}' y='{}'>{name} (n = {}, median {:.3} ms, p99 {:.3} ms, max {:.3} ms)</text>\n",
            y0 + 15.0,
            h.len(),
            at(0.5),
            at(0.99),
            at(1.0)
        );
        for (b, &c) in bins.iter().enumerate() {
            let h = ph * (c as f64 + 1.0).log10() / peak;
            let x = px + pw * b as f64 / BINS as f64;
            svg += &format!(
                "<rect x='{x:.1}' y='{:.1}' width='{:.1}' height='{h:.1}' fill='#4a7bb7'/>\n",
                y0 + 25.0 + ph - h,
                pw / BINS as f64 - 1.0
            );
        }
        for (label, q, colour) in [("median", 0.5, "#d62728"), ("p99", 0.99, "#ff7f0e")] {
            let x = px + pw * (at(q) / top).min(1.0);
            svg += &format!(
                "<line x1='{x:.1}' x2='{x:.1}' y1='{}' y2='{}' stroke='{colour}'/><text x='{:.1}' y='{}' fill='{colour}'>{label}</text>\n",
                y0 + 25.0,
                y0 + 25.0 + ph,
                x + 2.0,
                y0 + 35.0
            );
        }
        let base = y0 + 25.0 + ph;
        svg += &format!("<line x1='{px}' x2='{}' y1='{base}' y2='{base}' stroke='black'/>\n", px + pw);
        for i in 0..=4 {
            let x = px + pw * i as f64 / 4.0;
            svg += &format!(
                "<text x='{x:.1}' y='{}' text-anchor='middle'>{:.2}</text>\n",
                base + 13.0,
                top * i as f64 / 4.0
            );
        }
        svg += &format!(
            "<text x='{}' y='{}' text-anchor='end'>ms (last bin: all beyond p99.9)</text>\n",
            px + pw,
            base + 26.0
        );
        svg += &format!(
            "<text x='12' y='{}' transform='rotate(-90 12 {})' text-anchor='middle'>count (log)</text>\n",
            y0 + 25.0 + ph / 2.0,
            y0 + 25.0 + ph / 2.0
        );
    }
    svg + "</svg>\n"
}
