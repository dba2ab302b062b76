//! The fault campaign (`hil-sim faults --out DIR`): each fault of the safety issue, in
//! lockstep over iceoryx2 against the runtime's cycles, injected while the arm carries
//! the target toward its goal. Per fault it records the final state (mode, latched
//! cause, at rest), the fault the runtime reported, the limit violations the
//! simulator's derivative checker saw, and the time from the fault to rest; it writes
//! `faults.json` and `faults.md` (a table).
//!
//! A fault "stops the arm" when the runtime must bring it to rest (a lost input, a
//! Ruckig failure, a stop, a restart); those must be at rest within the safe-stop
//! bound. The others (one bad frame, a stray publisher) must leave the task running
//! and end, like every fault, at rest or holding.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use runtime::FaultInjection;
use runtime::config::Config;
use serde::Serialize;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::dataset::RobotTask;
use shared::messages::{FaultCode, RuntimeMode};

use crate::closed_loop::{RuntimeThread, TrialSetup, lockstep_config, runtime_mode, trial_setup};
use crate::error::SimError;
use crate::hil::{FrameFault, Hil, HilError, JointFault};
use crate::robot_model::{MODEL_GROUPS, MODEL_SIDE};

/// Periods run after the fault before the final state is read (ms of simulated time):
/// time for the task to end, the arm's move out of the camera's view after its release
/// included (`repeat.clear_view`; 3 s before that move).
const AFTER: u64 = 5000;

/// One fault's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct FaultOutcome {
    /// The fault and its form ("frame-drop/burst").
    pub fault: String,
    /// Whether the runtime must bring the arm to rest for it.
    pub stops_the_arm: bool,
    /// The runtime's mode at the end (or what refused to start).
    pub final_mode: String,
    /// What the command envelope has latched at the end.
    pub latched: String,
    /// The last fault the runtime reported.
    pub reported: String,
    /// The runtime's counters at the end: brakes, samples from a publisher that does
    /// not own the service, rejected frames, bad joint states.
    pub counted: Counted,
    /// Whether the simulated arm is at rest at the end (every joint under 1e-4 rad/s).
    pub at_rest: bool,
    /// Commands that broke a limit, as the derivative checker sees them.
    pub violations: u64,
    /// The first of them.
    pub first_violation: Option<String>,
    /// From the fault to the arm at rest (s); `None` when it never came to rest.
    pub time_to_rest_s: Option<f64>,
    /// The safe-stop bound for these limits (s).
    pub bound_s: f64,
    /// Whether the outcome is what the issue asks: at rest or holding, no violation,
    /// and, for a fault that stops the arm, at rest within the bound.
    pub ok: bool,
}

/// The runtime's fault counters a campaign reports.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Counted {
    /// Times the command envelope braked.
    pub brakes: u64,
    /// Samples ignored (another publisher, or a re-synchronisation refused).
    pub ignored_samples: u64,
    /// Frames rejected.
    pub rejected_frames: u64,
    /// Joint states rejected or missed.
    pub bad_joint_states: u64,
}

/// What a fault's injection can reach.
pub(crate) struct Rig {
    pub(crate) config: Config,
    pub(crate) hil: Hil,
    pub(crate) runtime: Option<RuntimeThread>,
    pub(crate) inject: Arc<FaultInjection>,
    pub(crate) model: std::path::PathBuf,
}

pub(crate) type Inject = fn(&mut Rig) -> Result<(), HilError>;

