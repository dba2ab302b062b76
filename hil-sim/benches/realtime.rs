//! The closed loop in real time: the runtime's real-time cycles (control thread at
//! 1 kHz on absolute deadlines, perception thread on the camera's frames) and the
//! simulator (arm thread at 1 kHz, camera thread rendering at 30 Hz) in one process,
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

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use hil_sim::arm_sim::{LimitChecker, SimArm};
use hil_sim::camera::Camera;
use hil_sim::closed_loop::{TrialSetup, trial_setup};
use hil_sim::hil::fill_frame;
use hil_sim::renderer::{Image, Renderer};
use hil_sim::repeat::{GROUPS, SIDE, TASKS, load_model};
use hil_sim::scene::{Domain, Scene};
use kinematics::JointVector;
use runtime::clock::{monotonic_ns, sleep_until};
use runtime::config::{ClockMode, Config};
use runtime::driver::{self, Hooks, Summary};
use runtime::ipc::{self, Inbox, send, send_frame};
use shared::messages::{CameraFrame, JointCommand, JointState, Stamp, TaskRequest};

struct World {
    scene: Scene,
    held: Option<usize>,
}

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
    let arm = config.arm().unwrap();
    let windows = (seconds / 5.0).ceil() as usize;
    let setups: Vec<(TrialSetup, &str)> = (0..windows)
        .map(|w| {
            let (task, _) = TASKS[w % 3];
            (0..).find_map(|k| trial_setup(&arm, task, 6000 + 10 * w as u64 + k, 0).ok()).map(|s| (s, task)).unwrap()
        })
        .collect();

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
    let world = Arc::new(Mutex::new(World { scene: setups[0].0.scene.clone(), held: None }));
    let generation = Arc::new(AtomicU64::new(0));
    let sim_stop = Arc::new(AtomicBool::new(false));
    eprintln!("real-time closed loop for {seconds} s ({windows} trials of 5 s)");

    // The camera: 30 Hz on absolute deadlines, a new publisher for each new world.
    let camera = {
        let (config, world, generation, stop) = (config.clone(), world.clone(), generation.clone(), sim_stop.clone());
        std::thread::spawn(move || {
            let node = ipc::node("bench-camera").unwrap();
            let name = config.service_name(&config.services.camera);
            let mut frames = ipc::publisher::<CameraFrame<SIDE, SIDE>>(&node, &name).unwrap();
            let cam = Camera::for_domain(Domain::Robot, SIDE, SIDE);
            let mut renderer = Renderer::default();
            let mut image = Image::new(SIDE, SIDE);
            let mut frame = Box::new(CameraFrame::<SIDE, SIDE>::zeroed());
            let period = (1e9 / config.rates.perception_hz) as u64;
            let (mut seq, mut seen) = (0, 0);
            let mut next = monotonic_ns();
            while !stop.load(Ordering::Relaxed) {
                sleep_until(next);
                next += period;
                let g = generation.load(Ordering::Acquire);
                if g != seen {
                    frames = ipc::publisher(&node, &name).unwrap();
                    seen = g;
                    seq = 0;
                }
                let scene = world.lock().unwrap().scene.clone();
                renderer.render(&scene, &cam, &mut image);
                seq += 1;
                fill_frame(&mut frame, &scene, &image, &cam, Stamp::new(seq, monotonic_ns()));
                send_frame(&frames, &frame).unwrap();
            }
        })
    };

    // The arm: 1 kHz, newest command applied through the actuator lag, every command
    // checked against the limits.
    let node = ipc::node("bench-arm").unwrap();
    let s = &config.services;
    let joint_name = config.service_name(&s.joint_state);
    let mut joints = ipc::publisher::<JointState>(&node, &joint_name).unwrap();
    let mut commands = Inbox::new(ipc::subscriber::<JointCommand>(&node, &config.service_name(&s.command)).unwrap());
    let tasks = ipc::publisher::<TaskRequest>(&node, &config.service_name(&s.task)).unwrap();
    let cc = config.control(&arm);
    let mut violations = 0u64;
    let mut commands_seen = 0u64;
    let period = 1_000_000u64;
    let t_start = monotonic_ns();
    let mut next = t_start;
    let (mut seq, mut task_seq) = (0u64, 0u64);
    let mut window = usize::MAX;
    let mut sim = SimArm::new(&arm, setups[0].0.q0, 0.01);
    let mut checker = LimitChecker::new(&arm, cc.max_acceleration, cc.max_jerk, cc.dt);
    let mut last: Option<JointCommand> = None;
    // After a restart of the arm stream, commands still queued for the old arm are
    // ignored until the runtime's first command from the new arm's state, as a real
    // driver ignores set points far from where it stands.
    let mut synced = false;
    let mut first_violation: Option<String> = None;
    let bar = hil_sim::dataset::progress(seconds as u64, "seconds");
    loop {
        sleep_until(next);
        next += period;
        let now = monotonic_ns();
        let elapsed = (now - t_start) as f64 * 1e-9;
        if elapsed >= seconds {
            break;
        }
        bar.set_position(elapsed as u64);
        let w = (elapsed / 5.0) as usize;
        if w != window {
            window = w;
            let (setup, _) = &setups[w.min(setups.len() - 1)];
            *world.lock().unwrap() = World { scene: setup.scene.clone(), held: Some(setup.target) };
            sim = SimArm::new(&arm, setup.q0, 0.01);
            checker = LimitChecker::new(&arm, cc.max_acceleration, cc.max_jerk, cc.dt);
            joints = ipc::publisher(&node, &joint_name).unwrap();
            generation.fetch_add(1, Ordering::AcqRel);
            seq = 0;
            last = None;
            synced = false;
        }
        // The task 0.3 s into each window, once the runtime has the new world in view.
        if (elapsed - 5.0 * w as f64) >= 0.3 && task_seq <= w as u64 {
            task_seq = w as u64 + 1;
            let text = &setups[w.min(setups.len() - 1)].0.instruction;
            send(&tasks, &TaskRequest::new(Stamp::new(task_seq, now), text).unwrap()).unwrap();
        }
        while let Some((c, _)) = commands.receive().unwrap() {
            if !synced {
                let here = sim.position();
                synced = (0..7).all(|d| (c.position[d] - here[d]).abs() < 1e-9);
                if !synced {
                    continue;
                }
            }
            last = Some(*c);
            commands_seen += 1;
            if let Err(v) = checker.check(&c.position, &c.velocity, &c.acceleration) {
                violations += 1;
                first_violation.get_or_insert_with(|| format!("window {w}: {v}"));
            }
        }
        if let Some(c) = last {
            sim.step(&c.position, 1e-3);
        }
        {
            let mut wl = world.lock().unwrap();
            if let Some(k) = wl.held {
                let q = JointVector::<7>::from_column_slice(&sim.position());
                let tool = arm.fk(&q);
                hil_sim::repeat::carry(&mut wl.scene.objects[k], &tool);
            }
        }
        seq += 1;
        let st = JointState {
            stamp: Stamp::new(seq, now),
            position: sim.position(),
            velocity: sim.velocity(),
            effort: [0.0; 7],
        };
        send(&joints, &st).unwrap();
    }
    bar.finish_and_clear();
    sim_stop.store(true, Ordering::Relaxed);
    camera.join().unwrap();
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
        "overruns: control {} of {}, perception {} of {}; commands received {commands_seen}, limit violations {violations}",
        t.control_overruns,
        t.control.len(),
        t.perception_overruns,
        t.perception.len()
    );
    if let Some(v) = &first_violation {
        println!("first limit violation: {v}");
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../out/bench");
    std::fs::create_dir_all(&out).unwrap();
    let json = serde_json::json!({
        "seconds": seconds,
        "control_ns": rows[0].1, "control_jitter_ns": rows[1].1, "perception_ns": rows[2].1,
        "frame_to_command_ns": rows[3].1,
        "control_overruns": t.control_overruns, "perception_overruns": t.perception_overruns,
        "commands": commands_seen, "limit_violations": violations,
    });
    std::fs::write(out.join("realtime.json"), serde_json::to_string_pretty(&json).unwrap() + "\n").unwrap();
    println!("wrote {}", out.join("realtime.json").display());
}
