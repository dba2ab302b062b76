//! The simulator in real time (wall clock), over the same iceoryx2 services: an arm
//! thread at the control rate (publishes joint state, applies the newest command
//! through the actuator lag, checks every command against the limits) and a camera
//! thread rendering the world at the camera rate, both on absolute deadlines. Every
//! 5 s the world restarts with the next trial (new arm and camera streams, so the
//! runtime re-synchronises) and its task is requested 0.3 s in. Used by `hil-sim run
//! --clock real-time` and the real-time bench; the timing figures are the runtime's.

use shared::messages::JOINTS;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use kinematics::{Arm, JointVector};
use runtime::Ticker;
use runtime::config::Config;
use runtime::ipc::{self, Inbox, send, send_frame};
use runtime::monotonic_ns;
use shared::messages::{CameraFrame, JointCommand, JointState, Stamp, TaskRequest};

use crate::arm_sim::{LimitChecker, SimArm};
use crate::camera_frame::fill_frame;
use crate::closed_loop::{TrialSetup, trial_setup};
use crate::error::SimError;
use crate::robot_model::MODEL_SIDE;
use shared::dataset::Image;
use shared::dataset::RobotTask;
use world::Camera;
use world::Renderer;
use world::{Domain, Scene};

struct World {
    scene: Scene,
    held: Option<usize>,
    /// The arm as the camera sees it, placed by the arm's loop each period.
    body: Vec<world::BodyPart>,
}

/// What the simulated arm saw.
#[derive(Clone, Debug, Default)]
pub struct RealTimeReport {
    /// Commands received and checked.
    pub commands: u64,
    /// Commands the arm's queue dropped under load (checked across the gap).
    pub dropped: u64,
    /// Commands that broke a limit.
    pub violations: u64,
    /// The first of them.
    pub first_violation: Option<String>,
    /// Trials (5 s windows) run.
    pub trials: usize,
}

/// One trial setup per 5 s window of `seconds`, cycling through the tasks.
pub fn realtime_setups(config: &Config, seconds: f64) -> Result<Vec<TrialSetup>, SimError> {
    let arm = config.arm().map_err(SimError::Config)?;
    let windows = (seconds / 5.0).ceil().max(1.0) as usize;
    (0..windows)
        .map(|w| {
            let task = RobotTask::ALL[w % RobotTask::ALL.len()];
            (0..20)
                .find_map(|k| trial_setup(&arm, task, 6000 + 10 * w as u64 + k, 0).ok())
                .ok_or_else(|| SimError::Trial(format!("no reachable {task} trial near stream {}", 6000 + 10 * w)))
        })
        .collect()
}

/// Runs the simulated arm and camera for `seconds` of wall clock against whatever
/// runtime serves `config`'s services.
pub fn run_realtime_world(config: &Config, seconds: f64, setups: &[TrialSetup]) -> Result<RealTimeReport, SimError> {
    if setups.is_empty() {
        return Err(SimError::Trial("no trial to run".into()));
    }
    let world = Arc::new(Mutex::new(World { scene: setups[0].scene.clone(), held: None, body: Vec::new() }));
    let generation = Arc::new(AtomicU64::new(0));
    let sim_stop = Arc::new(AtomicBool::new(false));

    // The camera: 30 Hz on absolute deadlines, a new publisher for each new world.
    let camera = {
        let (config, world, generation, stop) = (config.clone(), world.clone(), generation.clone(), sim_stop.clone());
        std::thread::spawn(move || -> Result<(), SimError> {
            let node = ipc::node("sim-camera", &config.services)?;
            let name = config.service_name(&config.services.camera);
            let mut frames = ipc::publisher::<CameraFrame<MODEL_SIDE, MODEL_SIDE>>(&node, &name)?;
            let cam = Camera::for_domain(Domain::Robot, MODEL_SIDE, MODEL_SIDE);
            let mut renderer = Renderer::default();
            let mut image = Image::new(MODEL_SIDE, MODEL_SIDE);
            let mut frame = Box::new(CameraFrame::<MODEL_SIDE, MODEL_SIDE>::zeroed());
            let period = (1e9 / config.rates.perception_hz) as u64;
            let (mut seq, mut seen) = (0, 0);
            let mut ticker = Ticker::new(period, monotonic_ns());
            while !stop.load(Ordering::Relaxed) {
                ticker.wait();
                let g = generation.load(Ordering::Acquire);
                if g != seen {
                    frames = ipc::publisher(&node, &name)?;
                    seen = g;
                    seq = 0;
                }
                let scene = {
                    let w = world.lock().unwrap_or_else(|p| p.into_inner());
                    renderer.set_robot(&w.body);
                    w.scene.clone()
                };
                renderer.render(&scene, &cam, &mut image);
                seq += 1;
                fill_frame(&mut frame, &scene, &image, &cam, Stamp::new(seq, monotonic_ns()));
                send_frame(&frames, &frame)?;
                ticker.end(monotonic_ns());
            }
            Ok(())
        })
    };
    let arm_side = arm_loop(config, seconds, setups, &world, &generation);
    sim_stop.store(true, Ordering::Relaxed);
    camera.join().map_err(|_| SimError::Panicked("camera"))??;
    arm_side
}

