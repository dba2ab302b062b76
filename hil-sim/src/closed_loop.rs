//! Explain-n-repeat over iceoryx2 against a running runtime: a trial's world is set up
//! (the arm holding the target), the camera streams it, the task request goes out as
//! text, the runtime regresses the goal, drives the arm, opens the gripper, judges from
//! what it sees whether the relation holds and, if not, regrasps and tries again
//! (`runtime::attempt`); the labeller says after every release whether the task's
//! relation truly holds, so the runtime's self-judgement can be scored. Also: starting
//! the runtime's lockstep cycles on a thread of this process (the demo and the tests;
//! the `runtime` binary runs the same code).

use shared::messages::JOINTS;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use kinematics::{Arm, IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus};
use runtime::Timings;
use runtime::config::{ClockMode, Config};
use runtime::driver;
use runtime::{FaultInjection, Recorder};
use runtime_core::Model;
use shared::Relation;
use shared::dataset::RobotTask;

use crate::error::SimError;
use shared::messages::{FaultCode, RuntimeMode, TaskOutcome};

use crate::hil::{Hil, HilError};
use crate::ik_arm::Q_NOMINAL;
use crate::robot_model::{MODEL_GROUPS, MODEL_SIDE};
use crate::trial::Trial;
use world::holding_pose;
use world::{Domain, Scene};
use world::{LabelConfig, Labeller};

/// A trial's world: the scene, the instruction, the arm holding the target.
#[derive(Clone, Debug)]
pub struct TrialSetup {
    /// The scene (target id 1, referent id 2).
    pub scene: Scene,
    /// The instruction a user would give.
    pub instruction: String,
    /// The arm posture holding the target.
    pub q0: [f64; JOINTS],
    /// Index of the target in `scene.objects`.
    pub target: usize,
}

/// The starting world of trial `stream` of `task`; `Err` if the holding pose is out of
/// reach.
pub fn trial_setup(arm: &Arm<JOINTS>, task: RobotTask, stream: u64, seed: u64) -> Result<TrialSetup, SimError> {
    let (scene, instruction) = world::robot_trial_scene(task, stream, seed);
    let target = scene.objects.iter().position(|o| o.id == 1).ok_or(SimError::Trial("no target".into()))?;
    let mut ik = IkSolver::new(arm, IkSettings::default());
    let q_nominal = JointVector::<JOINTS>::from_column_slice(&Q_NOMINAL);
    let grasp = ik.reach(arm, &q_nominal, &holding_pose(&scene.objects[target]), &ReachSettings::default());
    if grasp.status != ReachStatus::Reached {
        return Err(SimError::Trial(format!("the target's holding pose is out of reach ({})", grasp.status.name())));
    }
    Ok(TrialSetup { scene, instruction, q0: std::array::from_fn(|d| grasp.q[d]), target })
}

/// A lockstep configuration on services under `prefix` (tests use a unique one).
pub fn lockstep_config(prefix: &str) -> Config {
    let mut c = Config { clock: ClockMode::Lockstep, ..Config::default() };
    c.services.prefix = prefix.into();
    c.realtime.lock_memory = false;
    c
}

/// A recorder of the runtime's cycles to `file` (MCAP), for a run of the artifact at
/// `artifact` (`config.model.artifact` is set to it: the recording names it).
pub fn recorder(
    config: &mut Config,
    artifact: &std::path::Path,
    model: &Model<MODEL_SIDE, MODEL_GROUPS>,
    file: &std::path::Path,
) -> Result<Arc<Recorder>, SimError> {
    config.model.artifact = artifact.to_path_buf();
    let bytes = std::fs::read(artifact).map_err(SimError::io(artifact))?;
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(SimError::io(dir))?;
    }
    let options = runtime::RecordOptions {
        mcap: Some(file.to_path_buf()),
        live: None,
        metadata: runtime::replay_metadata(config, &bytes, model.isa()),
        arm: config.arm().ok(),
        groups: MODEL_GROUPS,
    };
    let r = Recorder::start::<MODEL_SIDE>(options).map_err(|e| SimError::Runtime(e.to_string()))?;
    Ok(Arc::new(r))
}

/// The runtime's cycles on a thread of this process, over the same IPC as the binary.
pub struct RuntimeThread {
    stop: Arc<AtomicBool>,
    handle: Option<std::thread::JoinHandle<Result<Timings, SimError>>>,
}

impl RuntimeThread {
    /// Starts the runtime on `model` with `config`; returns once its ports are open.
    pub fn start(config: &Config, model: Model<MODEL_SIDE, MODEL_GROUPS>) -> Result<RuntimeThread, SimError> {
        RuntimeThread::start_with(config, model, Arc::new(FaultInjection::new()))
    }

