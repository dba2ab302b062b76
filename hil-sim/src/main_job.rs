//! The main job, `hil-sim demo`: explain-n-repeat in the simulator with the trained
//! robot model the repository ships (`results/models/robot-full.xnr`, made by the
//! project's trainer with `scripts/train-cpu.sh` and `scripts/eval-all.sh`).
//!
//! Per robot task: the instruction through the grammar; one unseen demonstration played
//! through the runtime's perception, its explanation streamed (who moves when, the plan
//! steps) beside the ground truth; then seeded trials of repeating the task on fresh
//! scenes (goal pose regressed, QP IK + Ruckig driving the simulated arm, success by
//! the labeller), a timing table and `report.json`. Over iceoryx2 in lockstep: the
//! runtime's cycles (the code the `runtime` binary runs) on a thread of this process,
//! the simulator on another, talking only through the shared-memory services.

use std::path::PathBuf;

use serde_json::json;
use shared::Instruction;

use crate::closed_loop::{RuntimeThread, lockstep_config, run_trials, trial_setup};
use crate::error::SimError;
use crate::hil::Hil;
use crate::robot_model::load_model;
use crate::robot_model::{ModelError, ModelFault};
use canvas::Canvas;
use runtime::config::PerceptionSource;
use shared::dataset::RobotTask;
use shared::dataset::SetKind;
use world::{Domain, Scene};
use world::{SetOptions, record_one};

/// The robot tasks of the paper, with the index of the first test demo of each in the
/// robot set (20 training demos come first); their words are the world's
/// ([`world::robot_instruction`]).
pub(crate) const ROBOT_TASKS: [(RobotTask, usize); 3] =
    [(RobotTask::On, 20), (RobotTask::Facing, 50), (RobotTask::In, 80)];

/// Command-line options of `demo`.
#[derive(Debug, Clone)]
pub struct MainJobOptions {
    /// Where plots and `report.json` go.
    pub out: PathBuf,
    /// The robot model.
    pub model: PathBuf,
    /// Repeat trials per task.
    pub trials: usize,
    /// Records the runtime's whole run to this MCAP file.
    pub record: Option<PathBuf>,
}

