//! The main job, `hil-sim demo`. Until the closed loop exists it runs what does (the
//! instruction grammar, the artifact format, the PR2 arm's kinematics and QP IK) and
//! writes a `report.json` that says which stages ran and which are not built yet.

use std::fmt::Write as _;
use std::path::PathBuf;

use shared::artifact::{Artifact, OwnedArtifact};
use shared::{Instruction, ROBOT_GROUPS};

/// The robot tasks of the paper, as a user would ask for them.
pub const ROBOT_TASKS: [(&str, &str); 3] = [
    ("on", "put the red cube on the purple cup"),
    ("facing", "turn the blue cup to face the purple cup"),
    ("in", "put the yellow cube in the purple bowl"),
];

/// Command-line options of `demo`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Where plots and `report.json` go.
    pub out: PathBuf,
}

/// Runs the demo.
pub fn run(o: &Options) -> Result<(), String> {
    println!("explain-n-repeat demo (partial: the closed loop is not built yet)");
    let mut report = String::from("{\n  \"complete\": false,\n  \"tasks\": {");
    println!("\n[1/3] instructions (shared::instruction)");
    for (i, (key, text)) in ROBOT_TASKS.iter().enumerate() {
        let parsed = Instruction::parse(text).map_err(|e| format!("{text:?}: {e}"))?;
        let rels: Vec<String> = parsed.relations.iter().map(|r| r.name().to_string()).collect();
        println!(
            "  {key:<7} {text:?}\n          -> target {:?}, relations {rels:?}, referent {:?}",
            parsed.target, parsed.referent
        );
        let sep = if i == 0 { "" } else { "," };
        let _ = write!(report, "{sep}\n    \"{key}\": {{\"instruction\": \"{parsed}\", \"relations\": {rels:?}}}");
    }
    report.push_str("\n  },\n");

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
    let _ = writeln!(report, "  \"artifact_round_trip_bytes\": {},", bytes.len());

    println!("\n[3/3] PR2 right arm: reach the robot tasks' table poses with the QP IK step (kinematics)");
    let reach = reach_table_poses()?;
    let _ = writeln!(
        report,
        "  \"reach\": {{\"reached\": {}, \"of\": {}, \"mean_steps\": {:.1}}},",
        reach.0, reach.1, reach.2
    );

    let missing = ["world and renderer", "trainer", "runtime core", "closed loop over iceoryx2 (Ruckig, sim arm)"];
    println!("\nnot built yet: {}", missing.join(", "));
    println!("success rates: none (no closed loop yet)");
    let _ = writeln!(report, "  \"not_built\": {missing:?},\n  \"success\": null\n}}");

    std::fs::create_dir_all(&o.out).map_err(|e| format!("creating {}: {e}", o.out.display()))?;
    let path = o.out.join("report.json");
    std::fs::write(&path, report).map_err(|e| format!("writing {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Reaches a grid of gripper-down poses over the table in front of the robot (where the
/// robot tasks' objects stand) from the same start; returns (reached, tried, mean steps).
fn reach_table_poses() -> Result<(usize, usize, f64), String> {
    use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, pr2};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).map_err(|e| e.to_string())?;
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let q0 = JointVector::<7>::from_column_slice(&[-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0]);
    let down = UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0);
    let (mut reached, mut tried, mut steps) = (0, 0, 0);
    for x in [0.5, 0.6, 0.7] {
        for y in [-0.4, -0.2, 0.0] {
            let target = Isometry3::from_parts(Translation3::new(x, y, 0.75), down);
            let r = ik.reach(&arm, &q0, &target, &ReachSettings::default());
            tried += 1;
            if r.status == ReachStatus::Reached {
                reached += 1;
                steps += r.steps;
            }
            println!(
                "  ({x:.2}, {y:+.2}, 0.75) m: {:<11} {:>4} steps, {:.2} mm, {:.4} rad",
                r.status.name(),
                r.steps,
                r.position_error * 1e3,
                r.rotation_error
            );
        }
    }
    Ok((reached, tried, steps as f64 / reached.max(1) as f64))
}
