//! Explain-n-repeat in the simulator, in one process and in lockstep (simulated time;
//! the iceoryx2 transport of the closed-loop issue is not built yet): the runtime's
//! perception explains a demonstration live; then, on a fresh scene of the same task,
//! it regresses the goal pose (pose regressor, c from K), the runtime's control cycle
//! (QP IK + Ruckig) drives the simulated arm holding the target object, the object is
//! released and settles, and success is the task's relation holding by the labeller.
//!
//! Choices (ours): the arm starts holding the target (the paper's robot holds the
//! object it moves); the held object follows the tool frame by forward kinematics; on
//! release it drops onto whatever is below its centre (the table, a cube's top, a cup's
//! top, a bowl's inside).

use kinematics::{Arm, IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use runtime::control::{ControlConfig, ControlStatus, Controller};
use runtime::model::Model;
use runtime::perception::Perception;
use shared::messages::{CameraFrame, ObjectEntry, Stamp};
use shared::{Attributes, Relation, Shape};

use crate::arm_sim::{LimitChecker, SimArm};
use crate::camera::Camera;
use crate::labeller::{LabelConfig, Labeller};
use crate::renderer::{Image, Renderer};
use crate::scene::{Domain, Scene, SceneObject};

/// Image side of the robot model.
pub const SIDE: usize = 64;
/// The robot model's groups.
pub const GROUPS: usize = 3;

/// The perception the repeat loop runs: up to 4 objects, 12 pairs, 64 plan steps.
pub type RobotPerception = Perception<SIDE, GROUPS, 4, 12, 64>;

/// The three robot tasks: key and the relation that must hold at the end.
pub const TASKS: [(&str, Relation); 3] = [("on", Relation::On), ("facing", Relation::Facing), ("in", Relation::In)];

/// A scene and its rendered image as a `shared` camera frame.
pub fn camera_frame(scene: &Scene, image: &Image, camera: &Camera, seq: u64) -> Box<CameraFrame<SIDE, SIDE>> {
    let mut f = Box::new(CameraFrame::<SIDE, SIDE>::zeroed());
    f.stamp = Stamp::new(seq, seq * 100_000_000);
    f.intrinsics = camera.intrinsics;
    for o in &scene.objects {
        if image.instance.contains(&o.id) {
            let a = Attributes {
                colour: Some(o.colour),
                shape: Some(o.shape),
                size: Some(o.size),
                material: Some(o.material),
            };
            let _ = f.objects.push(ObjectEntry::new(o.id, &a));
        }
    }
    for y in 0..SIDE {
        for x in 0..SIDE {
            let i = y * SIDE + x;
            f.depth[y][x] = image.depth[i];
            f.rgb[y][x] = image.rgb[i];
            f.instance[y][x] = image.instance[i];
        }
    }
    f
}

/// The tool pose holding `o` (the demos' convention: at its centre, pitch pi/2, yawed
/// with a cup's opening).
pub fn holding_pose(o: &SceneObject) -> Isometry3<f64> {
    let yaw = if o.shape == Shape::Cup { o.facing[1].atan2(o.facing[0]) } else { o.yaw };
    pose_of(&[o.centre[0], o.centre[1], o.centre[2], 0.0, std::f32::consts::FRAC_PI_2, yaw])
}

/// x, y, z, roll, pitch, yaw as an isometry (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn pose_of(p: &[f32; 6]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])),
        UnitQuaternion::from_euler_angles(f64::from(p[3]), f64::from(p[4]), f64::from(p[5])),
    )
}

