//! The main job, `hil-sim demo`. Until the closed loop exists it runs what does (the
//! instruction grammar, the simulated world's robot demonstrations with their ground
//! truth, the artifact format, the PR2 arm reaching where each demonstration ends) and
//! writes a `report.json` that says which stages ran and which are not built yet.

use std::path::PathBuf;

use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, pr2};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde_json::json;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::{Instruction, ROBOT_GROUPS};

use crate::demos::{SetKind, record_one};
use crate::image_io::Canvas;
use crate::labeller::LabelConfig;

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
}

/// Runs the demo.
pub fn run(o: &Options) -> Result<(), String> {
    std::fs::create_dir_all(&o.out).map_err(|e| format!("creating {}: {e}", o.out.display()))?;
    println!("explain-n-repeat demo (partial: the trainer and the closed loop are not built yet)");
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).map_err(|e| e.to_string())?;
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let q0 = JointVector::<7>::from_column_slice(&[-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0]);
    let mut tasks = serde_json::Map::new();
    println!("\n[1/3] each robot task: instruction, one unseen demonstration, its ground truth, and the arm");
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
        let last = frames.last().ok_or("empty demo")?;
        let end = last.pairs.iter().find(|p| p.0 == info.target && p.1 == info.referent).map(|p| p.2);
        let holds = end.is_some_and(|s| parsed.relations.iter().all(|r| s.get(r.group()) == Some(r)));
        let plan: Vec<String> =
            info.plan.iter().map(|p| format!("{} -> {}", p.from.as_deref().unwrap_or("?"), p.to)).collect();
        let p = last.pose;
        let goal = Isometry3::from_parts(
            Translation3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])),
            UnitQuaternion::from_euler_angles(f64::from(p[3]), f64::from(p[4]), f64::from(p[5])),
        );
        let r = ik.reach(&arm, &q0, &goal, &ReachSettings::default());
        println!("  {key:<7} {text:?} -> {want:?}");
        println!(
            "          demo {} ({} frames): plan {plan:?}; relation holds at the end: {holds}",
            info.name, info.frames
        );
        println!(
            "          PR2 reaches its final gripper pose: {} in {} steps ({:.2} mm, {:.4} rad); strip {}",
            r.status.name(),
            r.steps,
            r.position_error * 1e3,
            r.rotation_error,
            strip.display()
        );
        tasks.insert(
            key.into(),
            json!({
                "instruction": parsed.to_string(),
                "relations": want,
                "demo": info.name,
                "plan": plan,
                "relation_holds_at_end": holds,
                "final_pose_reached": r.status == ReachStatus::Reached,
                "ik_steps": r.steps,
            }),
        );
    }

    println!("\n[2/3] model artifact round trip (shared::artifact; random weights, NOT a trained model)");
    let owned = OwnedArtifact::random(64, &ROBOT_GROUPS, true, 0);
    let bytes = owned.view().encode_to_vec().map_err(|e| e.to_string())?;
    let back = Artifact::decode(&bytes).map_err(|e| e.to_string())?;
    if back != owned.view() {
        return Err("artifact did not round-trip".into());
    }
    println!(
        "  {} bytes, shapes {:?}, groups {:?}: decoded and validated",
        bytes.len(),
        back.shape,
        back.vocabulary.groups
    );

    let missing = ["trainer", "runtime parity and evaluation", "closed loop over iceoryx2 (Ruckig, sim arm)"];
    println!("\n[3/3] not built yet: {}", missing.join(", "));
    println!("success rates: none (no closed loop yet)");
    let report = json!({
        "complete": false,
        "tasks": tasks,
        "artifact_round_trip_bytes": bytes.len(),
        "not_built": missing,
        "success": null,
    });
    let path = o.out.join("report.json");
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    std::fs::write(&path, text + "\n").map_err(|e| format!("writing {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