/// The faults, each with its injection and whether it must stop the arm.
pub(crate) const FAULTS: [(&str, bool, Inject); 18] = [
    ("frame-drop/single", false, |r| drop_frames(r, 1)),
    ("frame-drop/burst", true, |r| drop_frames(r, 6)),
    ("frame-drop/sustained", true, |r| {
        r.hil.frames_stopped = true;
        Ok(())
    }),
    ("frame/late", false, |r| next_frame(r, FrameFault::Late)),
    ("frame/future-stamped", false, |r| next_frame(r, FrameFault::Future)),
    ("frame/duplicated", false, |r| next_frame(r, FrameFault::Duplicate)),
    ("frame/reordered", false, |r| next_frame(r, FrameFault::Reorder)),
    ("frame/nan-depth", false, |r| next_frame(r, FrameFault::NanDepth)),
    ("frame/empty-mask", false, |r| next_frame(r, FrameFault::EmptyMask)),
    ("frame/unknown-object-id", false, |r| next_frame(r, FrameFault::UnknownId)),
    ("ik/target-out-of-reach", true, |_| Ok(())),
    ("ruckig/failure-injected", true, |r| {
        r.inject.trajectory_fault();
        Ok(())
    }),
    ("joint-state/second-publisher", false, |r| r.hil.open_stray_joint_publisher()),
    ("joint-state/out-of-limit", false, |r| {
        r.hil.next_joint_fault = Some(JointFault::OutOfRange);
        Ok(())
    }),
    ("restart/runtime-while-moving", true, restart_runtime),
    ("restart/simulator-while-moving", true, restart_simulator),
    ("stop/sigint-while-moving", true, stop_runtime),
    ("artifact/corrupt", false, |_| Ok(())),
];

fn drop_frames(r: &mut Rig, frames: u64) -> Result<(), HilError> {
    r.hil.frames_stopped = true;
    let sent = r.hil.frames_sent;
    // Step through `frames` camera periods without a frame.
    let mut due = 0;
    while due < frames {
        r.hil.step()?;
        if r.hil.camera_due(r.hil.tick) {
            due += 1;
        }
    }
    r.hil.frames_stopped = false;
    debug_assert_eq!(r.hil.frames_sent, sent);
    Ok(())
}

fn next_frame(r: &mut Rig, f: FrameFault) -> Result<(), HilError> {
    r.hil.next_fault = Some(f);
    Ok(())
}

/// The stop flag (what SIGINT/SIGTERM set) while the arm moves: the runtime brakes to
/// rest and ends; the simulator steps until nobody answers.
fn stop_runtime(r: &mut Rig) -> Result<(), HilError> {
    if let Some(rt) = &r.runtime {
        rt.request_stop();
    }
    step_until_silent(&mut r.hil)?;
    if let Some(mut rt) = r.runtime.take() {
        let _ = rt.join();
    }
    Ok(())
}

pub(crate) fn step_until_silent(hil: &mut Hil) -> Result<(), HilError> {
    loop {
        match hil.step() {
            Ok(_) => {}
            Err(HilError::RuntimeSilent { .. }) => return Ok(()),
            Err(e) => return Err(e),
        }
    }
}

fn restart_runtime(r: &mut Rig) -> Result<(), HilError> {
    stop_runtime(r)?;
    let model = crate::robot_model::load_model(&r.model).map_err(|e| HilError::BadCommand(e.to_string()))?;
    r.runtime = Some(
        RuntimeThread::start_with(&r.config, model, r.inject.clone())
            .map_err(|e| HilError::BadCommand(e.to_string()))?,
    );
    r.hil.reconnect(50, Duration::from_millis(100))?;
    Ok(())
}

/// A new simulator process over the same physical arm, clock and checker.
fn restart_simulator(r: &mut Rig) -> Result<(), HilError> {
    r.hil.restart_process()
}

/// Runs every fault; `model` is the shipped artifact.
pub fn run_fault_campaign(model: &Path, out: &Path, prefix: &str) -> Result<Vec<FaultOutcome>, SimError> {
    std::fs::create_dir_all(out).map_err(|source| SimError::Io { path: out.into(), source })?;
    let mut outcomes = Vec::new();
    for (k, (name, stops, inject)) in FAULTS.iter().enumerate() {
        let config = lockstep_config(&format!("{prefix}-{k}"));
        let o = match *name {
            "artifact/corrupt" => corrupt_artifact(&config, model)?,
            _ => one_fault(&config, model, name, *stops, *inject)?,
        };
        tracing::info!(
            fault = %o.fault,
            mode = %o.final_mode,
            latched = %o.latched,
            rest_s = o.time_to_rest_s,
            violations = o.violations,
            ok = o.ok,
            "fault done"
        );
        outcomes.push(o);
    }
    let json = serde_json::to_string_pretty(&outcomes).map_err(SimError::Json)?;
    let path = out.join("faults.json");
    std::fs::write(&path, json).map_err(|source| SimError::Io { path: path.clone(), source })?;
    let path = out.join("faults.md");
    std::fs::write(&path, table(&outcomes)).map_err(|source| SimError::Io { path: path.clone(), source })?;
    Ok(outcomes)
}