    /// [`RuntimeThread::start`] with faults a caller can inject while it runs.
    pub fn start_with(
        config: &Config,
        model: Model<MODEL_SIDE, MODEL_GROUPS>,
        inject: Arc<FaultInjection>,
    ) -> Result<RuntimeThread, SimError> {
        RuntimeThread::start_recorded(config, model, inject, None)
    }

    /// [`RuntimeThread::start_with`], its cycles recorded by `record` (finish it after
    /// [`RuntimeThread::join`]).
    pub fn start_recorded(
        config: &Config,
        model: Model<MODEL_SIDE, MODEL_GROUPS>,
        inject: Arc<FaultInjection>,
        record: Option<Arc<Recorder>>,
    ) -> Result<RuntimeThread, SimError> {
        let stop = Arc::new(AtomicBool::new(false));
        let ready = Arc::new(AtomicBool::new(false));
        let (c, s, r) = (config.clone(), stop.clone(), ready.clone());
        let handle = std::thread::Builder::new()
            .name("runtime".into())
            .spawn(move || {
                let signal = || r.store(true, Ordering::Release);
                let hooks = driver::Hooks {
                    ready: &signal,
                    steady: &|| {},
                    stopping: &|| {},
                    inject: Some(&inject),
                    record: record.as_deref().map(Recorder::tap),
                };
                let out = driver::run::<MODEL_SIDE, MODEL_GROUPS>(&c, model, &s, &hooks).map_err(SimError::Run);
                r.store(true, Ordering::Release);
                out
            })
            .map_err(|e| SimError::Runtime(format!("spawning the runtime thread: {e}")))?;
        while !ready.load(Ordering::Acquire) {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        let mut t = RuntimeThread { stop, handle: Some(handle) };
        if t.handle.as_ref().is_some_and(|h| h.is_finished()) {
            return Err(t
                .stop_and_join()
                .err()
                .unwrap_or_else(|| SimError::Runtime("the runtime stopped at start-up".into())));
        }
        Ok(t)
    }

    /// Asks the cycles to stop (what SIGINT/SIGTERM do to the binary): the runtime
    /// brakes the arm to rest first, so in lockstep the simulator must go on stepping.
    pub fn request_stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    /// Waits for the cycles to end and returns what they measured.
    pub fn join(&mut self) -> Result<Timings, SimError> {
        match self.handle.take() {
            Some(h) => h.join().map_err(|_| SimError::Panicked("runtime"))?,
            None => Err(SimError::Runtime("already stopped".into())),
        }
    }

    /// Stops the cycles and returns what they measured.
    pub fn stop_and_join(&mut self) -> Result<Timings, SimError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.handle.take() {
            Some(h) => h.join().map_err(|_| SimError::Panicked("runtime"))?,
            None => Err(SimError::Runtime("already stopped".into())),
        }
    }
}

impl Drop for RuntimeThread {
    fn drop(&mut self) {
        if self.handle.is_some() {
            let _ = self.stop_and_join();
        }
    }
}

/// The mode the last status reported.
pub fn runtime_mode(hil: &Hil) -> Option<RuntimeMode> {
    hil.status.and_then(|s| s.mode())
}

/// Whether `relation` truly holds between the trial's target and referent now (the
/// labeller on the simulated world), and the label it finds.
fn truth(hil: &Hil, setup: &TrialSetup, relation: Relation) -> Result<(bool, Option<Relation>), HilError> {
    let r =
        hil.scene.objects.iter().position(|o| o.id == 2).ok_or_else(|| HilError::BadCommand("no referent".into()))?;
    let labels = Labeller::new(&LabelConfig::default(), Domain::Robot)
        .label(&hil.scene.objects[setup.target], &hil.scene.objects[r]);
    let label = labels.get(relation.group());
    Ok((label == Some(relation), label))
}

/// Steps until the arm has been at rest for 50 ms (at most 2 s).
fn settle_arm(hil: &mut Hil) -> Result<(), HilError> {
    let mut still = 0;
    for _ in 0..2000 {
        still = if hil.at_rest() { still + 1 } else { 0 };
        if still >= 50 {
            break;
        }
        hil.step()?;
    }
    Ok(())
}

impl Trial {
    /// What the runtime's last status says of the trial that began at `start_tick`.
    fn read_runtime(&mut self, hil: &Hil, start_tick: u64) {
        let status = hil.status;
        self.attempts = status.map_or(0, |s| s.task_attempts);
        self.outcome = status.and_then(|s| s.task_outcome()).map_or("none", |o| o.word()).into();
        self.self_judged = match status.and_then(|s| s.task_outcome()) {
            Some(TaskOutcome::Holds) => Some(true),
            Some(TaskOutcome::Failed) => Some(false),
            _ => None,
        };
        self.seconds = (hil.tick - start_tick) as f64 / 1000.0;
        self.commands = hil.checker.checked();
        let fault = status.and_then(|s| s.last_fault()).unwrap_or(FaultCode::None);
        self.control = format!("{}; last fault {}", runtime_mode(hil).map_or("?", |m| m.word()), fault.word());
    }
}