/// The simulated arm's side of a real-time run: its motion, the checker of what it is
/// sent, and what it saw.
struct ArmSide {
    sim: SimArm,
    checker: LimitChecker,
    last: Option<JointCommand>,
    /// After a restart of the arm stream, commands still queued for the old arm are
    /// ignored until the runtime's first command from the new arm's state, as a real
    /// driver ignores set points far from where it stands.
    synced: bool,
    report: RealTimeReport,
}

impl ArmSide {
    /// The arm at the first trial's start, its commands checked with the control
    /// configuration's limits.
    fn new(arm: &Arm<JOINTS>, cc: &runtime::ControlConfig, setups: &[TrialSetup]) -> ArmSide {
        ArmSide {
            sim: SimArm::new(arm, setups[0].q0, 0.01),
            checker: LimitChecker::new(arm, cc.max_acceleration, cc.max_jerk, cc.dt),
            last: None,
            synced: false,
            report: RealTimeReport { trials: setups.len(), ..RealTimeReport::default() },
        }
    }

    /// A new world's arm at `q0`: one checker for the run, re-based because the
    /// simulator moved the arm.
    fn restart(&mut self, arm: &Arm<JOINTS>, q0: [f64; JOINTS]) {
        self.sim = SimArm::new(arm, q0, 0.01);
        self.checker.rebase(self.checker.time_ns(), q0);
        self.last = None;
        self.synced = false;
    }

    /// Takes every queued command, checking each across the periods it skipped.
    fn receive(&mut self, commands: &mut Inbox<JointCommand>, window: usize) -> Result<(), SimError> {
        while let Some((c, _)) = commands.receive()? {
            if !self.synced {
                let here = self.sim.position();
                self.synced = (0..JOINTS).all(|d| (c.position[d] - here[d]).abs() < 1e-9);
                if !self.synced {
                    continue;
                }
            }
            let periods = self.last.map_or(1, |l| c.stamp.sequence.saturating_sub(l.stamp.sequence).max(1));
            self.report.dropped += periods - 1;
            self.last = Some(*c);
            self.report.commands += 1;
            // By sequence, not stamp: the runtime's trajectory advances one period a cycle
            // whatever its wake-up jitter puts in the stamps.
            if let Err(v) = self.checker.check_after(periods, &c.position, &c.velocity, &c.acceleration) {
                self.report.violations += 1;
                self.report.first_violation.get_or_insert_with(|| format!("window {window}: {v}"));
            }
        }
        Ok(())
    }

