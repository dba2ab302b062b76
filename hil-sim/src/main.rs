//! `hil-sim`: the simulator's command line.
//!
//! - `demo`: the main job (explain-n-repeat over iceoryx2 in lockstep);
//! - `run`: the simulated arm and camera against a `runtime` process;
//! - `dataset blocksworld`: the BlocksWorld training set;
//! - `demos repetitive|chained|robot`: demonstration sets with ground truth;
//! - `inspect PATH`: what a dataset or demo set holds;
//! - `render-demo`: a PNG strip of one demo.

use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use logging::one_of;
use runtime::PoolAllocator;
use runtime::config::{ClockMode, PerceptionSource};
use shared::dataset::SetKind;
use world::LabelConfig;

/// Forwards to the system allocator until `soak` arms it; the soak then counts what
/// the system allocator is still asked for (256 MiB of zero pages, touched only as
/// blocks are carved).
#[global_allocator]
static POOL: PoolAllocator<{ 256 << 20 }> = PoolAllocator::new();

/// The datasets `hil-sim dataset` writes.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum DatasetKind {
    /// The BlocksWorld dataset (scenes of four objects, every pair labelled).
    Blocksworld,
}

#[derive(Parser)]
#[command(name = "hil-sim", version, about = "The simulated table-top world and robot")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    verbosity: logging::Verbosity,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: explain-n-repeat in the simulator.
    Demo {
        /// Where plots and report.json go.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// The robot model (default: the one the repository ships,
        /// `results/models/robot-full.xnr` of the clone it runs in).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Repeat trials per task.
        #[arg(long, default_value_t = 20)]
        trials: usize,
        /// Records the runtime's whole run (every message in and out, and viewer
        /// channels) to this MCAP file.
        #[arg(long)]
        record: Option<PathBuf>,
    },
    /// The fault campaign: each fault of the safety issue, in lockstep over iceoryx2
    /// against the runtime's cycles on a thread; writes faults.json and faults.md.
    Faults {
        /// Where faults.json and faults.md go.
        #[arg(long, default_value = "out/faults")]
        out: PathBuf,
        /// The robot model (default: the one the repository ships,
        /// `results/models/robot-full.xnr` of the clone it runs in).
        #[arg(long)]
        model: Option<PathBuf>,
    },
    /// The soak: the closed loop in lockstep for `--minutes` simulated minutes, a task
    /// every 10 s, a fault each minute; writes soak.json (an hour: `--minutes 60`).
    Soak(SoakArgs),
    /// The simulated arm and camera over iceoryx2, repeating the robot tasks against a
    /// runtime started with the same `--clock` on the same prefix (or, with
    /// `--in-process`, the runtime's cycles on a thread of this one).
    Run(RunArgs),
    /// Write a dataset.
    Dataset {
        /// Which dataset.
        #[arg(value_enum)]
        which: DatasetKind,
        /// Scenes.
        #[arg(long, default_value_t = 1000)]
        scenes: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Image side in pixels (128 is the paper's).
        #[arg(long, default_value_t = 128)]
        side: usize,
        /// Labeller thresholds (TOML; default: the shipped config/labels.toml).
        #[arg(long)]
        labels: Option<PathBuf>,
        /// Camera noise level (1: a consumer RGB-D camera; 0: clean images).
        #[arg(long, default_value_t = 1.0)]
        noise: f32,
    },
    /// Write a demonstration set.
    Demos(DemosArgs),
    /// Score the robot's own segmenter (raw RGB-D) and the given masks against the
    /// simulator's truth on every frame of a demo set; prints JSON (#26).
    Detect(DetectArgs),
    /// Print what a dataset or demo set holds.
    Inspect {
        /// A dataset or demo set directory (or its frames.bin).
        path: PathBuf,
    },
    /// Write a PNG strip of one demo (moving frames outlined).
    RenderDemo {
        /// The demo set directory.
        set: PathBuf,
        /// Demo name (see inspect) or index.
        #[arg(long, default_value = "0")]
        demo: String,
        /// Every n-th frame.
        #[arg(long, default_value_t = 4)]
        stride: usize,
        /// Output PNG.
        #[arg(long, default_value = "out/demo-strip.png")]
        out: PathBuf,
    },
}

