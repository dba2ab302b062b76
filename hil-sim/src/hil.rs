//! The hardware-in-the-loop simulator over iceoryx2, in lockstep: the simulated PR2 arm
//! (joint-level integration of the runtime's commands through a first-order lag, URDF
//! limits) and the camera (the world rendered at 30 Hz, or a demonstration played
//! back), publishing joint state and frames on the runtime's services and checking
//! every command the runtime sends against position, velocity, acceleration and jerk
//! limits. The held object follows the tool frame by forward kinematics; the gripper
//! does what the commands say: opening releases what it holds (it drops onto what is
//! below), closing grasps the object whose centre is within [`GRASP_REACH`] of the
//! tool (a parallel gripper centres what it closes on).
//!
//! Lockstep: each [`Hil::step`] is one control period of simulated time: a frame when
//! the camera is due, then the joint state, then it waits for the runtime's command for
//! that period (stamped `t + dt`) before integrating. The runtime steps when the sim
//! says, so a run is exactly repeatable. Faults (frames stopped, corrupt frames, a
//! restarted arm or camera stream) are switches on the simulator.

use shared::messages::JOINTS;
use std::time::{Duration, Instant};

use kinematics::{Arm, JointVector};
use runtime::IpcError;
use runtime::config::{Config, ConfigError};
use runtime::ipc::{IpcNode, SimPorts, node, send, send_frame};
use shared::messages::{
    CameraFrame, Explanation, Gripper, JointCommand, JointState, Message, RuntimeStatus, Stamp, TaskRequest,
};

use crate::arm_sim::{LimitChecker, SimArm, Violation};
use crate::camera_frame::fill_frame;
use crate::robot_model::MODEL_SIDE;
use shared::dataset::Image;
use world::Camera;
use world::Renderer;
use world::Rng;
use world::SensorNoise;
use world::{carry, settle};

/// How far (m) from the tool origin an object's centre may be for a closing gripper to
/// take it (about a cube's side).
pub(crate) const GRASP_REACH: f32 = 0.02;
use world::{Domain, Scene};

/// A corruption the camera applies to its next frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameFault {
    /// One depth pixel is NaN.
    NanDepth,
    /// One pixel carries an instance id the object table does not list.
    UnknownId,
    /// The table lists an object no pixel shows.
    EmptyMask,
    /// Stamped 200 ms before it was sent (a camera whose frames queue up).
    Late,
    /// Stamped 1 s after it was sent (a camera on a wrong clock).
    Future,
    /// Sent twice (the same stamp).
    Duplicate,
    /// Numbered before the frame sent before it (a reordering transport).
    Reorder,
}

/// A corruption of the next joint state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointFault {
    /// The elbow reads 0.5 rad beyond its URDF range.
    OutOfRange,
}

/// Why the simulator stopped.
#[derive(Debug)]
pub enum HilError {
    /// iceoryx2.
    Ipc(IpcError),
    /// No command for this period within the wall-clock timeout.
    RuntimeSilent {
        /// The period waited on.
        tick: u64,
    },
    /// A command broke a limit (the test fails on it).
    Violation {
        /// The period.
        tick: u64,
        /// What broke.
        violation: Violation,
    },
    /// A command failed validation.
    BadCommand(String),
    /// The configuration gives no arm (its robot description).
    Config(ConfigError),
}

impl std::fmt::Display for HilError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HilError::Ipc(e) => write!(f, "{e}"),
            HilError::RuntimeSilent { tick } => write!(f, "no command from the runtime for period {tick}"),
            HilError::Violation { tick, violation } => write!(f, "period {tick}: {violation}"),
            HilError::BadCommand(e) => write!(f, "invalid command: {e}"),
            HilError::Config(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for HilError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            HilError::Ipc(e) => Some(e),
            HilError::Config(e) => Some(e),
            _ => None,
        }
    }
}

impl From<IpcError> for HilError {
    fn from(e: IpcError) -> Self {
        HilError::Ipc(e)
    }
}