/// Moves `o` to the tool pose `t`: centre at the tool origin; yaw from the tool z axis
/// (horizontal when pitch is pi/2, where Euler angles are degenerate).
pub(crate) fn carry(o: &mut SceneObject, t: &Isometry3<f64>) {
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

/// What the repeat loop needs, made once.
pub struct Repeater {
    arm: Arm<7>,
    camera: Camera,
    renderer: Renderer,
    labeller: Labeller,
    image: Image,
    /// The runtime's perception on the robot model.
    pub perception: RobotPerception,
    seq: u64,
    /// Wall time of every perception cycle run (s).
    pub perception_times: Vec<f64>,
    /// Wall time of every control cycle run (s).
    pub control_times: Vec<f64>,
}

/// A nominal arm posture the grasp IK starts from.
const Q_NOMINAL: [f64; 7] = [-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0];

impl Repeater {
    /// The loop for a robot model (64 x 64, 3 groups, with a pose regressor).
    pub fn new(model: Model<SIDE, GROUPS>) -> Result<Repeater, String> {
        Ok(Repeater {
            arm: kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).map_err(|e| e.to_string())?,
            camera: Camera::for_domain(Domain::Robot, SIDE, SIDE),
            renderer: Renderer::default(),
            labeller: Labeller::new(&LabelConfig::default(), Domain::Robot),
            image: Image::new(SIDE, SIDE),
            perception: Perception::new(model),
            seq: 0,
            perception_times: Vec::new(),
            control_times: Vec::new(),
        })
    }

    /// The sequence number of the last frame observed.
    pub fn sequence(&self) -> u64 {
        self.seq
    }

    /// Renders `scene` and runs one perception cycle on it for `pairs`.
    pub fn observe(&mut self, scene: &Scene, pairs: &[(u8, u8)]) -> Result<(), String> {
        self.renderer.render(scene, &self.camera, &mut self.image);
        let image = std::mem::replace(&mut self.image, Image::new(0, 0));
        let r = self.observe_image(scene, &image, pairs);
        self.image = image;
        r
    }

    /// One perception cycle on an already rendered image of `scene`.
    pub fn observe_image(&mut self, scene: &Scene, image: &Image, pairs: &[(u8, u8)]) -> Result<(), String> {
        self.seq += 1;
        let f = camera_frame(scene, image, &self.camera, self.seq);
        let t0 = std::time::Instant::now();
        let r = self.perception.cycle(&f, pairs).map_err(|e| format!("perception: {e:?}"));
        self.perception_times.push(t0.elapsed().as_secs_f64());
        r
    }

    /// One trial of `task` on the scene of random stream `stream`.
    pub fn trial(&mut self, task: &str, relation: Relation, stream: u64, seed: u64) -> Result<Trial, String> {
        let (mut scene, _) = crate::demos::robot_trial_scene(task, stream, seed);
        self.perception.reset();
        self.observe(&scene, &[(1, 2)])?;
        let goal = self.perception.goal_pose(1, 2, relation).map_err(|e| e.to_string())?;
        let k = scene.objects.iter().position(|o| o.id == 1).ok_or("no target")?;
        // The arm holds the target: start from the IK solution of its holding pose.
        let mut ik = IkSolver::new(&self.arm, IkSettings::default());
        let q_nominal = JointVector::<7>::from_column_slice(&Q_NOMINAL);
        let grasp = ik.reach(&self.arm, &q_nominal, &holding_pose(&scene.objects[k]), &ReachSettings::default());
        let mut out = Trial {
            task: task.into(),
            stream,
            goal: Some(goal),
            control: String::new(),
            seconds: 0.0,
            commands: 0,
            success: false,
            failure: None,
        };
        if grasp.status != ReachStatus::Reached {
            out.failure = Some(format!("the target's holding pose is out of reach ({})", grasp.status.name()));
            return Ok(out);
        }
        let q0: [f64; 7] = std::array::from_fn(|d| grasp.q[d]);
        let cfg = ControlConfig::for_arm(&self.arm);
        let mut control = Controller::new(self.arm.clone(), cfg, q0);
        let mut sim = SimArm::new(&self.arm, q0, 0.01);
        let mut checker = LimitChecker::new(&self.arm, cfg.max_acceleration, cfg.max_jerk, cfg.dt);
        control.set_goal(pose_of(&goal));
        let mut settled = 0;
        for _ in 0..10_000 {
            let t0 = std::time::Instant::now();
            let cmd = control.tick();
            self.control_times.push(t0.elapsed().as_secs_f64());
            if let Err(v) = checker.check(&cmd.position, &cmd.velocity, &cmd.acceleration) {
                out.failure = Some(format!("limit violated: {v}"));
                return Ok(out);
            }
            sim.step(&cmd.position, cfg.dt);
            out.seconds += cfg.dt;
            let still = sim.velocity().iter().all(|v| v.abs() < 1e-4);
            settled = if cmd.status != ControlStatus::Tracking && still { settled + 1 } else { 0 };
            if settled >= 50 {
                break;
            }
        }
        out.commands = checker.checked();
        out.control = format!("{:?}", control.status());
        let q = JointVector::<7>::from_column_slice(&sim.position());
        carry(&mut scene.objects[k], &self.arm.fk(&q));
        settle(&mut scene, k);
        let r = scene.objects.iter().position(|o| o.id == 2).ok_or("no referent")?;
        let labels = self.labeller.label(&scene.objects[k], &scene.objects[r]);
        out.success = labels.get(relation.group()) == Some(relation);
        if !out.success {
            out.failure = Some(format!(
                "after release the {} relation is {:?}",
                relation.group().word(),
                labels.get(relation.group()).map(Relation::name)
            ));
        }
        Ok(out)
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

/// Every trial, and the success rate per task.
pub type TrialsAndRates = (Vec<Trial>, Vec<(String, f64)>);

/// `trials` seeded trials of each task (streams 5000 + 100 * task + trial, unseen by
/// the demo sets); returns them and the success rate per task.
pub fn run_trials(
    r: &mut Repeater,
    trials: usize,
    seed: u64,
    mut progress: impl FnMut(&Trial),
) -> Result<TrialsAndRates, String> {
    let mut all = Vec::new();
    let mut rates = Vec::new();
    for (ti, (task, relation)) in TASKS.iter().enumerate() {
        let mut ok = 0;
        for t in 0..trials {
            let trial = r.trial(task, *relation, 5000 + 100 * ti as u64 + t as u64, seed)?;
            ok += usize::from(trial.success);
            progress(&trial);
            all.push(trial);
        }
        rates.push((task.to_string(), ok as f64 / trials.max(1) as f64));
    }
    Ok((all, rates))
}
