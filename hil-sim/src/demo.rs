//! The main job, `hil-sim demo`: explain-n-repeat in the simulator with the trained
//! robot model the repository ships (`results/models/robot-full.xnr`, made by the
//! project's trainer with `scripts/train-cpu.sh` and `scripts/eval-all.sh`).
//!
//! Per robot task: the instruction through the grammar; one unseen demonstration played
//! through the runtime's perception, its explanation streamed (who moves when, the plan
//! steps) beside the ground truth; then seeded trials of repeating the task on fresh
//! scenes (goal pose regressed, QP IK + Ruckig driving the simulated arm, success by
//! the labeller), a timing table and `report.json`. In one process and in lockstep:
//! the iceoryx2 runtime process and `hil-sim run` of the closed-loop issue are not built
//! yet, and the report says so (`"complete": false`).

use std::path::PathBuf;

use serde_json::json;
use shared::Instruction;

use crate::demos::{SetKind, record_one};
use crate::image_io::Canvas;
use crate::labeller::LabelConfig;
use crate::repeat::{Repeater, TASKS, load_model, run_trials};
use crate::scene::{Domain, Scene};

/// The robot model the repository ships.
pub const SHIPPED_ROBOT_MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

/// The robot tasks of the paper, as a user would ask for them, with the index of the
/// first test demo of each in the robot set (20 training demos come first).
pub const ROBOT_TASKS: [(&str, &str, usize); 3] = [
    ("on", "put the red cube on the purple cup", 20),
    ("facing", "turn the blue cup to face the purple cup", 50),
    ("in", "put the yellow cube in the purple bowl", 80),
];

/// Command-line options of `demo`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Where plots and `report.json` go.
    pub out: PathBuf,
    /// The robot model.
    pub model: PathBuf,
    /// Repeat trials per task.
    pub trials: usize,
}

fn percentiles(v: &mut [f64]) -> serde_json::Value {
    if v.is_empty() {
        return json!(null);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    json!({"count": v.len(), "median": at(0.5), "p99": at(0.99), "p999": at(0.999), "max": v[v.len() - 1]})
}

/// Runs the demo.
pub fn run(o: &Options) -> Result<(), String> {
    std::fs::create_dir_all(&o.out).map_err(|e| format!("creating {}: {e}", o.out.display()))?;
    println!("explain-n-repeat in the simulator (lockstep, one process; the iceoryx2 process is not built yet)");
    println!("\n[1/3] the robot model: {}", o.model.display());
    let model = load_model(&o.model)?;
    let bytes = std::fs::read(&o.model).map_err(|e| e.to_string())?;
    let art = shared::artifact::Artifact::decode(&bytes).map_err(|e| e.to_string())?;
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
    let mut r = Repeater::new(model)?;

    println!("\n[2/3] explain: one unseen demonstration per task, through the runtime's perception");
    let mut tasks = serde_json::Map::new();
    for (key, text, index) in ROBOT_TASKS {
        let parsed = Instruction::parse(text).map_err(|e| format!("{text:?}: {e}"))?;
        let want: Vec<&str> = parsed.relations.iter().map(|r| r.name()).collect();
        let (frames, info) = record_one(SetKind::Robot, index, 0, 64, &LabelConfig::default())?;
        let strip = o.out.join(format!("{key}-demo.png"));
        let mut canvas = Canvas::new(64 * 10, 64, [0, 0, 0]);
        for (k, t) in (0..frames.len()).step_by(frames.len().div_ceil(10)).enumerate() {
            canvas.blit(&frames[t].image, k * 64, 0, frames[t].moving != 0);
        }
        canvas.save(&strip)?;
        r.perception.reset();
        // Frame t of the demo has sequence number seq0 + 1 + t.
        let seq0 = r.sequence();
        let pairs = [(info.target, info.referent)];
        let mut moving_frames = Vec::new();
        for (t, f) in frames.iter().enumerate() {
            let scene = Scene { domain: Domain::Robot, objects: f.objects.clone() };
            r.observe_image(&scene, &f.image, &pairs)?;
            if r.perception.pairs().iter().any(|p| p.moving) {
                moving_frames.push(t);
            }
        }
        let explained: Vec<String> = r
            .perception
            .explainer()
            .plan()
            .iter()
            .map(|s| {
                format!(
                    "t={:.1}s {}|{} {} -> {}",
                    (s.frame - seq0 - 1) as f64 / 10.0,
                    s.target,
                    s.referent,
                    s.from.map_or("?", |f| f.name()),
                    s.to.name()
                )
            })
            .collect();
        let truth: Vec<String> = info
            .plan
            .iter()
            .map(|p| {
                format!(
                    "t={:.1}s {}|{} {} -> {}",
                    p.frame as f64 / 10.0,
                    p.target,
                    p.referent,
                    p.from.as_deref().unwrap_or("?"),
                    p.to
                )
            })
            .collect();
        let span = match (moving_frames.first(), moving_frames.last()) {
            (Some(a), Some(b)) => {
                format!("object {} moves from {:.1} s to {:.1} s", info.target, *a as f64 / 10.0, *b as f64 / 10.0)
            }
            _ => "no movement detected".into(),
        };
        println!("  {key:<7} {text:?} -> {want:?}");
        println!("          demo {} ({} frames, strip {}): {span}", info.name, info.frames, strip.display());
        println!("          explained plan {explained:?}");
        println!("          ground truth   {truth:?}");
        tasks.insert(
            key.into(),
            json!({"instruction": parsed.to_string(), "relations": want, "demo": info.name,
                   "explained_plan": explained, "ground_truth_plan": truth, "movement": span}),
        );
    }

    println!("\n[3/3] repeat: {} seeded trials per task on unseen scenes", o.trials);
    let total = TASKS.len() * o.trials;
    let bar = crate::dataset::progress(total as u64, "trials");
    let (trials, rates) = run_trials(&mut r, o.trials, 0, |_| bar.inc(1))?;
    bar.finish_and_clear();
    let mut success = serde_json::Map::new();
    for (task, rate) in &rates {
        let failures: Vec<String> =
            trials.iter().filter(|t| &t.task == task && !t.success).filter_map(|t| t.failure.clone()).collect();
        println!(
            "  {task:<7} success {rate:.2}{}",
            if failures.is_empty() { String::new() } else { format!("; failures: {failures:?}") }
        );
        success.insert(task.clone(), json!(rate));
    }
    let perception = percentiles(&mut r.perception_times);
    let control = percentiles(&mut r.control_times);
    println!("\n  timing (wall clock, this machine, in process):");
    for (name, v) in [("perception cycle (64x64, 2 objects)", &perception), ("control cycle (IK + Ruckig)", &control)] {
        println!(
            "  {name:<38} median {:>8.1} us  p99 {:>8.1} us  max {:>8.1} us  ({} cycles)",
            v["median"].as_f64().unwrap_or(f64::NAN) * 1e6,
            v["p99"].as_f64().unwrap_or(f64::NAN) * 1e6,
            v["max"].as_f64().unwrap_or(f64::NAN) * 1e6,
            v["count"]
        );
    }
    let not_built = [
        "the runtime process over iceoryx2",
        "hil-sim run (real-time and lockstep clocks over IPC)",
        "fault tests over IPC",
    ];
    println!("\nnot built yet: {}", not_built.join(", "));
    let report = json!({
        "complete": false,
        "not_built": not_built,
        "model": o.model.display().to_string(),
        "tasks": tasks,
        "success": success,
        "trials": trials,
        "timing": {"perception_cycle_s": perception, "control_cycle_s": control},
    });
    let path = o.out.join("report.json");
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("writing {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
