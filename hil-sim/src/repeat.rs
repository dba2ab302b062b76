//! What repeating a robot task in the simulator is made of (the loop itself is
//! [`crate::closed_loop`], over iceoryx2): the robot model's shapes, the tasks, the
//! holding pose, the held object following the tool, the release, a trial's record.
//!
//! Choices (ours): the arm starts holding the target (the paper's robot holds the
//! object it moves); the held object follows the tool frame by forward kinematics; on
//! release it drops onto whatever is below its centre (the table, a cube's top, a cup's
//! top, a bowl's inside).

use nalgebra::Isometry3;
use runtime::model::Model;
use shared::{Relation, Shape};

use crate::scene::{Scene, SceneObject};

/// Image side of the robot model.
pub const SIDE: usize = 64;
/// The robot model's groups.
pub const GROUPS: usize = 3;

/// The three robot tasks: key and the relation that must hold at the end.
pub const TASKS: [(&str, Relation); 3] = [("on", Relation::On), ("facing", Relation::Facing), ("in", Relation::In)];

/// The tool pose holding `o` (the demos' convention: at its centre, pitch pi/2, yawed
/// with a cup's opening).
pub fn holding_pose(o: &SceneObject) -> Isometry3<f64> {
    let yaw = if o.shape == Shape::Cup { o.facing[1].atan2(o.facing[0]) } else { o.yaw };
    runtime::node::pose_of(&[o.centre[0], o.centre[1], o.centre[2], 0.0, std::f32::consts::FRAC_PI_2, yaw])
}

/// Moves `o` to the tool pose `t`: centre at the tool origin; yaw from the tool z axis
/// (horizontal when pitch is pi/2, where Euler angles are degenerate).
pub fn carry(o: &mut SceneObject, t: &Isometry3<f64>) {
    let p = t.translation.vector;
    o.centre = [p.x as f32, p.y as f32, p.z as f32];
    let z = t.rotation * nalgebra::Vector3::z();
    let yaw = z.y.atan2(z.x) as f32;
    if o.shape == Shape::Cup {
        o.facing = [yaw.cos(), yaw.sin(), 0.0];
    } else {
        o.yaw = yaw;
    }
}

/// Drops object `k` onto what is below its centre.
pub(crate) fn settle(scene: &mut Scene, k: usize) {
    let d = scene.domain;
    let o = scene.objects[k].clone();
    let mut z = d.table_z() + o.below_centre(d);
    for (i, s) in scene.objects.iter().enumerate() {
        if i == k || (o.centre[0] - s.centre[0]).abs() >= s.radius || (o.centre[1] - s.centre[1]).abs() >= s.radius {
            continue;
        }
        let rest = if s.shape == Shape::Bowl {
            let half_diag = o.radius * 2f32.sqrt();
            s.centre[2] - (s.radius * s.radius - half_diag * half_diag).max(0.0).sqrt() + o.below_centre(d)
        } else {
            s.centre[2] + s.top_above_centre(d) + o.below_centre(d)
        };
        z = z.max(rest);
    }
    scene.objects[k].centre[2] = z;
}

/// One trial's outcome.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Trial {
    /// Task key.
    pub task: String,
    /// Random stream of the scene.
    pub stream: u64,
    /// The regressed goal pose (in-process runs; over IPC the runtime keeps it).
    pub goal: Option<[f32; 6]>,
    /// How the control cycle ended.
    pub control: String,
    /// Simulated seconds the arm moved.
    pub seconds: f64,
    /// Commands checked against the limits (all passed, or the trial failed).
    pub commands: u64,
    /// The relation after release held.
    pub success: bool,
    /// Why it failed, if it did.
    pub failure: Option<String>,
}

impl Trial {
    /// A trial of `task` on stream `stream` that has not run yet.
    pub fn new(task: &str, stream: u64) -> Trial {
        Trial {
            task: task.into(),
            stream,
            goal: None,
            control: String::new(),
            seconds: 0.0,
            commands: 0,
            success: false,
            failure: None,
        }
    }
}

/// Loads a robot artifact into the runtime model (64 x 64, 3 groups).
pub fn load_model(path: &std::path::Path) -> Result<Model<SIDE, GROUPS>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let art = shared::artifact::Artifact::decode(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    let m = Model::<SIDE, GROUPS>::load(&art, runtime::kernels::Isa::detect())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if !m.has_pose() {
        return Err(format!("{}: no pose regressor (run `trainer train-pose`)", path.display()));
    }
    Ok(m)
}