/// Runs the demo.
pub fn run_main_job(o: &MainJobOptions) -> Result<(), SimError> {
    std::fs::create_dir_all(&o.out).map_err(SimError::io(&o.out))?;
    let started = std::time::Instant::now();
    println!("explain-n-repeat in the simulator: runtime and simulator over iceoryx2, lockstep");
    describe_model(&o.model)?;
    // The default source's run is the report's top level (recorded, timed); the other
    // source's runs the same stages after it and is reported beside it.
    let default = runtime::config::PerceptionConfig::default().source;
    let run = run_source(o, default, o.record.as_ref())?;
    let mut by_source = serde_json::Map::new();
    by_source.insert(default.word().into(), run.summary_json());
    let (tasks, trials, rates, status, timings) = (run.tasks, run.trials, run.rates, run.status, run.timings);
    let summary = crate::trial::RepeatSummary::of(&trials);
    let success = print_success(&trials, &rates, &summary);
    let (perception, control) = (timings.perception.summary(), timings.control.summary());
    print_timings(perception, control);
    write_timing_log(&timings, &o.out.join("timings.hlog"), started.elapsed())?;
    let detection = detect_on_demos(o)?;
    let other = other_source(default);
    println!("\n[4/4] the explain and repeat stages again with perception.source = \"{}\"", other.word());
    let run = run_source(o, other, None)?;
    run.print_short();
    by_source.insert(other.word().into(), run.summary_json());
    let report = json!({
        "complete": true,
        "transport": "iceoryx2, lockstep",
        "model": o.model.display().to_string(),
        "tasks": tasks,
        "success": success,
        "repeat": summary,
        "self_judgement_agreement": summary.agreement(),
        "trials": trials,
        "runtime_status": status_json(status.as_ref()),
        "perception_source": default.word(),
        "by_source": by_source,
        "detection": detection,
        "timing": {"perception_cycle_ns": perception, "control_cycle_ns": control},
    });
    let path = o.out.join("report.json");
    let text = serde_json::to_string_pretty(&report)?;
    std::fs::write(&path, text + "\n").map_err(SimError::io(&path))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Stage 1: the robot model, refused before anything starts if it is bad, described.
fn describe_model(model: &std::path::Path) -> Result<(), SimError> {
    println!("\n[1/4] the robot model: {}", model.display());
    // A bad artifact is refused before anything starts.
    load_model(model)?;
    let bytes = std::fs::read(model).map_err(SimError::io(model))?;
    let fault = |e| SimError::Model(ModelError { path: model.into(), fault: ModelFault::Artifact(e) });
    let art = shared::artifact::Artifact::decode(&bytes).map_err(fault)?;
    println!(
        "  profile {}, ablation {}, {} epochs, seed {}, source {}; groups {:?}; held-out accuracy {:?}",
        art.meta.profile,
        art.meta.ablation.name(),
        art.meta.epochs,
        art.meta.seed,
        art.meta.source_revision,
        art.vocabulary.groups.iter().map(|g| g.word()).collect::<Vec<_>>(),
        art.quality.group_accuracy.as_slice()
    );
    Ok(())
}

/// Each task's success after retries and first try, and the self-judgement agreement.
fn print_success(
    trials: &[crate::trial::Trial],
    rates: &[(RobotTask, f64)],
    summary: &crate::trial::RepeatSummary,
) -> serde_json::Map<String, serde_json::Value> {
    let mut success = serde_json::Map::new();
    for ((task, rate), r) in rates.iter().zip(&summary.tasks) {
        let failures: Vec<String> =
            trials.iter().filter(|t| t.task == *task && !t.success).filter_map(|t| t.failure.clone()).collect();
        println!(
            "  {task:<7} success {rate:.2} after retries, {:.2} first try, {:.2} attempts a trial{}",
            r.first_try,
            r.mean_attempts,
            if failures.is_empty() { String::new() } else { format!("; failures: {failures:?}") }
        );
        success.insert(task.word().into(), json!(rate));
    }
    println!(
        "  self-judgement: the runtime's own verdict after a release agreed with the simulator's on {} of {} releases ({:.2})",
        summary.agreed,
        summary.judgements,
        summary.agreement()
    );
    success
}

/// The cycles' run times as the report prints them.
fn print_timings(perception: runtime::Summary, control: runtime::Summary) {
    println!("\n  timing (this machine, lockstep: run time of each cycle, wall clock):");
    for (name, v) in
        [("perception cycle (64x64, 2-3 objects)", perception), ("control cycle (IK + Ruckig + IPC)", control)]
    {
        println!(
            "  {name:<38} median {:>8.1} us  p99 {:>8.1} us  p99.9 {:>8.1} us  max {:>8.1} us  ({} cycles)",
            v.median as f64 / 1e3,
            v.p99 as f64 / 1e3,
            v.p999 as f64 / 1e3,
            v.max as f64 / 1e3,
            v.count
        );
    }
}

/// Every cycle's run time as an HdrHistogram interval log.
fn write_timing_log(
    timings: &runtime::Timings,
    hlog: &std::path::Path,
    run: std::time::Duration,
) -> Result<(), SimError> {
    let mut file = std::fs::File::create(hlog).map_err(SimError::io(hlog))?;
    timings.write_log(&mut file, run).map_err(SimError::io(hlog))?;
    println!("  every cycle's run time as an HdrHistogram interval log: {}", hlog.display());
    println!(
        "  real-time figures (start jitter, overruns, frame-to-command latency): `cargo bench -p hil-sim --bench realtime`, docs/closed-loop.md"
    );
    Ok(())
}

/// The other perception source.
fn other_source(s: PerceptionSource) -> PerceptionSource {
    match s {
        PerceptionSource::Given => PerceptionSource::Segmenter,
        PerceptionSource::Segmenter => PerceptionSource::Given,
    }
}

/// What the explain and repeat stages gave under one perception source.
struct SourceRun {
    source: PerceptionSource,
    tasks: serde_json::Map<String, serde_json::Value>,
    trials: Vec<crate::trial::Trial>,
    rates: Vec<(RobotTask, f64)>,
    status: Option<shared::messages::RuntimeStatus>,
    /// Frames of the repeat stage whose exact instance image the border cuts.
    truth_cut_frames: u64,
    timings: runtime::Timings,
}

impl SourceRun {
    /// Plans (whether each agrees, and the plan itself), success rates and the
    /// runtime's counts, as `report.json`'s `by_source` holds them.
    fn summary_json(&self) -> serde_json::Value {
        let plans: serde_json::Map<_, _> =
            self.tasks.iter().map(|(k, v)| (k.clone(), v["plan_agrees"].clone())).collect();
        let explained: serde_json::Map<_, _> =
            self.tasks.iter().map(|(k, v)| (k.clone(), v["explained_plan"].clone())).collect();
        let success: serde_json::Map<_, _> = self.rates.iter().map(|(t, r)| (t.word().to_string(), json!(r))).collect();
        let summary = crate::trial::RepeatSummary::of(&self.trials);
        json!({"source": self.source.word(), "plan_agrees": plans, "explained_plan": explained, "success": success,
               "self_judgement_agreement": summary.agreement(),
               "perception_cycle_ns": self.timings.perception.summary(),
               "truth_cut_frames": self.truth_cut_frames,
               "runtime_status": status_json(self.status.as_ref())})
    }

    /// One line per task.
    fn print_short(&self) {
        let summary = crate::trial::RepeatSummary::of(&self.trials);
        for ((task, rate), r) in self.rates.iter().zip(&summary.tasks) {
            let agrees = self.tasks.get(task.word()).map(|t| t["plan_agrees"] == true).unwrap_or(false);
            println!(
                "  {task:<7} explained plan {}; repeat success {rate:.2} after retries, {:.2} first try",
                if agrees { "agrees" } else { "DIFFERS" },
                r.first_try
            );
        }
        if let Some(s) = &self.status {
            println!(
                "  runtime: {} of {} frames refused, {} task requests refused; {} repeat frames had an object cut by the image border",
                s.faults.rejected_frames, s.perception_cycles, s.faults.rejected_tasks, self.truth_cut_frames
            );
        }
    }
}

/// The runtime's counts as the reports give them (`report.json`, `hil-sim run --report`).
pub fn status_json(status: Option<&shared::messages::RuntimeStatus>) -> serde_json::Value {
    status.map_or(serde_json::Value::Null, |s| {
        json!({"control_cycles": s.control_cycles, "perception_cycles": s.perception_cycles,
            "rejected_frames": s.faults.rejected_frames, "rejected_tasks": s.faults.rejected_tasks,
            "unreachable_goals": s.faults.unreachable_goals, "frame_timeouts": s.faults.frame_timeouts})
    })
}

/// The explain and repeat stages on a runtime whose perception reads `source`.
/// Ten of a demo's frames side by side (moving ones marked), as a PNG.
fn save_strip(frames: &[shared::dataset::Frame], path: &std::path::Path) -> Result<(), SimError> {
    let mut canvas = Canvas::new(64 * 10, 64, [0, 0, 0]);
    for (k, t) in (0..frames.len()).step_by(frames.len().div_ceil(10)).enumerate() {
        canvas.blit(&frames[t].image, k * 64, 0, frames[t].moving != 0);
    }
    Ok(canvas.save(path)?)
}

/// A demo's ground-truth plan as the lines the main job prints.
fn truth_lines(info: &shared::dataset::DemoInfo) -> Vec<String> {
    info.plan
        .iter()
        .map(|p| {
            format!(
                "t={:.1}s {}|{} {} -> {}",
                p.frame as f64 / 10.0,
                p.target,
                p.referent,
                p.from.map_or("?", |r| r.name()),
                p.to.name()
            )
        })
        .collect()
}

/// Plays the queued demo frames to the runtime (then one camera period more, for the
/// last frame's explanation); the frames on which it saw the task's pair move.
fn stream_demo(hil: &mut Hil, is_task_pair: &dyn Fn(u8, u8) -> bool) -> Result<Vec<usize>, SimError> {
    let mut moving_frames = Vec::new();
    let mut seen = hil.explanations;
    // Every queued frame, then one camera period more for the last one's explanation.
    let mut tail = 34;
    while hil.playing() > 0 || tail > 0 {
        if hil.playing() == 0 {
            tail -= 1;
        }
        hil.step()?;
        if hil.explanations != seen {
            seen = hil.explanations;
            let e = hil.explanation.ok_or(SimError::Runtime("the runtime sent no explanation".into()))?;
            if e.pairs().iter().any(|p| is_task_pair(p.target, p.referent) && p.moving == 1) {
                moving_frames.push((e.frame_sequence - 1) as usize);
            }
        }
    }
    Ok(moving_frames)
}

/// The explained plan's steps on the task's pair, as the report prints them.
fn explained_lines(
    e: &shared::messages::Explanation,
    info: &shared::dataset::DemoInfo,
    is_task_pair: &dyn Fn(u8, u8) -> bool,
) -> Vec<String> {
    e.plan()
        .iter()
        .filter(|s| is_task_pair(s.target, s.referent))
        .map(|s| {
            format!(
                "t={:.1}s {}|{} {} -> {}",
                (s.frame_sequence - 1) as f64 / 10.0,
                info.target,
                info.referent,
                shared::Relation::from_code(s.from).map_or("?", |f| f.name()),
                shared::Relation::from_code(s.to).map_or("?", |f| f.name())
            )
        })
        .collect()
}

/// When the target moved, as the runtime saw it.
fn movement_span(target: u8, moving_frames: &[usize]) -> String {
    match (moving_frames.first(), moving_frames.last()) {
        (Some(a), Some(b)) => {
            format!("object {} moves from {:.1} s to {:.1} s", target, *a as f64 / 10.0, *b as f64 / 10.0)
        }
        _ => "no movement detected".into(),
    }
}

/// Streams robot test demo `index` of task `key` to the runtime through `hil` and reads
/// back its live explanation: the plan steps beside the ground truth, whether they
/// agree, when the object moves; printed unless `quiet`.
fn explain_task(
    o: &MainJobOptions,
    hil: &mut Hil,
    first: &crate::closed_loop::TrialSetup,
    (key, index): (RobotTask, usize),
    source: PerceptionSource,
    quiet: bool,
) -> Result<serde_json::Value, SimError> {
    let text = world::robot_instruction(key);
    let parsed = Instruction::parse(text).map_err(|e| SimError::Trial(format!("{text:?}: {e}")))?;
    let want: Vec<&str> = parsed.relations.iter().map(|r| r.name()).collect();
    // The shown demonstration streams as the live camera sees (exact masks until the
    // robot segments its own frames, #26), as the repeats after it do.
    let options = SetOptions::new(SetKind::Robot, 0, 64).with_noise(world::SensorNoise::LIVE);
    let (frames, info) = record_one(&options, index)?;
    let strip = o.out.join(format!("{key}-demo.png"));
    save_strip(&frames, &strip)?;
    // A new camera stream per demonstration (frame t has sequence t + 1), at rest.
    let scene0 = Scene::of_records(Domain::Robot, &frames[0].objects);
    hil.reset_world(scene0, first.q0)?;
    hil.play(frames.iter().map(|f| (f.image.clone(), Scene::of_records(Domain::Robot, &f.objects))));
    // The runtime names objects by its own ids: with its segmenter, the tracker's,
    // read as the truth's through the same segmenter and tracker on these frames.
    let truth_of = match source {
        PerceptionSource::Given => None,
        PerceptionSource::Segmenter => Some(crate::detection::truth_ids_of_tracks(&frames)),
    };
    let as_truth = |id: u8| truth_of.as_ref().map_or(Some(id), |m| m.get(&id).copied());
    let is_task_pair = |t: u8, r: u8| as_truth(t) == Some(info.target) && as_truth(r) == Some(info.referent);
    let moving_frames = stream_demo(hil, &is_task_pair)?;
    let e = hil.explanation.ok_or(SimError::Runtime("the runtime sent no explanation".into()))?;
    let explained = explained_lines(&e, &info, &is_task_pair);
    let truth = truth_lines(&info);
    // Agreement is on the steps (who, relative to what, to which label), in order;
    // the times differ by the symbols' commit delay.
    let ours: Vec<(u8, u8, u8)> = e
        .plan()
        .iter()
        .filter(|s| is_task_pair(s.target, s.referent))
        .map(|s| (info.target, info.referent, s.to))
        .collect();
    let theirs: Vec<(u8, u8, u8)> = info.plan.iter().map(|p| (p.target, p.referent, p.to.code())).collect();
    let agrees = ours == theirs;
    let span = movement_span(info.target, &moving_frames);
    if !quiet {
        println!("  {key:<7} {text:?} -> {want:?}");
        println!("          demo {} ({} frames, strip {}): {span}", info.name, info.frames, strip.display());
        println!("          explained plan {explained:?}");
        println!("          ground truth   {truth:?}");
        println!(
            "          the explained plan {} the ground truth",
            if agrees { "agrees with" } else { "DIFFERS from" }
        );
    }
    Ok(json!({"instruction": parsed.to_string(), "relations": want, "demo": info.name,
               "explained_plan": explained, "ground_truth_plan": truth, "plan_agrees": agrees,
               "movement": span}))
}

fn run_source(o: &MainJobOptions, source: PerceptionSource, record: Option<&PathBuf>) -> Result<SourceRun, SimError> {
    let mut config = lockstep_config(&format!("xnr-demo-{}-{}", std::process::id(), source.word()));
    config.perception.source = source;
    let model = load_model(&o.model)?;
    let recorder = match record {
        Some(file) => Some(crate::closed_loop::recorder(&mut config, &o.model, &model, file)?),
        None => None,
    };
    // Its timings are histograms of every cycle of the run.
    let inject = std::sync::Arc::new(runtime::FaultInjection::new());
    let mut runtime = RuntimeThread::start_recorded(&config, model, inject, recorder.clone())?;
    let arm = config.arm().map_err(SimError::Config)?;
    let first = trial_setup(&arm, RobotTask::On, 5000, 0)?;
    let mut hil = Hil::new(&config, first.scene.clone(), first.q0)?;

    let quiet = source != runtime::config::PerceptionConfig::default().source;
    if !quiet {
        println!("\n[2/4] explain: one unseen demonstration per task, streamed to the runtime, explained live");
    }
    let mut tasks = serde_json::Map::new();
    for task in ROBOT_TASKS {
        tasks.insert(task.0.word().into(), explain_task(o, &mut hil, &first, task, source, quiet)?);
    }

    if !quiet {
        println!("\n[3/4] repeat: {} seeded trials per task on unseen scenes", o.trials);
    }
    let total = RobotTask::ALL.len() * o.trials;
    let bar = logging::progress(total as u64, "trials");
    let (trials, rates) = run_trials(&mut hil, o.trials, 0, None, |_| bar.inc(1))?;
    let (status, truth_cut_frames) = (hil.status, hil.truth_cut_frames);
    drop(hil);
    let timings = runtime.stop_and_join()?;
    bar.finish_and_clear();
    if let (Some(r), Some(file)) = (recorder, record) {
        let report = r.finish().map_err(|e| SimError::Runtime(e.to_string()))?;
        println!(
            "  recorded {} messages in, {} out ({} dropped) to {}: open it in Foxglove, or `runtime replay {}`",
            report.per_channel[..shared::recording::INBOUND.len()].iter().sum::<u64>(),
            report.per_channel[shared::recording::INBOUND.len()..].iter().sum::<u64>(),
            report.dropped,
            file.display(),
            file.display()
        );
    }
    Ok(SourceRun { source, tasks, trials, rates, status, truth_cut_frames, timings })
}

/// The robot's segmenter, tracker and the model's heads on the three shown demos,
/// scored against the simulator's truth (`crate::detection`), beside the masks an
/// external segmenter would send; the camera's noise at its default.
fn detect_on_demos(o: &MainJobOptions) -> Result<serde_json::Value, SimError> {
    let mut model = load_model(&o.model)?;
    let options = SetOptions::new(SetKind::Robot, 0, 64);
    let demos: Vec<usize> = ROBOT_TASKS.iter().map(|t| t.1).collect();
    let d = crate::detection::score_demos(
        &options,
        &demos,
        runtime_core::SegmenterConfig::ROBOT,
        runtime_core::TrackerConfig::ROBOT,
        Some(&mut model),
    )?;
    println!(
        "\n  detection on the three shown demos (camera noise level {}; seed 0, the set the segmenter was tuned on), against the simulator's truth:",
        options.noise.level
    );
    for (name, s) in [("segmenter", &d.segmenter), ("given masks", &d.given)] {
        let acc = |k: &str| s.attribute_accuracy.get(k).copied().unwrap_or(f32::NAN);
        println!(
            "  {name:<12} mean IoU {:.3}  recall {:.3}  precision {:.3}  id switches {:.2}/100 frames  colour {:.2}  shape {:.2}  grounding {:.2}",
            s.mean_iou,
            s.object_recall,
            s.object_precision,
            s.id_switches_per_100_frames,
            acc("colour"),
            acc("shape"),
            s.grounding_accuracy
        );
    }
    Ok(json!({"demos": ROBOT_TASKS.iter().map(|t| format!("robot seed 0 demo {}", t.1)).collect::<Vec<_>>(),
              "noise_level": options.noise.level, "segmenter": d.segmenter, "given": d.given}))
}