/// The outcomes as a Markdown table.
fn table(outcomes: &[FaultOutcome]) -> String {
    let mut s = String::from(
        "| fault | stops the arm | final mode | latched | reported | brakes / ignored / rejected frames / bad joint states | at rest | violations | time to rest (s) | bound (s) | ok |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for o in outcomes {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} / {} / {} / {} | {} | {} | {} | {:.3} | {} |\n",
            o.fault,
            if o.stops_the_arm { "yes" } else { "no" },
            o.final_mode,
            o.latched,
            o.reported,
            o.counted.brakes,
            o.counted.ignored_samples,
            o.counted.rejected_frames,
            o.counted.bad_joint_states,
            o.at_rest,
            o.violations,
            o.time_to_rest_s.map_or("never".into(), |t| format!("{t:.3}")),
            o.bound_s,
            if o.ok { "yes" } else { "NO" }
        );
    }
    s
}

fn setup(config: &Config) -> Result<TrialSetup, SimError> {
    let arm = config.arm().map_err(SimError::Config)?;
    trial_setup(&arm, RobotTask::In, 5002, 0).map_err(|e| SimError::Trial(e.to_string()))
}

/// The shipped model with a pose regressor that always answers 2.5 m in front of the
/// robot, far beyond the arm's reach.
fn far_model(model: &Path) -> Result<runtime_core::Model<MODEL_SIDE, MODEL_GROUPS>, SimError> {
    let bytes = std::fs::read(model).map_err(|source| SimError::Io { path: model.into(), source })?;
    let view = Artifact::decode(&bytes).map_err(|e| SimError::Trial(e.to_string()))?;
    let mut owned = OwnedArtifact::from_view(&view);
    let pose = owned.pose.as_mut().ok_or_else(|| SimError::Trial("the model has no pose regressor".into()))?;
    pose.out_mean = [2.5, 0.0, 0.8, 0.0, std::f32::consts::FRAC_PI_2, 0.0];
    pose.out_std = [1e-6; 6];
    let bytes = owned.view().encode_to_vec().map_err(|e| SimError::Trial(e.to_string()))?;
    let view = Artifact::decode(&bytes).map_err(|e| SimError::Trial(e.to_string()))?;
    runtime_core::Model::load(&view, runtime_core::Isa::detect()).map_err(|e| SimError::Trial(e.to_string()))
}

/// A task under way: the world reset, the task requested, the arm repeating and 0.2 s
/// into its motion.
fn under_way(hil: &mut Hil, s: &TrialSetup) -> Result<(), HilError> {
    hil.reset_world(s.scene.clone(), s.q0)?;
    hil.held = Some(s.target);
    hil.run(150)?;
    hil.request(&s.instruction)?;
    for _ in 0..400 {
        hil.step()?;
        if runtime_mode(hil) == Some(RuntimeMode::Repeating) {
            break;
        }
    }
    hil.run(200)
}

/// The first period at rest over the `AFTER` periods that follow (the arm coasting on
/// its last command when no runtime is left).
fn first_rest(r: &mut Rig) -> Result<Option<u64>, HilError> {
    let mut rest_at = r.hil.at_rest().then_some(r.hil.tick);
    let alive = r.runtime.is_some();
    for _ in 0..AFTER {
        if alive {
            r.hil.step()?;
        } else {
            r.hil.coast();
        }
        if r.hil.at_rest() {
            rest_at.get_or_insert(r.hil.tick);
        }
    }
    Ok(rest_at)
}