fn corrupt(f: &mut CameraFrame<MODEL_SIDE, MODEL_SIDE>, fault: FrameFault) {
    match fault {
        FrameFault::NanDepth => f.depth[MODEL_SIDE / 2][MODEL_SIDE / 2] = f32::NAN,
        FrameFault::UnknownId => f.instance[0][0] = 200,
        FrameFault::Duplicate => {}
        FrameFault::Reorder => f.stamp.sequence = f.stamp.sequence.saturating_sub(2),
        FrameFault::Late => f.stamp.timestamp_ns = f.stamp.timestamp_ns.saturating_sub(200_000_000),
        FrameFault::Future => f.stamp.timestamp_ns = f.stamp.timestamp_ns.saturating_add(1_000_000_000),
        FrameFault::EmptyMask => {
            // A well-formed entry (the first object's attributes) that no pixel shows.
            let mut e = f.objects.as_slice()[0];
            e.id = 201;
            let _ = f.objects.push(e);
        }
    }
}

/// The simulated world and arm, and its end of the IPC.
pub struct Hil {
    node: IpcNode,
    config: Config,
    ports: SimPorts<MODEL_SIDE>,
    arm: Arm<JOINTS>,
    /// The world the camera sees.
    pub scene: Scene,
    /// The simulated arm.
    pub sim: SimArm,
    /// Every command is checked here; one checker for the whole run (move it into the
    /// next simulator to check across a simulator restart).
    pub checker: LimitChecker,
    /// Whether the runtime's commands start from where the arm is: after the simulator
    /// moved the arm itself (a new world), commands for the old posture are ignored
    /// until one is for the arm where it stands, as a real driver ignores set points
    /// far from where it is.
    pub synced: bool,
    /// Commands ignored while not synced.
    pub ignored_commands: u64,
    /// Whether a limit violation ends the step with an error (tests); when false it is
    /// counted in `violations` and the run goes on (the fault campaign).
    pub stop_on_violation: bool,
    /// Violations counted while `stop_on_violation` is false.
    pub violations: u64,
    /// The first of them.
    pub first_violation: Option<String>,
    /// Corrupts the next joint state.
    pub next_joint_fault: Option<JointFault>,
    stray_joints: Option<runtime::ipc::Pub<JointState>>,
    /// Index in `scene.objects` of the object the gripper holds.
    pub held: Option<usize>,
    /// What the gripper last did.
    pub gripper: Gripper,
    /// Releases so far (the gripper opened on an object).
    pub releases: u64,
    /// Grasps so far (the gripper closed on an object).
    pub grasps: u64,
    camera: Camera,
    renderer: Renderer,
    /// The live camera's noise on every frame rendered here (played-back frames carry
    /// their own): [`SensorNoise::LIVE`], depth and colour, exact masks.
    pub noise: SensorNoise,
    noise_rng: Rng,
    image: Image,
    frame: Box<CameraFrame<MODEL_SIDE, MODEL_SIDE>>,
    playback: std::collections::VecDeque<(Image, Scene)>,
    /// Control periods simulated.
    pub tick: u64,
    dt_ns: u64,
    frame_seq: u64,
    joint_seq: u64,
    task_seq: u64,
    /// Frames published.
    pub frames_sent: u64,
    /// Frames rendered here whose exact instance image has an object pixel on the
    /// border (the camera's framing cut it: a segmenter refuses such a frame).
    pub truth_cut_frames: u64,
    /// While set, every frame rendered here is also segmented and tracked beside the
    /// runtime and scored against its exact instance image (`hil-sim run --report`'s
    /// `detection`).
    pub detection: Option<crate::detection::LiveDetection>,
    /// The exact instance image of the frame last rendered, before the camera's noise.
    truth: Vec<u8>,
    /// While set, the camera publishes nothing.
    pub frames_stopped: bool,
    /// Whether the camera sees the arm (a real camera always does). Off by default
    /// while the shipped model, trained on demos without the arm, and the figures
    /// that rest on it stand (docs/segmenter.md, "The arm in view"); `hil-sim run
    /// --arm` turns it on.
    pub show_robot: bool,
    body: Vec<world::BodyPart>,
    /// The runtime's model of the arm and its camera pose, for the detection scored
    /// beside it.
    runtime_body: runtime::BodyModel,
    runtime_camera: runtime_core::CameraPose,
    /// Corrupts the next frame.
    pub next_fault: Option<FrameFault>,
    /// Moves what the next release drops this far (m, in x and y) before it comes to
    /// rest, as a bump would: a placing that misses on purpose.
    pub nudge_next_release: Option<[f32; 2]>,
    /// How long to wait for each command (wall clock).
    pub reply_timeout: Duration,
    /// The last command received.
    pub last_command: Option<JointCommand>,
    /// The last status received.
    pub status: Option<RuntimeStatus>,
    /// The last explanation received.
    pub explanation: Option<Explanation>,
    /// Explanations received.
    pub explanations: u64,
    /// Ticks on which a frame was published, for schedule checks (the most recent 4096).
    pub frame_ticks: std::collections::VecDeque<u64>,
}