/// `hil-sim run`'s arguments.
#[derive(clap::Args)]
struct RunArgs {
    /// iceoryx2 service prefix (the runtime's `services.prefix`).
    #[arg(long, default_value = "xnr")]
    prefix: String,
    /// lockstep (the simulator paces the runtime; trials with success) or
    /// real-time (wall clock, for timing; a new trial every 5 s).
    #[arg(long, value_enum, default_value_t = ClockMode::Lockstep)]
    clock: ClockMode,
    /// Wall-clock seconds of a real-time run.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Start the runtime's cycles in this process on this model instead of
    /// connecting to a runtime process.
    #[arg(long)]
    in_process: Option<PathBuf>,
    /// Trials per task.
    #[arg(long, default_value_t = 20)]
    trials: usize,
    /// Seed of the scenes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Records the in-process runtime's run to this MCAP file (with a runtime
    /// process, use its own `--record`).
    #[arg(long)]
    record: Option<PathBuf>,
    /// The in-process runtime's `perception.source` (a runtime process reads its
    /// own configuration's).
    #[arg(long, value_enum)]
    perception_source: Option<PerceptionSource>,
    /// Writes the lockstep run's results as JSON here (success per task, the trials,
    /// the runtime's counts, the perception source, and `detection`: the runtime's
    /// segmenter and tracker run beside it on the frames sent, scored against their
    /// exact instance images, named by the in-process model's heads).
    #[arg(long)]
    report: Option<PathBuf>,
    /// Makes each trial's first placing miss: the released object is moved this far
    /// (m) before it rests, trial k toward k x 45 degrees, so the runtime's verdict
    /// on a miss is measured (`self-judgement agreed`); 0.06 is the closed-loop
    /// test's miss.
    #[arg(long)]
    miss_by: Option<f32>,
    /// The camera sees the arm (lockstep): the runtime's self-filter takes it out.
    #[arg(long)]
    arm: bool,
}

/// `hil-sim demos`'s arguments.
#[derive(clap::Args)]
struct DemosArgs {
    /// Which set.
    #[arg(value_parser = one_of(SetKind::ALL, |k| k.word()))]
    kind: SetKind,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Image side in pixels.
    #[arg(long, default_value_t = 64)]
    side: usize,
    /// Labeller thresholds (TOML).
    #[arg(long)]
    labels: Option<PathBuf>,
    /// Camera noise level (1: a consumer RGB-D camera; 0: clean images).
    #[arg(long, default_value_t = 1.0)]
    noise: f32,
    /// Robot set: training demos per task (the paper's 20; up to 90; the 10 test
    /// demos are the same whatever this is).
    #[arg(long, default_value_t = world::ROBOT_TRAIN)]
    robot_train: usize,
    /// Chained and repetitive sets: natural (the authors' setting, the default) or
    /// scripted (every rest clear of every threshold, the project's earlier scripts).
    #[arg(long, value_parser = one_of(&world::Style::ALL, |s| s.word()), default_value = "natural")]
    style: world::Style,
    /// Chained set: the demonstrations of a scripts file (docs/world.md, "Scripts
    /// of your own") in place of drawn ones.
    #[arg(long)]
    scripts: Option<PathBuf>,
    /// Chained set: also write the drawn demonstrations as a scripts file.
    #[arg(long)]
    write_scripts: Option<PathBuf>,
    /// Robot set: a third of the "on" and "in" training demos start with the cube
    /// beside its referent (0 to 8 cm apart), so training sees "off" and "out" near
    /// it; test demos and trial scenes are the same as without.
    #[arg(long)]
    near_starts: bool,
    /// Robot set: the arm holding the moved object is in view (IK to each frame's
    /// gripper pose), as on the paper's robot.
    #[arg(long)]
    arm: bool,
}

/// `hil-sim soak`'s arguments.
#[derive(clap::Args)]
struct SoakArgs {
    /// Simulated minutes.
    #[arg(long, default_value_t = 60.0)]
    minutes: f64,
    /// First scene stream (window k uses stream + 10 k).
    #[arg(long, default_value_t = 7000)]
    stream: u64,
    /// Where soak.json goes.
    #[arg(long, default_value = "out/soak")]
    out: PathBuf,
    /// The robot model (default: the one the repository ships,
    /// `results/models/robot-full.xnr` of the clone it runs in).
    #[arg(long)]
    model: Option<PathBuf>,
}