fn one_fault(config: &Config, model: &Path, name: &str, stops: bool, inject: Inject) -> Result<FaultOutcome, SimError> {
    let m = if name == "ik/target-out-of-reach" { far_model(model)? } else { crate::robot_model::load_model(model)? };
    let injection = Arc::new(FaultInjection::new());
    let runtime = RuntimeThread::start_with(config, m, injection.clone())?;
    let s = setup(config)?;
    let mut hil = Hil::new(config, s.scene.clone(), s.q0)?;
    hil.stop_on_violation = false;
    hil.reply_timeout = Duration::from_millis(500);
    let mut rig = Rig { config: config.clone(), hil, runtime: Some(runtime), inject: injection, model: model.into() };
    let bound = config.safe_stop_bound(rig.hil.arm(), 0.05);
    let r = &mut rig;
    under_way(&mut r.hil, &s)?;
    // Counted from the last valid frame before the fault (the safe-stop definition's
    // origin; for a fault that is not about frames, slightly before the fault).
    let origin = r.hil.frame_ticks.back().copied().unwrap_or(r.hil.tick);
    inject(r)?;
    // The first rest after the fault: a fault that stops the arm must reach it within
    // the bound (the task may resume afterwards, as when frames return).
    let rest_at = first_rest(r)?;
    let st = r.hil.status;
    let at_rest = r.hil.at_rest();
    if let Some(mut rt) = r.runtime.take() {
        rt.request_stop();
        // The stop brakes; the simulator steps until the runtime has ended.
        step_until_silent(&mut r.hil)?;
        let _ = rt.join();
    }
    let time_to_rest_s = rest_at.map(|t| t.saturating_sub(origin) as f64 * 1e-3);
    let mode = st.and_then(|s| s.mode()).map_or("none".into(), |m| m.word().to_string());
    let holding = matches!(st.and_then(|s| s.mode()), Some(RuntimeMode::Holding));
    let violations = r.hil.violations;
    let ok = (at_rest || holding) && violations == 0 && (!stops || time_to_rest_s.is_some_and(|t| t <= bound));
    Ok(FaultOutcome {
        fault: name.into(),
        stops_the_arm: stops,
        final_mode: mode,
        latched: st.and_then(|s| s.latched()).map_or("none".into(), |f| f.word().to_string()),
        reported: st.and_then(|s| s.last_fault()).map_or(FaultCode::None.word().into(), |f| f.word().to_string()),
        counted: st.map_or(Counted::default(), |s| Counted {
            brakes: s.faults.brakes,
            ignored_samples: s.faults.ignored_samples,
            rejected_frames: s.faults.rejected_frames,
            bad_joint_states: s.faults.bad_joint_states,
        }),
        at_rest,
        violations,
        first_violation: r.hil.first_violation.clone(),
        time_to_rest_s,
        bound_s: bound,
        ok,
    })
}

/// A corrupt artifact: the loader the runtime binary uses refuses it by name, so no
/// runtime starts and no service is opened.
fn corrupt_artifact(config: &Config, model: &Path) -> Result<FaultOutcome, SimError> {
    let mut bytes = std::fs::read(model).map_err(|source| SimError::Io { path: model.into(), source })?;
    let k = bytes.len() / 2;
    bytes[k] ^= 0x5a;
    let refused = match Artifact::decode(&bytes) {
        Err(e) => e.to_string(),
        Ok(_) => String::new(),
    };
    let bound = config.safe_stop_bound(&config.arm().map_err(SimError::Config)?, 0.05);
    Ok(FaultOutcome {
        fault: "artifact/corrupt".into(),
        stops_the_arm: false,
        final_mode: if refused.is_empty() { "started".into() } else { format!("refused: {refused}") },
        latched: "none".into(),
        reported: "none".into(),
        counted: Counted::default(),
        at_rest: true,
        violations: 0,
        first_violation: None,
        time_to_rest_s: None,
        bound_s: bound,
        ok: !refused.is_empty(),
    })
}