impl Hil {
    /// A simulator for `config`'s services (its clock must be lockstep for the runtime
    /// to follow), the arm at rest at `q0` in `scene`.
    pub fn new(config: &Config, scene: Scene, q0: [f64; JOINTS]) -> Result<Hil, HilError> {
        let arm = config.arm().map_err(HilError::Config)?;
        let cc = config.control(&arm);
        let node = node("hil-sim", &config.services)?;
        let ports = SimPorts::open(&node, config)?;
        let runtime_body = runtime::BodyModel::new(arm.clone());
        Ok(Hil {
            node,
            config: config.clone(),
            ports,
            sim: SimArm::new(&arm, q0, 0.01),
            checker: LimitChecker::new(&arm, cc.max_acceleration, cc.max_jerk, cc.dt),
            synced: true,
            ignored_commands: 0,
            stop_on_violation: true,
            violations: 0,
            first_violation: None,
            next_joint_fault: None,
            stray_joints: None,
            arm,
            scene,
            held: None,
            gripper: Gripper::Closed,
            releases: 0,
            grasps: 0,
            camera: Camera::for_domain(Domain::Robot, MODEL_SIDE, MODEL_SIDE),
            renderer: Renderer::default(),
            noise: SensorNoise::LIVE,
            // Its own stream: the draws of the scenes and the trials are not shifted.
            noise_rng: Rng::new(0, 0x1_17e_ca3),
            image: Image::new(MODEL_SIDE, MODEL_SIDE),
            frame: Box::new(CameraFrame::zeroed()),
            playback: Default::default(),
            tick: 0,
            dt_ns: (1e9 / config.rates.control_hz).round() as u64,
            frame_seq: 0,
            joint_seq: 0,
            task_seq: 0,
            frames_sent: 0,
            truth_cut_frames: 0,
            detection: None,
            truth: Vec::new(),
            frames_stopped: false,
            show_robot: false,
            body: Vec::new(),
            runtime_body,
            runtime_camera: config.robot.camera().map_err(HilError::Config)?,
            next_fault: None,
            nudge_next_release: None,
            reply_timeout: Duration::from_secs(5),
            last_command: None,
            status: None,
            explanation: None,
            explanations: 0,
            frame_ticks: Default::default(),
        })
    }

    /// The arm.
    pub fn arm(&self) -> &Arm<JOINTS> {
        &self.arm
    }

    /// Simulated time now (ns).
    pub fn now_ns(&self) -> u64 {
        self.tick * self.dt_ns
    }

    /// Whether period `tick` has a frame: `perception_hz` frames per second of
    /// simulated time, spread evenly over the control periods.
    pub fn camera_due(&self, tick: u64) -> bool {
        let per = self.config.rates.perception_hz / self.config.rates.control_hz;
        (tick as f64 * per).floor() > ((tick - 1) as f64 * per).floor()
    }

    /// Queues demonstration frames for the camera: one per camera period, instead of
    /// rendering the world, until the queue is empty.
    pub fn play(&mut self, frames: impl IntoIterator<Item = (Image, Scene)>) {
        self.playback.extend(frames);
    }

    /// Demonstration frames still queued.
    pub fn playing(&self) -> usize {
        self.playback.len()
    }