/// Repeats `task` (its goal relation) from `setup` with the runtime on the other end of `hil`'s IPC,
/// until the runtime says the task has ended (or `max_seconds` of simulated time after
/// the request).
pub fn repeat_over_ipc(
    hil: &mut Hil,
    setup: &TrialSetup,
    task: RobotTask,
    stream: u64,
    max_seconds: f64,
) -> Result<Trial, HilError> {
    let relation = task.goal();
    // The nudge is for this task's first placing: the warm-up below may already see a
    // release (the runtime's last command of the previous trial had the gripper open).
    let nudge = hil.nudge_next_release.take();
    hil.reset_world(setup.scene.clone(), setup.q0)?;
    hil.held = Some(setup.target);
    // A few frames of the new world first, so the runtime has it in view.
    hil.run(150)?;
    hil.nudge_next_release = nudge;
    let rejected_before = hil.status.map_or(0, |s| s.faults.rejected_tasks);
    hil.request(&setup.instruction)?;
    let start_tick = hil.tick;
    let max_ticks = (max_seconds * 1000.0) as u64;
    let mut out = Trial::new(task, stream);
    let mut moved = false;
    let mut started = false;
    let mut releases = hil.releases;
    while hil.tick - start_tick < max_ticks {
        hil.step()?;
        moved |= runtime_mode(hil) == Some(RuntimeMode::Repeating);
        if hil.status.is_some_and(|s| s.faults.rejected_tasks > rejected_before) {
            let why = hil.refusal_of_last_request(200)?.unwrap_or_else(|| "no reason came".into());
            out.failure = Some(format!("the runtime refused the task request: {why}"));
            break;
        }
        if hil.releases != releases {
            releases = hil.releases;
            out.truth_after_release.push(truth(hil, setup, relation)?.0);
        }
        let outcome = hil.status.and_then(|s| s.task_outcome());
        started |= outcome == Some(TaskOutcome::Running);
        if started && outcome.is_some_and(|o| o != TaskOutcome::Running) {
            // Ended: let the arm come to rest (at most 2 s) before the world is judged.
            settle_arm(hil)?;
            break;
        }
    }
    out.read_runtime(hil, start_tick);
    if out.failure.is_some() {
        return Ok(out);
    }
    if !moved {
        out.failure = Some("the arm never started repeating".into());
        return Ok(out);
    }
    out.judge_world(hil, setup, relation)?;
    Ok(out)
}

impl Trial {
    /// The world's verdict at the end: whatever the arm still holds comes down where it
    /// is, and the labeller says whether the relation holds.
    fn judge_world(&mut self, hil: &mut Hil, setup: &TrialSetup, relation: Relation) -> Result<(), HilError> {
        hil.release();
        let (holds, label) = truth(hil, setup, relation)?;
        self.success = holds;
        self.first_try = self.truth_after_release.first().copied().unwrap_or(holds);
        if !self.success {
            self.failure = Some(format!(
                "after {} attempt(s) the {} relation is {:?} (the runtime says {})",
                self.attempts,
                relation.group().word(),
                label.map(Relation::name),
                self.outcome
            ));
        }
        Ok(())
    }
}

/// Every trial, and the success rate per task.
pub(crate) type TrialsAndRates = (Vec<Trial>, Vec<(RobotTask, f64)>);

/// `trials` seeded trials of each task (streams 5000 + 100 * task + trial, unseen by
/// the demo sets) through the runtime on the other end of `hil`; returns them and the
/// success rate per task. `miss_by` (m): each trial's first release is moved that far,
/// trial k toward k x 45 degrees, so it misses.
pub fn run_trials(
    hil: &mut Hil,
    trials: usize,
    seed: u64,
    miss_by: Option<f32>,
    mut progress: impl FnMut(&Trial),
) -> Result<TrialsAndRates, SimError> {
    let arm = hil.arm().clone();
    let mut all = Vec::new();
    let mut rates = Vec::new();
    for (ti, &task) in RobotTask::ALL.iter().enumerate() {
        let mut ok = 0;
        for t in 0..trials {
            let stream = 5000 + 100 * ti as u64 + t as u64;
            if let Some(m) = miss_by {
                let a = std::f32::consts::FRAC_PI_4 * t as f32;
                hil.nudge_next_release = Some([m * a.cos(), m * a.sin()]);
            }
            let trial = match trial_setup(&arm, task, stream, seed) {
                Ok(setup) => repeat_over_ipc(hil, &setup, task, stream, 40.0)?,
                Err(why) => Trial { failure: Some(why.to_string()), ..Trial::new(task, stream) },
            };
            ok += usize::from(trial.success);
            progress(&trial);
            all.push(trial);
        }
        rates.push((task, ok as f64 / trials.max(1) as f64));
    }
    Ok((all, rates))
}