    /// The world follows the arm: what it holds is carried (or dropped by an opening
    /// gripper), and the arm's body is placed for the camera.
    fn place_world(&self, world: &Mutex<World>, arm: &Arm<JOINTS>) {
        let mut wl = world.lock().unwrap_or_else(|p| p.into_inner());
        // An opening gripper drops what it holds (regrasps are the lockstep loop's).
        if self.last.is_some_and(|c| c.gripper() == Some(shared::messages::Gripper::Open))
            && let Some(k) = wl.held.take()
        {
            world::settle(&mut wl.scene, k);
        }
        if let Some(k) = wl.held {
            let q = JointVector::<JOINTS>::from_column_slice(&self.sim.position());
            let tool = arm.fk(&q);
            world::carry(&mut wl.scene.objects[k], &tool);
        }
        let gripper = self.last.and_then(|c| c.gripper()).unwrap_or(shared::messages::Gripper::Closed);
        let held = wl.held.map(|k| wl.scene.objects[k].radius);
        let World { body, .. } = &mut *wl;
        world::robot_parts(arm, &self.sim.position(), world::finger_gap(gripper, held), body);
    }
}

/// Sends the task `text` asks.
fn request(tasks: &ipc::Pub<TaskRequest>, text: &str, stamp: Stamp) -> Result<(), SimError> {
    let request = TaskRequest::new(stamp, text).map_err(|x| SimError::Trial(format!("task {text:?}: {x}")))?;
    send(tasks, &request)?;
    Ok(())
}

/// The arm: 1 kHz, newest command applied through the actuator lag, every command
/// checked against the limits; a new world every 5 s and its task 0.3 s in.
fn arm_loop(
    config: &Config,
    seconds: f64,
    setups: &[TrialSetup],
    world: &Mutex<World>,
    generation: &AtomicU64,
) -> Result<RealTimeReport, SimError> {
    let arm = config.arm().map_err(SimError::Config)?;
    let node = ipc::node("sim-arm", &config.services)?;
    let s = &config.services;
    let joint_name = config.service_name(&s.joint_state);
    let mut joints = ipc::publisher::<JointState>(&node, &joint_name)?;
    let mut commands = Inbox::new(ipc::subscriber::<JointCommand>(&node, &config.service_name(&s.command))?);
    let tasks = ipc::publisher::<TaskRequest>(&node, &config.service_name(&s.task))?;
    let cc = config.control(&arm);
    let period = (1e9 / config.rates.control_hz).round() as u64;
    let t_start = monotonic_ns();
    let mut ticker = Ticker::new(period, t_start);
    let (mut seq, mut task_seq) = (0u64, 0u64);
    let mut window = usize::MAX;
    let mut side = ArmSide::new(&arm, &cc, setups);
    let bar = logging::progress(seconds as u64, "seconds");
    loop {
        let now = ticker.wait().start_ns;
        let elapsed = (now - t_start) as f64 * 1e-9;
        if elapsed >= seconds {
            break;
        }
        bar.set_position(elapsed as u64);
        let w = (elapsed / 5.0) as usize;
        let setup = &setups[w.min(setups.len() - 1)];
        if w != window {
            window = w;
            *world.lock().unwrap_or_else(|p| p.into_inner()) =
                World { scene: setup.scene.clone(), held: Some(setup.target), body: Vec::new() };
            side.restart(&arm, setup.q0);
            joints = ipc::publisher(&node, &joint_name)?;
            generation.fetch_add(1, Ordering::AcqRel);
            seq = 0;
        }
        // The task 0.3 s into each window, once the runtime has the new world in view.
        if (elapsed - 5.0 * w as f64) >= 0.3 && task_seq <= w as u64 {
            task_seq = w as u64 + 1;
            request(&tasks, &setup.instruction, Stamp::new(task_seq, now))?;
        }
        side.receive(&mut commands, w)?;
        if let Some(c) = side.last {
            side.sim.step(&c.position, period as f64 * 1e-9);
        }
        side.place_world(world, &arm);
        seq += 1;
        let (position, velocity) = (side.sim.position(), side.sim.velocity());
        send(&joints, &JointState { stamp: Stamp::new(seq, now), position, velocity, effort: [0.0; JOINTS] })?;
        ticker.end(monotonic_ns());
    }
    bar.finish_and_clear();
    Ok(side.report)
}