    /// A new world and arm posture: the arm and camera streams restart (new publishers),
    /// as after a restarted robot, so the runtime re-synchronises and starts a new
    /// explanation.
    pub fn reset_world(&mut self, scene: Scene, q0: [f64; JOINTS]) -> Result<(), HilError> {
        self.scene = scene;
        self.held = None;
        self.gripper = Gripper::Closed;
        self.sim = SimArm::new(&self.arm, q0, self.sim.lag);
        // The simulator moved the arm, not the runtime: judge the next command from rest
        // where the arm now is.
        self.checker.rebase(self.now_ns(), q0);
        self.synced = false;
        self.ports.restart_joint_stream(&self.node, &self.config)?;
        self.ports.restart_frame_stream(&self.node, &self.config)?;
        self.joint_seq = 0;
        self.frame_seq = 0;
        if let Some(d) = self.detection.as_mut() {
            d.restart();
        }
        Ok(())
    }

    /// Sends a task request (delivered with the next period's joint state).
    pub fn request(&mut self, text: &str) -> Result<(), HilError> {
        self.task_seq += 1;
        let r = TaskRequest::new(Stamp::new(self.task_seq, self.now_ns().max(1)), text)
            .map_err(|e| HilError::BadCommand(format!("task text: {e}")))?;
        send(&self.ports.tasks, &r)?;
        Ok(())
    }

    /// Why the runtime refused the last request sent, from the explanations that
    /// follow it (stepping the world at most `max_ticks` ms while none has come).
    pub fn refusal_of_last_request(&mut self, max_ticks: u64) -> Result<Option<String>, HilError> {
        for _ in 0..=max_ticks {
            let why = self.explanation.as_ref().and_then(|e| {
                let r = &e.last_refusal;
                (r.request.sequence == self.task_seq).then(|| r.reason().ok().flatten().map(str::to_string)).flatten()
            });
            if why.is_some() {
                return Ok(why);
            }
            self.step()?;
        }
        Ok(None)
    }

    fn publish_frame(&mut self) -> Result<(), HilError> {
        self.frame_seq += 1;
        let stamp = Stamp::new(self.frame_seq, self.now_ns());
        if let Some((image, scene)) = self.playback.pop_front() {
            fill_frame(&mut self.frame, &scene, &image, &self.camera, stamp);
        } else {
            self.body.clear();
            if self.show_robot {
                let held = self.held.map(|k| self.scene.objects[k].radius);
                let gap = world::finger_gap(self.gripper, held);
                world::robot_parts(&self.arm, &self.sim.position(), gap, &mut self.body);
            }
            self.renderer.set_robot(&self.body);
            self.renderer.render(&self.scene, &self.camera, &mut self.image);
            self.truth_cut_frames += u64::from(crate::detection::cut_by_border(&self.image.instance, self.image.width));
            if self.detection.is_some() {
                self.truth.clone_from(&self.image.instance);
            }
            self.noise.apply(&mut self.image, Domain::Robot, &mut self.noise_rng);
            fill_frame(&mut self.frame, &self.scene, &self.image, &self.camera, stamp);
            if let Some(d) = self.detection.as_mut() {
                // The runtime's idea of the arm, as its self-filter takes it.
                let (body, jaw) = self.runtime_body.place(&self.sim.position(), self.gripper);
                let robot = self.show_robot.then_some((&self.runtime_camera, body, jaw));
                d.add(&self.frame, &self.truth, &self.scene.objects, robot);
            }
        }
        let fault = self.next_fault.take();
        let duplicate = fault == Some(FrameFault::Duplicate);
        if let Some(f) = fault {
            corrupt(&mut self.frame, f);
        }
        send_frame(&self.ports.frames, &self.frame)?;
        if duplicate {
            send_frame(&self.ports.frames, &self.frame)?;
        }
        self.frames_sent += 1;
        if self.frame_ticks.len() == 4096 {
            self.frame_ticks.pop_front();
        }
        self.frame_ticks.push_back(self.tick);
        Ok(())
    }

    fn drain(&mut self) -> Result<(), HilError> {
        while let Some((e, _)) = self.ports.explanations.receive()? {
            self.explanation = Some(*e);
            self.explanations += 1;
        }
        while let Some((s, _)) = self.ports.status.receive()? {
            self.status = Some(*s);
        }
        Ok(())
    }