/// `hil-sim detect`'s arguments.
#[derive(clap::Args)]
struct DetectArgs {
    /// Which set.
    #[arg(value_parser = one_of(SetKind::ALL, |k| k.word()), default_value = "robot")]
    kind: SetKind,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Camera noise level.
    #[arg(long, default_value_t = 1.0)]
    noise: f32,
    /// Also write the JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The robot model whose object heads name what was found (robot sets; default
    /// the shipped one).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Robot set: the arm in view (as `demos --arm`), taken out by the runtime's
    /// self-filter at the joints IK gives each frame's gripper pose.
    #[arg(long)]
    arm: bool,
}

fn labels(path: &Option<PathBuf>) -> Result<LabelConfig, Box<dyn Error>> {
    match path {
        Some(p) => Ok(LabelConfig::load(p)?),
        None => Ok(LabelConfig::default()),
    }
}

/// Writes the chained demonstrations a set would draw (or was given) as a scripts file.
fn write_scripts_file(
    path: &std::path::Path,
    kind: shared::dataset::SetKind,
    seed: u64,
    style: world::Style,
    given: Option<&[world::DemoSpec]>,
) -> Result<(), Box<dyn Error>> {
    if kind != shared::dataset::SetKind::Chained || (given.is_none() && style != world::Style::Natural) {
        return Err("--write-scripts writes natural chained demonstrations or a --scripts file's".into());
    }
    let specs = match given {
        Some(g) => g.to_vec(),
        None => world::natural_chained(seed),
    };
    let file = world::ScriptFile { demos: specs.iter().map(world::script_json).collect() };
    let text = serde_json::to_string_pretty(&file)?;
    std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

fn noise_level(level: f32) -> Result<world::SensorNoise, Box<dyn Error>> {
    if level.is_finite() && (0.0..=10.0).contains(&level) {
        Ok(world::SensorNoise { level, masks: true })
    } else {
        Err(format!("--noise {level}: expected a level from 0 (clean) to 10").into())
    }
}

type InProcess = (Option<hil_sim::RuntimeThread>, Option<std::sync::Arc<runtime::Recorder>>);

/// The runtime's cycles on a thread, on the model at `model`, recorded to `record`.
fn start_in_process(
    config: &mut runtime::config::Config,
    model: Option<PathBuf>,
    record: Option<&std::path::Path>,
) -> Result<InProcess, Box<dyn Error>> {
    let Some(path) = model else { return Ok((None, None)) };
    let m = hil_sim::load_model(&path)?;
    let recorder = match record {
        Some(file) => Some(hil_sim::recorder(config, &path, &m, file)?),
        None => None,
    };
    let inject = std::sync::Arc::new(runtime::FaultInjection::new());
    Ok((Some(hil_sim::RuntimeThread::start_recorded(config, m, inject, recorder.clone())?), recorder))
}

/// Stops the in-process runtime and closes its recording.
fn finish_in_process(
    runtime: Option<&mut hil_sim::RuntimeThread>,
    recorder: Option<std::sync::Arc<runtime::Recorder>>,
    record: Option<&std::path::Path>,
) -> Result<(), Box<dyn Error>> {
    if let Some(r) = runtime {
        r.stop_and_join()?;
    }
    if let (Some(r), Some(file)) = (recorder, record) {
        let report = r.finish()?;
        println!(
            "recorded {} messages ({} dropped) to {}",
            report.per_channel.iter().sum::<u64>(),
            report.dropped,
            file.display()
        );
    }
    Ok(())
}

fn run_real_time(
    prefix: &str,
    seconds: f64,
    in_process: Option<PathBuf>,
    record: Option<PathBuf>,
) -> Result<(), Box<dyn Error>> {
    let mut config = hil_sim::lockstep_config(prefix);
    config.clock = runtime::config::ClockMode::RealTime;
    let setups = hil_sim::realtime_setups(&config, seconds)?;
    let (mut rt, recorder) = start_in_process(&mut config, in_process, record.as_deref())?;
    println!("hil-sim run: real time on services {prefix}/* for {seconds} s (runtime: `runtime --prefix {prefix}`)");
    let r = hil_sim::run_realtime_world(&config, seconds, &setups)?;
    println!(
        "{} trials, {} commands received and checked ({} dropped by the queue under load), {} limit violations{}",
        r.trials,
        r.commands,
        r.dropped,
        r.violations,
        r.first_violation.map(|v| format!(" (first: {v})")).unwrap_or_default()
    );
    if let Some(t) = rt.as_mut().map(|t| t.stop_and_join()).transpose()? {
        for (name, s) in [
            ("control cycle", t.control.summary()),
            ("control start jitter", t.control_jitter.summary()),
            ("perception cycle", t.perception.summary()),
            ("frame to command", t.frame_to_command.summary()),
        ] {
            println!(
                "{name:<22} n={:7} median {:.3} p99 {:.3} p99.9 {:.3} max {:.3} ms",
                s.count,
                s.median as f64 / 1e6,
                s.p99 as f64 / 1e6,
                s.p999 as f64 / 1e6,
                s.max as f64 / 1e6
            );
        }
        println!("overruns: control {}, perception {}", t.control_overruns, t.perception_overruns);
    } else {
        println!("the runtime's timing figures are in its exit report (stop it with Ctrl-C)");
    }
    finish_in_process(None, recorder, record.as_deref())?;
    if r.violations > 0 {
        return Err(format!("{} commands broke a limit", r.violations).into());
    }
    Ok(())
}

/// Flags that would do nothing in this run are refused, naming what they need.
fn refuse_flags_without_use(
    record: bool,
    source: bool,
    report: bool,
    in_process: bool,
    clock: ClockMode,
) -> Result<(), Box<dyn Error>> {
    if record && !in_process {
        return Err("--record records the in-process runtime (--in-process MODEL); a runtime process records with its own --record".into());
    }
    if source && !in_process {
        return Err("--perception-source sets the in-process runtime's (--in-process MODEL); a runtime process reads its configuration's perception.source".into());
    }
    if report && clock != ClockMode::Lockstep {
        return Err("--report writes a lockstep run's results (--clock lockstep)".into());
    }
    Ok(())
}

fn run_lockstep_or_real_time(a: RunArgs) -> Result<(), Box<dyn Error>> {
    let RunArgs {
        prefix,
        clock,
        seconds,
        in_process,
        trials,
        seed,
        record,
        perception_source,
        report,
        miss_by,
        arm: arm_in_view,
    } = a;
    refuse_flags_without_use(
        record.is_some(),
        perception_source.is_some(),
        report.is_some(),
        in_process.is_some(),
        clock,
    )?;
    let source = perception_source;
    if clock == ClockMode::RealTime {
        return run_real_time(&prefix, seconds, in_process, record);
    }
    let mut config = hil_sim::lockstep_config(&prefix);
    if let Some(s) = source {
        config.perception.source = s;
    }
    let source_word = match &in_process {
        Some(_) => config.perception.source.word(),
        None => "the runtime process's own (its perception.source)",
    };
    let naming_model = match (&report, &in_process) {
        (Some(_), Some(path)) => Some(hil_sim::load_model(path)?),
        _ => None,
    };
    let (mut runtime, recorder) = start_in_process(&mut config, in_process, record.as_deref())?;
    let arm = config.arm()?;
    let first = hil_sim::trial_setup(&arm, shared::dataset::RobotTask::On, 5000, seed)?;
    let mut hil = hil_sim::Hil::new(&config, first.scene, first.q0)?;
    hil.show_robot = arm_in_view;
    if report.is_some() {
        // Scored beside the runtime: its segmenter and tracker, and with the model
        // the runtime was given (in process) its heads' names.
        hil.detection = Some(hil_sim::LiveDetection::new(naming_model));
    }
    println!("hil-sim run: lockstep on services {prefix}/*; waiting for the runtime");
    hil.reconnect(600, std::time::Duration::from_millis(100))
        .map_err(|e| format!("{e} (is `runtime --clock lockstep --prefix {prefix}` running?)"))?;
    let (all, rates) = hil_sim::run_trials(&mut hil, trials, seed, miss_by, print_trial)?;
    let summary = hil_sim::RepeatSummary::of(&all);
    print_rates(&rates, &summary);
    if let Some(path) = &report {
        let run = RunFacts { source: source_word, arm_in_view, seed, miss_by };
        write_run_report(path, &run, &rates, &summary, &all, &hil)?;
    }
    drop(hil);
    finish_in_process(runtime.as_mut(), recorder, record.as_deref())
}

fn write_demos(a: DemosArgs) -> Result<(), Box<dyn Error>> {
    let DemosArgs {
        kind,
        seed,
        out,
        side,
        labels: l,
        noise,
        robot_train,
        style,
        scripts,
        write_scripts,
        near_starts,
        arm,
    } = a;
    let k = kind;
    let (config, noise) = (labels(&l)?, noise_level(noise)?);
    let specs = scripts.as_deref().map(world::load_scripts).transpose()?;
    if let Some(path) = &write_scripts {
        write_scripts_file(path, k, seed, style, specs.as_deref())?;
    }
    let options = world::SetOptions {
        labels: config,
        noise,
        robot_train,
        style,
        near_starts,
        specs,
        arm: arm.then_some(hil_sim::IkArm::boxed as world::ArmSource),
        show_progress: true,
        ..world::SetOptions::new(k, seed, side)
    };
    let index = world::write_set(&out, &options)?;
    let frames: usize = index.demos.iter().map(|d| d.frames).sum();
    println!("wrote {} demos, {frames} frames to {}", index.demos.len(), out.display());
    Ok(())
}

fn soak(a: SoakArgs) -> Result<(), Box<dyn Error>> {
    let SoakArgs { minutes, stream, out, model } = a;
    let model = model.unwrap_or_else(hil_sim::shipped_robot_model);
    let prefix = format!("xnr-soak-{}", std::process::id());
    POOL.arm();
    let r = hil_sim::run_soak(minutes, stream, &model, &out, &prefix, Some(&POOL))?;
    println!(
        "{:.0} s simulated, {} periods: {} stamp errors, {} violations, {} tasks; after minute 1 resident memory {:+} KiB and pool {:+} B, in the steady minutes {:+} KiB and {:+} B (restart minutes: pool {:+} B); {} system-allocator calls in steady state; {}",
        r.simulated_s,
        r.periods,
        r.stamp_errors,
        r.violations,
        r.tasks,
        r.rss_growth_kib,
        r.carved_growth.unwrap_or(0),
        r.steady_rss_growth_kib,
        r.steady_carved_growth.unwrap_or(0),
        r.restart_carved_growth.unwrap_or(0),
        r.steady_system_calls.unwrap_or(0),
        out.join("soak.json").display()
    );
    if r.stamp_errors > 0 || r.violations > 0 {
        return Err("the soak broke a stamp or a limit".into());
    }
    if r.steady_system_calls.unwrap_or(0) > 0 || r.steady_carved_growth.unwrap_or(0) > 0 || r.steady_rss_growth_kib > 0
    {
        return Err("the soak's steady minutes called the system allocator or grew".into());
    }
    Ok(())
}

fn detect(a: DetectArgs) -> Result<(), Box<dyn Error>> {
    let DetectArgs { kind, seed, noise, out, model, arm } = a;
    let k = kind;
    let options = world::SetOptions {
        noise: noise_level(noise)?,
        arm: arm.then_some(hil_sim::IkArm::boxed as world::ArmSource),
        ..world::SetOptions::new(k, seed, 64)
    };
    use runtime_core::{SegmenterConfig, TrackerConfig};
    let (config, tracking) = match world::Domain::of_set(k) {
        world::Domain::Robot => (SegmenterConfig::ROBOT, TrackerConfig::ROBOT),
        world::Domain::BlocksWorld => (SegmenterConfig::BLOCKSWORLD, TrackerConfig::BLOCKSWORLD),
    };
    let robot = world::Domain::of_set(k) == world::Domain::Robot;
    let path = model.or_else(|| robot.then(hil_sim::shipped_robot_model));
    let mut model = path.as_deref().map(hil_sim::load_model).transpose()?;
    let report = hil_sim::score_set(&options, config, tracking, model.as_mut(), usize::MAX)?;
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    if let Some(path) = &out {
        std::fs::write(path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    println!("{json}");
    Ok(())
}

/// One trial's line.
fn print_trial(t: &hil_sim::Trial) {
    println!(
        "{:<7} stream {} success {:<5} first try {:<5} attempts {} runtime says {:<8} {:<32} {:.2} s {} commands{}",
        t.task,
        t.stream,
        t.success,
        t.first_try,
        t.attempts,
        t.outcome,
        t.control,
        t.seconds,
        t.commands,
        t.failure.as_ref().map(|f| format!(" ({f})")).unwrap_or_default()
    )
}

/// The rates per task and the verdicts' agreement.
fn print_rates(rates: &[(shared::dataset::RobotTask, f64)], summary: &hil_sim::RepeatSummary) {
    for (task, r) in rates.iter().zip(&summary.tasks) {
        println!(
            "{}: success {:.2} after retries, {:.2} first try, {:.2} attempts a trial",
            task.0, r.after_retries, r.first_try, r.mean_attempts
        );
    }
    println!(
        "self-judgement agreed with the ground truth on {} of {} releases ({:.2})",
        summary.agreed,
        summary.judgements,
        summary.agreement()
    );
}

/// What a lockstep run was asked for, as its report names it.
struct RunFacts<'a> {
    source: &'a str,
    arm_in_view: bool,
    seed: u64,
    miss_by: Option<f32>,
}

/// `--report`: the run's results as JSON.
fn write_run_report(
    path: &std::path::Path,
    run: &RunFacts<'_>,
    rates: &[(shared::dataset::RobotTask, f64)],
    summary: &hil_sim::RepeatSummary,
    all: &[hil_sim::Trial],
    hil: &hil_sim::Hil,
) -> Result<(), Box<dyn Error>> {
    let success: serde_json::Map<_, _> =
        rates.iter().map(|(t, r)| (t.word().to_string(), serde_json::json!(r))).collect();
    let status = hil_sim::status_json(hil.status.as_ref());
    let json = serde_json::json!({"complete": true, "transport": "iceoryx2, lockstep",
        "perception_source": run.source, "arm_in_view": run.arm_in_view, "seed": run.seed, "success": success,
        "repeat": summary, "self_judgement_agreement": summary.agreement(), "trials": all, "runtime_status": status,
        "truth_cut_frames": hil.truth_cut_frames, "miss_by_m": run.miss_by,
        "detection": hil.detection.as_ref().map(|d| d.score())});
    std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
        .map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

fn run(cli: Cli) -> Result<(), Box<dyn Error>> {
    match cli.command {
        Command::Demo { out, model, trials, record } => {
            let model = model.unwrap_or_else(hil_sim::shipped_robot_model);
            Ok(hil_sim::run_main_job(&hil_sim::MainJobOptions { out, model, trials, record })?)
        }
        Command::Soak(a) => soak(a),
        Command::Faults { out, model } => {
            let model = model.unwrap_or_else(hil_sim::shipped_robot_model);
            let prefix = format!("xnr-faults-{}", std::process::id());
            let outcomes = hil_sim::run_fault_campaign(&model, &out, &prefix)?;
            let bad: Vec<&str> = outcomes.iter().filter(|o| !o.ok).map(|o| o.fault.as_str()).collect();
            println!(
                "{} faults, {} as required; {}",
                outcomes.len(),
                outcomes.len() - bad.len(),
                out.join("faults.md").display()
            );
            if !bad.is_empty() {
                return Err(format!("not as required: {}", bad.join(", ")).into());
            }
            Ok(())
        }
        Command::Run(a) => run_lockstep_or_real_time(a),
        Command::Dataset { which, scenes, seed, out, side, labels: l, noise } => {
            let DatasetKind::Blocksworld = which;
            let t = std::time::Instant::now();
            let summary = world::write_blocksworld(&out, scenes, seed, side, &labels(&l)?, noise_level(noise)?, true)?;
            print!("{}", summary.table());
            println!("wrote {} in {:.1} s", out.display(), t.elapsed().as_secs_f64());
            Ok(())
        }
        Command::Demos(a) => write_demos(a),
        Command::Detect(a) => detect(a),
        Command::Inspect { path } => {
            print!("{}", world::inspect(&path)?);
            Ok(())
        }
        Command::RenderDemo { set, demo, stride, out } => {
            if let Some(dir) = out.parent() {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            world::render_demo(&set, &demo, &out, stride)?;
            println!("wrote {}", out.display());
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli.verbosity.init();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::FAILURE
        }
    }
}