    /// One control period: frame (when due), joint state, the runtime's command,
    /// checked, integrated. Returns the command.
    pub fn step(&mut self) -> Result<JointCommand, HilError> {
        self.tick += 1;
        let now = self.now_ns();
        if self.camera_due(self.tick) && !self.frames_stopped {
            self.publish_frame()?;
        }
        self.joint_seq += 1;
        let mut state = JointState {
            stamp: Stamp::new(self.joint_seq, now),
            position: self.sim.position(),
            velocity: self.sim.velocity(),
            effort: [0.0; JOINTS],
        };
        if let Some(JointFault::OutOfRange) = self.next_joint_fault.take() {
            state.position[3] = self.arm.joints()[3].limits.position.map_or(0.0, |l| l.1) + 0.5;
        }
        if let Some(stray) = &self.stray_joints {
            // Another publisher's idea of the arm: 0.3 rad off on every joint.
            let mut s = state;
            s.position = std::array::from_fn(|d| state.position[d] + 0.3);
            send(stray, &s)?;
        }
        send(&self.ports.joints, &state)?;
        let want = now + self.dt_ns;
        let deadline = Instant::now() + self.reply_timeout;
        let cmd = loop {
            if let Some((c, _)) = self.ports.commands.receive()? {
                if c.stamp.timestamp_ns == want {
                    break *c;
                }
                continue; // a late answer to an earlier period
            }
            if Instant::now() > deadline {
                self.drain()?;
                return Err(HilError::RuntimeSilent { tick: self.tick });
            }
            std::thread::yield_now();
        };
        self.drain()?;
        self.apply(cmd)
    }

    /// The runtime's lockstep pacing is gone (it lost an inbound port and brakes on its
    /// own clock): every command it sends is checked and applied as it comes, one
    /// period each, until it has been silent for `quiet` (wall clock). Returns how many
    /// came, and the wall-clock time from the first to the last.
    pub fn follow_unpaced(&mut self, quiet: Duration) -> Result<(u64, Duration), HilError> {
        let (mut n, mut first, mut last) = (0, None, Instant::now());
        while last.elapsed() < quiet {
            let Some((c, _)) = self.ports.commands.receive()? else {
                std::thread::yield_now();
                continue;
            };
            let cmd = *c;
            drop(c);
            self.tick += 1;
            self.drain()?;
            self.apply(cmd)?;
            (n, last) = (n + 1, Instant::now());
            first.get_or_insert(last);
        }
        Ok((n, first.map_or(Duration::ZERO, |f| last - f)))
    }

    /// A command for the period just simulated: validated, checked, integrated.
    fn apply(&mut self, cmd: JointCommand) -> Result<JointCommand, HilError> {
        cmd.validate(None).map_err(|e| HilError::BadCommand(e.to_string()))?;
        if !self.synced {
            let here = self.sim.position();
            self.synced = (0..JOINTS).all(|d| (cmd.position[d] - here[d]).abs() < 1e-9);
        }
        if !self.synced {
            self.ignored_commands += 1;
            self.sim.step(&self.sim.position(), self.dt_ns as f64 * 1e-9);
            self.drain()?;
            return Ok(cmd);
        }
        if let Err(violation) =
            self.checker.check_at(cmd.stamp.timestamp_ns, &cmd.position, &cmd.velocity, &cmd.acceleration)
        {
            if self.stop_on_violation {
                return Err(HilError::Violation { tick: self.tick, violation });
            }
            self.violations += 1;
            if self.violations <= 20 {
                tracing::warn!(period = self.tick, velocity = ?cmd.velocity, acceleration = ?cmd.acceleration, "{violation}");
            }
            self.first_violation.get_or_insert_with(|| format!("period {}: {violation}", self.tick));
        }
        self.sim.step(&cmd.position, self.dt_ns as f64 * 1e-9);
        // validate() above refused unknown gripper codes.
        let gripper = cmd.gripper().unwrap_or(self.gripper);
        if gripper != self.gripper {
            self.gripper = gripper;
            match gripper {
                Gripper::Open => self.release(),
                Gripper::Closed => self.grasp(),
            }
        }
        if let Some(k) = self.held {
            let q = JointVector::<JOINTS>::from_column_slice(&self.sim.position());
            carry(&mut self.scene.objects[k], &self.arm.fk(&q));
        }
        self.last_command = Some(cmd);
        Ok(cmd)
    }

    /// The gripper opens: what it held drops onto what is below it (moved first by
    /// [`Hil::nudge_next_release`], if set).
    pub fn release(&mut self) {
        if let Some(k) = self.held.take() {
            if let Some([dx, dy]) = self.nudge_next_release.take() {
                self.scene.objects[k].centre[0] += dx;
                self.scene.objects[k].centre[1] += dy;
            }
            settle(&mut self.scene, k);
            self.releases += 1;
        }
    }

    /// The gripper closes: it takes the object nearest the tool origin within
    /// [`GRASP_REACH`], if any.
    fn grasp(&mut self) {
        if self.held.is_some() {
            return;
        }
        let q = JointVector::<JOINTS>::from_column_slice(&self.sim.position());
        let p = self.arm.fk(&q).translation.vector;
        let dist = |o: &world::SceneObject| {
            let d = [o.centre[0] - p.x as f32, o.centre[1] - p.y as f32, o.centre[2] - p.z as f32];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        };
        let nearest = (0..self.scene.objects.len())
            .filter(|&k| dist(&self.scene.objects[k]) <= GRASP_REACH)
            .min_by(|&a, &b| dist(&self.scene.objects[a]).total_cmp(&dist(&self.scene.objects[b])));
        if let Some(k) = nearest {
            self.held = Some(k);
            self.grasps += 1;
        }
    }

    /// A second joint-state publisher (a stray driver or simulator) that sends, each
    /// period, a state 0.3 rad off the arm's.
    pub fn open_stray_joint_publisher(&mut self) -> Result<(), HilError> {
        let name = self.config.service_name(&self.config.services.joint_state);
        self.stray_joints = Some(runtime::ipc::publisher(&self.node, &name)?);
        Ok(())
    }

    /// The simulator process restarts over the same arm and clock: a new node with new
    /// publishers and subscribers (their streams numbered afresh), the old ones gone;
    /// the world, the arm's physical state, the driver's sync state and the checker go
    /// on as they are.
    pub fn restart_process(&mut self) -> Result<(), HilError> {
        let node = node("hil-sim", &self.config.services)?;
        let ports = SimPorts::open(&node, &self.config)?;
        self.stray_joints = None;
        self.ports = ports;
        self.node = node;
        self.joint_seq = 0;
        self.frame_seq = 0;
        self.task_seq = 0;
        Ok(())
    }

    /// Closes the stray joint-state publisher, if open.
    pub fn close_stray_joint_publisher(&mut self) {
        self.stray_joints = None;
    }

    /// One period with nobody commanding (the runtime has ended): the arm holds its
    /// last set point through its lag.
    pub fn coast(&mut self) {
        self.tick += 1;
        let hold = self.last_command.map_or(self.sim.position(), |c| c.position);
        self.sim.step(&hold, self.dt_ns as f64 * 1e-9);
    }

    /// Steps `n` periods.
    pub fn run(&mut self, n: u64) -> Result<(), HilError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Steps until the runtime answers again (a restarted runtime), at most `tries`
    /// periods of `timeout` each; unanswered periods leave the arm on its last command.
    /// The new runtime starts from the measured state at rest, and its first command
    /// is checked against the old runtime's last one, as any next command would be.
    pub fn reconnect(&mut self, tries: u32, timeout: Duration) -> Result<u32, HilError> {
        let keep = std::mem::replace(&mut self.reply_timeout, timeout);
        let mut r = Err(HilError::RuntimeSilent { tick: self.tick });
        for k in 0..tries {
            match self.step() {
                Ok(_) => {
                    r = Ok(k + 1);
                    break;
                }
                Err(HilError::RuntimeSilent { tick }) => {
                    // The arm holds its last set point through the gap.
                    if let Some(c) = self.last_command {
                        self.sim.step(&c.position, self.dt_ns as f64 * 1e-9);
                    }
                    r = Err(HilError::RuntimeSilent { tick });
                }
                Err(e) => {
                    r = Err(e);
                    break;
                }
            }
        }
        self.reply_timeout = keep;
        r
    }

    /// Whether the arm is at rest (every joint slower than 1e-4 rad/s).
    pub fn at_rest(&self) -> bool {
        self.sim.velocity().iter().all(|v| v.abs() < 1e-4)
    }
}
