//! Scripted demonstrations (docs/method.md sections 4 and 6) with their ground truth.
//!
//! - repetitive: six behaviours, 5 demos each: a large referent at the origin, three
//!   objects moving one after the other along one group;
//! - chained: C-shape, off-on-off, jump over, 8 demos each, two objects, each step held
//!   for several frames; three of every eight add a two-object stack in front of the
//!   path, so the mover is hidden for a moment;
//! - robot: the three PR2 tasks, 20 training and 10 test demos each, in `base_link`
//!   metres on a table within the right arm's reach; the held object moves along a
//!   minimum-jerk Cartesian path with hand tremor; the gripper pose is recorded every
//!   frame; the first and last 2 s are labelled, the middle is not.
//!
//! A set is `frames.bin` (every frame of every demo, see [`shared::dataset`]) and
//! `demos.json`: per demo its frames, target, referent, split and the plan Y (the
//! changes of label of each moving object, in order). Per frame, `frames.bin` holds S
//! (which objects move to the next frame) and the symbolic state of every pair.

use crate::geometry::scene::Geometry as _;
use std::path::Path;

use shared::dataset::{Behaviour, DemoIndex, DemoInfo, PlanStep, RobotTask, SetKind, Split};
use shared::dataset::{Frame, Kind, write_frames};
use shared::{Colour, ConceptGroup, Material, Relation, Shape, Size};

use crate::demonstration::natural;
use crate::demonstration::natural_repetitive::{self, RepetitiveSpec};
use crate::demonstration::script::{Motion, Step, Timing, moving_mask, play};
use crate::demonstration::script_file::DemoSpec;
use crate::geometry::random::Rng;
use crate::geometry::scene::{Domain, Scene, SceneObject};
use crate::labels::dataset::{NOISE_STREAM, frame_of};
use crate::labels::labeller::{LabelConfig, Labeller};
use crate::sensing::arm_in_view::{ArmInView, ArmSource};
use crate::sensing::camera::{Camera, V3};
use crate::sensing::renderer::Renderer;
use crate::sensing::sensor_noise::SensorNoise;
use logging::progress;
use shared::dataset::Image;

/// Frames per second of every demo.
pub(crate) const FPS: u32 = 10;

struct Script {
    behaviour: Behaviour,
    split: Split,
    scene: Scene,
    steps: Vec<Step>,
    target: u8,
    referent: u8,
    occluded: bool,
    instruction: String,
    noise: f32,
    /// Robot demos: frames at the start and end that carry labels (the rest do not);
    /// `None` labels every frame.
    labelled_ends: Option<usize>,
    /// Robot demos: the held object's index, whose pose the gripper follows.
    held: Option<usize>,
    /// The designed plan of a natural or file script (the truth Y), per mover id in the
    /// order they move; `None` reads Y from the labels.
    designed: Option<Vec<(u8, Vec<Relation>)>>,
}

impl Script {
    /// A BlocksWorld script: test split, unlabelled ends, no tremor, nothing held; its
    /// instruction is written from its plan once the plan is known.
    fn blocksworld(behaviour: Behaviour, objects: Vec<SceneObject>, steps: Vec<Step>, occluded: bool) -> Script {
        Script {
            behaviour,
            split: Split::Test,
            scene: Scene { domain: Domain::BlocksWorld, objects },
            steps,
            target: 2,
            referent: 1,
            occluded,
            instruction: String::new(),
            noise: 0.0,
            labelled_ends: None,
            held: None,
            designed: None,
        }
    }

    /// A natural or file script: its mover runs its path, holding between segments.
    fn from_spec(spec: &DemoSpec) -> Script {
        let mut steps = vec![Step::Hold(spec.hold)];
        for (m, &n) in spec.path.iter().zip(&spec.frames) {
            steps.push(Step::Move(spec.mover, *m, n, spec.timing.law()));
            steps.push(Step::Hold(spec.hold));
        }
        let mut s = Script::blocksworld(spec.behaviour, spec.objects.clone(), steps, spec.occluded);
        s.target = spec.objects[spec.mover].id;
        s.referent = spec.referent;
        s.designed = Some(vec![(s.target, spec.plan.clone())]);
        s
    }

    /// A natural repetitive script: each mover in turn runs its move, holding between.
    fn from_repetitive(spec: &RepetitiveSpec) -> Script {
        let mut steps = vec![Step::Hold(spec.hold)];
        for &(i, m, n) in &spec.moves {
            steps.push(Step::Move(i, m, n, Timing::Constant));
            steps.push(Step::Hold(spec.hold));
        }
        let mut s = Script::blocksworld(spec.behaviour, spec.objects.clone(), steps, false);
        s.designed = Some(spec.plan.clone());
        s
    }
}

fn bw(id: u8, shape: Shape, colour: Colour, size: Size, material: Material, x: f32, y: f32) -> SceneObject {
    crate::geometry::scene::placed(Domain::BlocksWorld, id, shape, colour, size, material, x, y)
}

const COLOURS: [Colour; 4] = [Colour::Red, Colour::Blue, Colour::Green, Colour::Yellow];

fn random_block(rng: &mut Rng, id: u8, size: Size, x: f32, y: f32) -> SceneObject {
    let shape = rng.pick(&[Shape::Cube, Shape::Cylinder, Shape::Sphere]);
    bw(id, shape, rng.pick(&COLOURS), size, rng.pick(&[Material::Rubber, Material::Metal]), x, y)
}

fn at(o: &SceneObject, dx: f32, dy: f32, dz: f32) -> V3 {
    V3::new(o.centre[0] + dx, o.centre[1] + dy, o.centre[2] + dz)
}

/// Resting centre of `o` on top of `base`, offset horizontally.
fn on_top(o: &SceneObject, base: &SceneObject, dx: f32, dy: f32) -> V3 {
    let d = Domain::BlocksWorld;
    V3::new(base.centre[0] + dx, base.centre[1] + dy, base.centre[2] + base.top_above_centre(d) + o.below_centre(d))
}

fn repetitive(behaviour: Behaviour, k: usize, seed: u64) -> Script {
    let mut rng = Rng::new(seed, 1000 + k as u64);
    let move_frames = 12;
    let hold = 3;
    let referent = if behaviour == Behaviour::OutIn {
        bw(1, Shape::Tray, Colour::Gray, Size::Large, Material::Rubber, 0.0, 0.0)
    } else {
        let mut r = random_block(&mut rng, 1, Size::Large, 0.0, 0.0);
        if behaviour == Behaviour::OffOn {
            r.shape = Shape::Cube;
        }
        r
    };
    let mut objects = vec![referent];
    let mut steps = vec![Step::Hold(hold)];
    for m in 0..3u8 {
        let (o, motion) = repetitive_mover(behaviour, m, &mut rng, &objects, &steps);
        objects.push(o);
        steps.push(Step::Move(usize::from(m) + 1, motion, move_frames, Timing::MinJerk));
        steps.push(Step::Hold(hold));
    }
    Script::blocksworld(behaviour, objects, steps, false)
}

/// Mover `m` (0..3) of a repetitive demo and its move, given the objects and steps
/// so far (a tower's next mover lands on the last one's end).
fn repetitive_mover(
    behaviour: Behaviour,
    m: u8,
    rng: &mut Rng,
    objects: &[SceneObject],
    steps: &[Step],
) -> (SceneObject, Motion) {
    let j = |rng: &mut Rng| rng.range(-0.15, 0.15);
    let id = m + 2;
    let lane = [-1.4f32, 1.4, 2.6][usize::from(m)];
    match behaviour {
        Behaviour::LeftRight => {
            let o = {
                let (x, y) = (-2.0 + j(rng), lane + j(rng));
                random_block(rng, id, Size::Small, x, y)
            };
            let to = at(&o, 4.0, 0.0, 0.0);
            (o, Motion::Line(to))
        }
        Behaviour::FrontBehind => {
            let o = {
                let (x, y) = (lane - 1.0 + j(rng), -3.0 + j(rng));
                random_block(rng, id, Size::Small, x, y)
            };
            // To y = 2.6: past the referent far enough to stay in view over it.
            let to = at(&o, 0.0, 5.6, 0.0);
            (o, Motion::Line(to))
        }
        Behaviour::BelowAbove => {
            let a = [0.0f32, 2.1, 4.2][usize::from(m)];
            let o = random_block(rng, id, Size::Small, 1.3 * a.cos(), 1.3 * a.sin());
            let to = at(&o, 0.0, 0.0, 2.0);
            (o, Motion::Line(to))
        }
        Behaviour::FarClose => {
            // Toward the referent from the front half, so no mover ends hidden behind it.
            let a = [-0.3f32, 3.4, 4.4][usize::from(m)] + j(rng);
            let r0 = 3.2 + j(rng).abs();
            let o = random_block(rng, id, Size::Small, r0 * a.cos(), r0 * a.sin());
            // Next to the referent (0.9-0.98 apart, 1.0 at most between centres):
            // close, clear of the close threshold (1.3) by 0.3.
            let r1 = 0.9 + 0.5 * j(rng).abs();
            (o, Motion::Line(V3::new(r1 * a.cos(), r1 * a.sin(), 0.3)))
        }
        Behaviour::OffOn => tower_mover(m, rng, objects, steps),
        _ => {
            // out-in: small objects into the tray at separate spots.
            let a = [0.0f32, 2.1, 4.2][usize::from(m)];
            let o = random_block(rng, id, Size::Small, 2.4 * a.cos(), 2.4 * a.sin());
            let spot = [(-0.35f32, -0.3f32), (0.35, -0.3), (0.0, 0.35)][usize::from(m)];
            let tray = &objects[0];
            let floor = tray.centre[2] + tray.top_above_centre(Domain::BlocksWorld);
            let to = V3::new(spot.0, spot.1, floor + o.below_centre(Domain::BlocksWorld));
            (o, Motion::Arc(to, 1.0))
        }
    }
}

/// Mover `m` of an off-on demo: a tower, each mover landing on the previous top.
fn tower_mover(m: u8, rng: &mut Rng, objects: &[SceneObject], steps: &[Step]) -> (SceneObject, Motion) {
    let j = |rng: &mut Rng| rng.range(-0.15, 0.15);
    let a = [0.5f32, 2.6, 4.6][usize::from(m)];
    let mut o = random_block(rng, m + 2, Size::Small, 2.0 * a.cos(), 2.0 * a.sin());
    o.shape = if m < 2 { Shape::Cube } else { rng.pick(&[Shape::Cube, Shape::Sphere]) };
    o.centre[2] = Domain::BlocksWorld.table_z() + o.below_centre(Domain::BlocksWorld);
    let base = *objects.last().expect("referent first");
    let base_top = if m == 0 { base } else { final_position(objects, steps, objects.len() - 1) };
    let to = on_top(&o, &base_top, j(rng) * 0.5, j(rng) * 0.5);
    (o, Motion::Arc(to, 1.0))
}

/// Where object `k` ends up after the steps so far (its last move's target).
fn final_position(objects: &[SceneObject], steps: &[Step], k: usize) -> SceneObject {
    let mut o = objects[k];
    for s in steps {
        if let Step::Move(i, Motion::Line(to) | Motion::Arc(to, _) | Motion::Turn(to, _), _, _) = *s
            && i == k
        {
            o.centre = [to.x, to.y, to.z];
        }
    }
    o
}

/// Chained demo `k` of a behaviour; `stream` picks its random stream.
fn chained(behaviour: Behaviour, k: usize, stream: u64, seed: u64) -> Script {
    let mut rng = Rng::new(seed, stream);
    let move_frames = 12;
    let hold = 5;
    // The referent is the mover's size, so that beside it the mover is neither below
    // nor above it (level, clear of the labeller's threshold): a small mover beside a
    // large block is "below" it by size alone, within a hair of the threshold, which
    // the model reads at some moments and not at others.
    let mut referent = random_block(&mut rng, 1, Size::Small, 0.0, 0.0);
    referent.shape = Shape::Cube;
    let (mover, waypoints) = chained_path(behaviour, &mut rng, &referent);
    let occluded = k >= 5;
    let mut objects = vec![referent, mover];
    if occluded {
        occluders(behaviour, &mut rng, &mut objects, &waypoints);
    }
    let mut steps = vec![Step::Hold(hold)];
    for w in waypoints {
        steps.push(Step::Move(1, w, move_frames, Timing::MinJerk));
        steps.push(Step::Hold(hold));
    }
    Script::blocksworld(behaviour, objects, steps, occluded)
}

/// A chained demo's mover and its waypoints around `referent`.
fn chained_path(behaviour: Behaviour, rng: &mut Rng, referent: &SceneObject) -> (SceneObject, Vec<Motion>) {
    let j = |rng: &mut Rng| rng.range(-0.2, 0.2);
    match behaviour {
        Behaviour::CShape => {
            // Corners 2.2 +- 0.1 and 2.4 +- 0.1 from the referent: every corner is far
            // (3.1 or more, the far threshold is 2.7) and clear of left/right and
            // front/behind, so the plan is behind, right, front and nothing else.
            let x = 2.2 + 0.5 * j(rng);
            let front = -2.4 + 0.5 * j(rng);
            let o = random_block(rng, 2, Size::Small, -x, front);
            let z = o.centre[2];
            let back = 2.4 + 0.5 * j(rng);
            (
                o,
                vec![
                    Motion::Line(V3::new(-x, back, z)),
                    Motion::Line(V3::new(x, back, z)),
                    Motion::Line(V3::new(x, front, z)),
                ],
            )
        }
        Behaviour::OffOnOff => {
            // Start and end 1.8 +- 0.1 and 1.3 +- 0.1 off the referent: clearly left and
            // front, then right and behind, and 2.2-2.4 away (inside the far/close
            // unknown band, clear of both thresholds).
            let mut o = {
                let (x, y) = (-1.8 + 0.5 * j(rng), -1.3 + 0.5 * j(rng));
                random_block(rng, 2, Size::Small, x, y)
            };
            o.shape = Shape::Cube;
            let top = on_top(&o, referent, j(rng) * 0.5, j(rng) * 0.5);
            let away = V3::new(1.8 + 0.5 * j(rng), 1.3 + 0.5 * j(rng), o.centre[2]);
            (o, vec![Motion::Arc(top, 1.0), Motion::Arc(away, 1.0)])
        }
        _ => {
            // jump over: up, across, down, beside a referent of the mover's size. Rests
            // 1.6 +- 0.1 left and right of it, level with it and 0.1 at most off its
            // front-behind line (the thresholds are 0.25); across 1.6 +- 0.05 above it.
            // The far/close unknown band (1.3 to 2.7) holds the whole path with 0.25 to
            // spare: 1.5-1.7 at rest, 1.55-1.65 over the top, 2.4 at most at the high
            // corners (2.0 out and 1.9 up, as before, came within 0.2 of "far").
            let o = {
                let (x, y) = (-1.6 + 0.5 * j(rng), 0.5 * j(rng));
                random_block(rng, 2, Size::Small, x, y)
            };
            let h = 1.6 + 0.25 * j(rng);
            let across = -2.0 * o.centre[0];
            let path = vec![
                Motion::Line(at(&o, 0.0, 0.0, h)),
                Motion::Line(at(&o, across, 0.0, h)),
                Motion::Line(at(&o, across, 0.0, 0.0)),
            ];
            (o, path)
        }
    }
}

/// The occluders of an occluded chained demo, added to `objects` (referent, mover).
fn occluders(behaviour: Behaviour, rng: &mut Rng, objects: &mut Vec<SceneObject>, waypoints: &[Motion]) {
    // A block or two-block stack near the path. The camera is at -y looking down at
    // about 35 degrees, so a block hides what is low behind it: c-shape, one large
    // block in front of the move across (right of the referent) hides the mover for
    // a few frames mid-move; off-on-off, one large block in front of the mover's
    // start and to its right hides a third of it at rest and half of it as the
    // first arc rises, and leaves the small referent in view (a taller stack there
    // hides the referent, a small block, behind it). A jump-over mover
    // crosses 1.6 units above its rests, too close beside the referent for a stack
    // in front to hide the path without hiding the rests or the referent, so there
    // the stack stands behind the referent as a distractor that the mover passes in
    // front of. The visible fractions the ground truth uses are checked in
    // hil-sim/tests/demos.rs.
    let m = V3::from(objects[1].centre);
    let back = match waypoints.first() {
        Some(Motion::Line(p)) => p.y,
        _ => m.y,
    };
    let (p, height) = match behaviour {
        Behaviour::CShape => (V3::new(0.5, back - 0.9, 0.0), 1),
        Behaviour::OffOnOff => (V3::new(m.x + 1.0, m.y - 0.35, 0.0), 1),
        _ => (V3::new(0.0, 1.5, 0.0), 2),
    };
    let mut below: Option<SceneObject> = None;
    for level in 0..height {
        let shape = if level == 0 { Shape::Cube } else { Shape::Cylinder };
        let colour = if level == 0 { Colour::Gray } else { rng.pick(&COLOURS) };
        let mut o = bw(3 + level as u8, shape, colour, Size::Large, Material::Rubber, p.x, p.y);
        if let Some(b) = &below {
            o.centre[2] = b.centre[2] + b.top_above_centre(Domain::BlocksWorld) + o.below_centre(Domain::BlocksWorld);
        }
        below = Some(o);
        objects.push(o);
    }
}

fn robot_object(id: u8, shape: Shape, colour: Colour, x: f32, y: f32) -> SceneObject {
    crate::geometry::scene::placed(Domain::Robot, id, shape, colour, Size::Large, Material::Rubber, x, y)
}

/// A cup lying on its side with its opening toward a horizontal direction.
fn lying_cup(id: u8, colour: Colour, x: f32, y: f32, facing: V3) -> SceneObject {
    let mut c = robot_object(id, Shape::Cup, colour, x, y);
    let f = V3::new(facing.x, facing.y, 0.0).normalize();
    c.facing = [f.x, f.y, 0.0];
    c.centre[2] = Domain::Robot.table_z() + c.below_centre(Domain::Robot);
    c
}

/// Robot training demos per task in the paper's protocol (and 10 test demos).
pub const ROBOT_TRAIN: usize = 20;
/// The most robot training demos per task a set can have (each demo owns a random stream
/// in a block of 100 per task; the 10 test demos are numbers 20 to 29).
pub(crate) const ROBOT_TRAIN_MAX: usize = 90;

/// The random stream, beside a robot demo's own, that decides its near start.
const NEAR_STREAM: u64 = 1 << 40;

/// The fraction of "on" and "in" training demos that start near the referent.
const NEAR_FRACTION: f32 = 1.0 / 3.0;

/// Moves the cube `cube` to a start beside `referent`: its edge 0 to 8 cm from the
/// referent's, within 60 degrees of the side it was drawn on (the work area's side;
/// beyond the referent is out of the camera's view). Chosen before any model saw such
/// a set: the labeller calls all of these "off" and "out", the states a missed placing
/// leaves.
fn near_start(cube: &mut SceneObject, referent: &SceneObject, rng: &mut Rng) {
    use std::f32::consts::{FRAC_PI_3, SQRT_2};
    let r = referent.radius + cube.radius * SQRT_2 + rng.range(0.0, 0.08);
    let side = (cube.centre[1] - referent.centre[1]).atan2(cube.centre[0] - referent.centre[0]);
    let a = side + rng.range(-FRAC_PI_3, FRAC_PI_3);
    cube.centre[0] = referent.centre[0] + r * a.cos();
    cube.centre[1] = referent.centre[1] + r * a.sin();
}

/// Robot demo `k` of a task (20 to 29 are the test demos, the rest train; numbers 30 and
/// up exist only in sets made with more training demos, so the first 30 are the same in
/// every set of a seed); `stream` picks its random stream. `near`: a training demo of
/// "on" or "in" may start beside the referent ([`SetOptions::near_starts`]), drawn from
/// a stream of its own so every other demo stays as it was.
fn robot(task: RobotTask, k: usize, stream: u64, seed: u64, near: bool) -> Script {
    let test = (ROBOT_TRAIN..ROBOT_TRAIN + 10).contains(&k);
    let mut near_rng = Rng::new(seed, stream | NEAR_STREAM);
    let near = near && !test && task != RobotTask::Facing && near_rng.chance(NEAR_FRACTION);
    let mut rng = Rng::new(seed, stream);
    let fps = FPS as usize;
    let ends = 2 * fps;
    let motion_frames = 3 * fps + rng.below(fps);
    let d = Domain::Robot;
    let j = |rng: &mut Rng, s: f32| rng.range(-s, s);
    let (objects, held, motion, instruction): (Vec<SceneObject>, usize, Motion, &str) = match task {
        RobotTask::On => {
            let mut cube =
                robot_object(1, Shape::Cube, Colour::Red, 0.50 + j(&mut rng, 0.04), -0.09 + j(&mut rng, 0.04));
            let cup = robot_object(2, Shape::Cup, Colour::Purple, 0.64 + j(&mut rng, 0.04), -0.27 + j(&mut rng, 0.05));
            if near {
                near_start(&mut cube, &cup, &mut near_rng);
            }
            let to = V3::new(
                cup.centre[0] + j(&mut rng, 0.01),
                cup.centre[1] + j(&mut rng, 0.01),
                cup.centre[2] + cup.top_above_centre(d) + cube.below_centre(d),
            );
            (vec![cube, cup], 0, Motion::Arc(to, 0.12), robot_instruction(RobotTask::On))
        }
        RobotTask::Facing => {
            let (cups, turn) = facing_cups(&mut rng);
            (cups, 0, turn, robot_instruction(RobotTask::Facing))
        }
        _ => {
            let mut cube =
                robot_object(1, Shape::Cube, Colour::Yellow, 0.50 + j(&mut rng, 0.04), -0.09 + j(&mut rng, 0.04));
            let bowl =
                robot_object(2, Shape::Bowl, Colour::Purple, 0.64 + j(&mut rng, 0.04), -0.27 + j(&mut rng, 0.05));
            if near {
                near_start(&mut cube, &bowl, &mut near_rng);
            }
            // The cube's corners touch the bowl's shell a little above its lowest point.
            let half_diag = cube.radius * 2f32.sqrt();
            let bottom = bowl.centre[2] - (bowl.radius * bowl.radius - half_diag * half_diag).sqrt();
            let to = V3::new(bowl.centre[0], bowl.centre[1], bottom + cube.below_centre(d));
            (vec![cube, bowl], 0, Motion::Arc(to, 0.12), robot_instruction(RobotTask::In))
        }
    };
    Script {
        behaviour: task.into(),
        split: if test { Split::Test } else { Split::Train },
        scene: Scene { domain: d, objects },
        steps: vec![Step::Hold(ends), Step::Move(held, motion, motion_frames, Timing::MinJerk), Step::Hold(ends)],
        target: 1,
        referent: 2,
        occluded: false,
        instruction: instruction.into(),
        noise: 0.002,
        labelled_ends: Some(ends),
        held: Some(held),
        designed: None,
    }
}

/// The facing task's cups (the held one turned 90 to 180 degrees away from the other)
/// and the held cup's turn toward the other.
fn facing_cups(rng: &mut Rng) -> (Vec<SceneObject>, Motion) {
    let j = |rng: &mut Rng, s: f32| rng.range(-s, s);
    let other = V3::new(0.64 + j(rng, 0.04), -0.28 + j(rng, 0.04), 0.0);
    let start = V3::new(0.52 + j(rng, 0.04), -0.10 + j(rng, 0.04), 0.0);
    let toward = other - start;
    // The held cup starts turned away (90 to 180 degrees off).
    let off = rng.range(std::f32::consts::FRAC_PI_2, std::f32::consts::PI) * if rng.chance(0.5) { 1.0 } else { -1.0 };
    let (c, s) = (off.cos(), off.sin());
    let away = V3::new(toward.x * c - toward.y * s, toward.x * s + toward.y * c, 0.0);
    let blue = lying_cup(1, Colour::Blue, start.x, start.y, away);
    let purple = lying_cup(2, Colour::Purple, other.x, other.y, -toward);
    let to = V3::new(start.x + 0.3 * toward.x, start.y + 0.3 * toward.y, blue.centre[2]);
    (vec![blue, purple], Motion::Turn(to, toward.normalize()))
}

/// The natural chained demonstrations of a seed, as scripts (what a chained set of
/// that seed records).
pub fn natural_chained(seed: u64) -> Vec<DemoSpec> {
    let mut out = Vec::new();
    for (bi, &b) in CHAINED.iter().enumerate() {
        for k in 0..8 {
            out.push(natural::chained(b, k, 2000 + 100 * bi as u64 + k as u64, seed));
        }
    }
    out
}

/// The chained behaviours, in a set's order.
const CHAINED: [Behaviour; 3] = [Behaviour::CShape, Behaviour::OffOnOff, Behaviour::JumpOver];

/// What a user asks for each robot task, in the words the world's robot scenes fit
/// (their demos and trial scenes: a red cube and a purple cup, two cups, a yellow cube
/// and a purple bowl).
pub const fn robot_instruction(task: RobotTask) -> &'static str {
    match task {
        RobotTask::On => "put the red cube on the purple cup",
        RobotTask::Facing => "turn the blue cup to face the purple cup",
        RobotTask::In => "put the yellow cube in the purple bowl",
    }
}

/// How a set's demonstrations are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Style {
    /// The authors' setting (`natural.rs`, `natural_repetitive.rs`); the truth is the
    /// designed plan. Chained and repetitive sets: the robot set has one style, its
    /// scripts.
    #[default]
    Natural,
    /// The scripts the project's figures before natural demonstrations came from,
    /// every rest placed clear of every threshold; the truth is read from the labels.
    Scripted,
}

impl Style {
    /// Both styles.
    pub const ALL: [Style; 2] = [Style::Natural, Style::Scripted];

    /// Its command-line word.
    pub fn word(self) -> &'static str {
        match self {
            Style::Natural => "natural",
            Style::Scripted => "scripted",
        }
    }

    /// The style a word names.
    pub fn from_word(w: &str) -> Option<Style> {
        Style::ALL.into_iter().find(|s| s.word() == w)
    }
}

/// The scripts of a set.
fn scripts(o: &SetOptions, robot_train: usize) -> Vec<Script> {
    let (kind, seed) = (o.kind, o.seed);
    if let Some(specs) = &o.specs {
        return specs.iter().map(Script::from_spec).collect();
    }
    if kind == SetKind::Chained && o.style == Style::Natural {
        return natural_chained(seed).iter().map(Script::from_spec).collect();
    }
    if kind == SetKind::Repetitive && o.style == Style::Natural {
        let labeller = Labeller::new(&o.labels, Domain::BlocksWorld);
        let mut out = Vec::new();
        for (bi, b) in Behaviour::of(SetKind::Repetitive).enumerate() {
            for k in 0..5 {
                let stream = 4000 + 100 * bi as u64 + k as u64;
                out.push(Script::from_repetitive(&natural_repetitive::repetitive(b, stream, seed, &labeller)));
            }
        }
        return out;
    }
    let mut out = Vec::new();
    match kind {
        SetKind::Repetitive => {
            for b in Behaviour::of(SetKind::Repetitive) {
                for k in 0..5 {
                    out.push(repetitive(b, out.len(), seed));
                    let _ = k;
                }
            }
        }
        SetKind::Chained => {
            for (bi, &b) in CHAINED.iter().enumerate() {
                for k in 0..8 {
                    out.push(chained(b, k, 2000 + 100 * bi as u64 + k as u64, seed));
                }
            }
        }
        SetKind::Robot => {
            // The paper's 30 per task first, the extra training demos after all of
            // them: a demo's place in the set keys its tremor and camera noise, so the
            // first 90 are the same whatever `robot_train` is.
            let extra = robot_train.clamp(ROBOT_TRAIN, ROBOT_TRAIN_MAX) - ROBOT_TRAIN;
            for ks in [0..ROBOT_TRAIN + 10, ROBOT_TRAIN + 10..ROBOT_TRAIN + 10 + extra] {
                for (ti, &t) in RobotTask::ALL.iter().enumerate() {
                    for k in ks.clone() {
                        out.push(robot(t, k, 3000 + 100 * ti as u64 + k as u64, seed, o.near_starts));
                    }
                }
            }
        }
    }
    out
}

/// The gripper pose holding an object: the tool frame at the object's centre, pointing
/// down (pitch pi/2), yawed with a cup's opening.
fn gripper_pose(o: &SceneObject) -> [f32; 6] {
    let yaw = if o.shape == Shape::Cup { o.facing[1].atan2(o.facing[0]) } else { o.yaw };
    [o.centre[0], o.centre[1], o.centre[2], 0.0, std::f32::consts::FRAC_PI_2, yaw]
}

use shared::dataset::{MIN_HOLD, VISIBLE_ENOUGH};

/// The plan Y of a demo, from `labels` (per frame, every pair's labels by the set's
/// [`Labeller`], the one the training labels come from) and `visible` (per frame, each object's visible
/// fraction of its unoccluded mask). For every mover (an object other than the referent
/// that moves in the demo) and every group that applies to (mover, referent): the label
/// last *seen* is the last known label on a frame where the mover was visible enough
/// ([`VISIBLE_ENOUGH`]) and held for [`MIN_HOLD`] seen frames; a step is a seen label
/// that differs from the one seen before, dated to its first frame.
/// So a label that drops to unknown and returns is no step, a change made behind an
/// occluder is a step on the frame the mover is seen again, and the labels seen before
/// the mover's first move are its start, not steps. Steps are in the order of the moves
/// they belong to (a step belongs to its mover's last move that began at or before its
/// frame), and within one move in group order: a move's effects are one set, as the
/// runtime's explainer keeps them (`runtime_core::explain`).
pub(crate) fn plan_of(
    frames: &[Frame],
    labels: &[Vec<(u8, u8, shared::RelationSet)>],
    visible: &[Vec<f32>],
    groups: &[ConceptGroup],
    referent: u8,
) -> Vec<PlanStep> {
    let Some(first) = frames.first() else { return Vec::new() };
    let mut plan = Vec::new();
    for (k, o) in first.objects.iter().enumerate() {
        let moves: Vec<bool> = frames.iter().map(|f| f.moving >> k & 1 == 1).collect();
        let Some(start) = moves.iter().position(|&m| m) else { continue };
        let Some(r) = first.objects.iter().find(|r| r.id == referent) else { continue };
        if o.id == referent {
            continue;
        }
        for &g in groups.iter().filter(|g| g.applies(o.shape, r.shape)) {
            let mut seen: Option<Relation> = None;
            let mut run: Option<(Relation, usize, usize)> = None;
            for t in 0..frames.len() {
                if visible[t].get(k).copied().unwrap_or(0.0) < VISIBLE_ENOUGH {
                    continue;
                }
                let now = labels[t].iter().find(|p| p.0 == o.id && p.1 == referent).and_then(|p| p.2.get(g));
                run = match (now, run) {
                    (Some(x), Some((y, since, n))) if x == y => Some((y, since, n + 1)),
                    (Some(x), _) => Some((x, t, 1)),
                    (None, _) => None,
                };
                let Some((to, since, n)) = run else { continue };
                if n < MIN_HOLD || seen == Some(to) {
                    continue;
                }
                if since > start {
                    plan.push(PlanStep { frame: since, target: o.id, referent, group: g, from: seen, to });
                }
                seen = Some(to);
            }
        }
    }
    let order = |p: &PlanStep| {
        let k = first.objects.iter().position(|o| o.id == p.target).unwrap_or(0);
        let moving = |t: usize| frames[t].moving >> k & 1 == 1;
        let began = (0..=p.frame.min(frames.len() - 1)).rev().find(|&t| moving(t) && (t == 0 || !moving(t - 1)));
        (began, k, groups.iter().position(|g| *g == p.group))
    };
    plan.sort_by_cached_key(order);
    plan
}

/// A designed plan as steps of `target`, each dated as the labels read it (the first
/// read step to that label after the previous one's), no earlier than the step before;
/// a step the labels never read (hidden behind an occluder) takes the previous step's
/// frame, or the mover's first moving frame.
fn dated(designed: &[Relation], read: &[PlanStep], frames: &[Frame], target: u8, referent: u8) -> Vec<PlanStep> {
    let k = frames.first().and_then(|f| f.objects.iter().position(|o| o.id == target)).unwrap_or(0);
    let mut at = frames.iter().position(|f| f.moving >> k & 1 == 1).unwrap_or(0);
    let mut from = 0;
    designed
        .iter()
        .map(|&to| {
            let hit = read[from.min(read.len())..].iter().position(|p| p.target == target && p.to == to);
            let prev = match hit {
                Some(i) => {
                    let p = &read[from + i];
                    from += i + 1;
                    at = at.max(p.frame);
                    p.from
                }
                None => None,
            };
            PlanStep { frame: at, target, referent, group: to.group(), from: prev, to }
        })
        .collect()
}

/// Each object's visible fraction in `image`: its mask's pixels over those it has when
/// rendered alone (1 where it has none alone: off screen counts as nothing to judge).
fn visible_fractions(scene: &Scene, image: &Image, camera: &Camera, renderer: &mut Renderer) -> Vec<f32> {
    scene
        .objects
        .iter()
        .map(|o| {
            let alone = Scene { domain: scene.domain, objects: vec![*o] };
            let mut solo = Image::new(image.width, image.height);
            renderer.render(&alone, camera, &mut solo);
            let full = solo.instance.iter().filter(|&&i| i == o.id).count();
            let seen = image.instance.iter().filter(|&&i| i == o.id).count();
            if full == 0 { 0.0 } else { seen as f32 / full as f32 }
        })
        .collect()
}

/// "move the small red cube right of the large blue cube": the last plan step of the
/// first mover, as a command the `shared` grammar parses.
fn instruction_from(plan: &[PlanStep], scene: &Scene) -> String {
    let Some(step) = plan.iter().rev().find(|p| p.target == 2).or(plan.last()) else { return String::new() };
    let (Some(t), Some(r)) = (scene.object(step.target), scene.object(step.referent)) else { return String::new() };
    let to = step.to;
    let mut relations = shared::RelationSet::EMPTY;
    relations.set(to.group(), Some(to));
    let i = shared::Instruction {
        mood: shared::Mood::Command(shared::Verb::Move),
        target: crate::geometry::description::naming(t),
        relations,
        referent: crate::geometry::description::naming(r),
    };
    i.to_string()
}

/// What renders a set's demos: the labeller, camera and renderer of its domain.
struct Recorder {
    kind: SetKind,
    seed: u64,
    side: usize,
    noise: SensorNoise,
    labeller: Labeller,
    camera: Camera,
    renderer: Renderer,
    /// The arm in view, when the set shows it.
    arm: Option<ArmInView>,
}

impl Recorder {
    fn new(kind: SetKind, seed: u64, side: usize, config: &LabelConfig, noise: SensorNoise) -> Recorder {
        let domain = Domain::of_set(kind);
        Recorder {
            kind,
            seed,
            side,
            noise,
            labeller: Labeller::new(config, domain),
            camera: Camera::for_domain(domain, side, side),
            renderer: Renderer::default(),
            arm: None,
        }
    }

    /// The same with the arm in view of a robot set's demos.
    fn with_arm(mut self, arm: Option<ArmSource>) -> Recorder {
        if let Some(source) = arm
            && self.kind == SetKind::Robot
        {
            self.arm = Some(ArmInView::new(source()));
        }
        self
    }

    /// Plays and renders script `n`; its `DemoInfo` has `start` 0 and the name given.
    /// Frame `t` of demo `n`: rendered (the arm placed where it holds the mover), each
    /// object's visible fraction, the camera's noise, the labels (cleared between the
    /// labelled ends), the gripper pose.
    fn frame(&mut self, n: usize, t: usize, scenes: &[Scene], s: &Script) -> (Frame, Vec<f32>) {
        let scene = &scenes[t];
        let mut image = Image::new(self.side, self.side);
        if let (Some(a), Some(h)) = (self.arm.as_mut(), s.held) {
            self.renderer.set_robot(a.place(&gripper_pose(&scene.objects[h]), &scene.objects[h]));
        }
        self.renderer.render(scene, &self.camera, &mut image);
        // Each object alone, without the arm, is what it would show unoccluded.
        self.renderer.set_robot(&[]);
        let seen = visible_fractions(scene, &image, &self.camera, &mut self.renderer);
        let stream = NOISE_STREAM + ((n as u64) << 16) + t as u64;
        self.noise.apply(&mut image, Domain::of_set(self.kind), &mut Rng::new(self.seed, stream));
        let mut f = frame_of(scene, &self.labeller, image);
        f.moving = scenes.get(t + 1).map_or(0, |next| moving_mask(scene, next));
        if let Some(ends) = s.labelled_ends {
            f.labelled = t < ends || t + ends >= scenes.len();
            if !f.labelled {
                for p in f.pairs.iter_mut() {
                    p.2 = shared::RelationSet::EMPTY;
                }
                f.descriptions.iter_mut().for_each(String::clear);
            }
        }
        if let Some(h) = s.held {
            f.pose = gripper_pose(&scene.objects[h]);
        }
        (f, seen)
    }

    fn record(&mut self, n: usize, s: &Script, name: String) -> (Vec<Frame>, DemoInfo) {
        let mut rng = Rng::new(self.seed, 9000 + n as u64);
        let scenes = play(&s.scene, &s.steps, s.noise, &mut rng);
        let mut frames: Vec<Frame> = Vec::with_capacity(scenes.len());
        let mut visible = Vec::with_capacity(scenes.len());
        if let Some(a) = self.arm.as_mut() {
            a.start();
        }
        for t in 0..scenes.len() {
            let (f, seen) = self.frame(n, t, &scenes, s);
            visible.push(seen);
            frames.push(f);
        }
        // The plan is read from the labels of every frame, labelled or not, by the
        // labeller the training labels come from.
        let truth: Vec<_> = scenes.iter().map(|scene| self.labeller.label_scene(scene)).collect();
        let read = plan_of(&frames, &truth, &visible, self.kind.groups(), s.referent);
        let plan = match &s.designed {
            Some(designed) => {
                designed.iter().flat_map(|(target, d)| dated(d, &read, &frames, *target, s.referent)).collect()
            }
            None => read,
        };
        let truth_labels = truth.iter().map(|l| DemoInfo::pack_labels(l)).collect();
        let instruction =
            if s.instruction.is_empty() { instruction_from(&plan, &s.scene) } else { s.instruction.clone() };
        let info = DemoInfo {
            name,
            behaviour: s.behaviour,
            split: s.split,
            start: 0,
            frames: frames.len(),
            target: s.target,
            referent: s.referent,
            occluded: s.occluded,
            instruction,
            plan,
            visible,
            truth_labels,
        };
        (frames, info)
    }
}

/// How a demo set is made.
#[derive(Clone, Debug)]
pub struct SetOptions {
    /// Which set.
    pub kind: SetKind,
    /// The seed of every random stream.
    pub seed: u64,
    /// Image side.
    pub side: usize,
    /// The labeller's thresholds.
    pub labels: LabelConfig,
    /// Camera noise.
    pub noise: SensorNoise,
    /// Training demos per robot task ([`ROBOT_TRAIN`] to `ROBOT_TRAIN_MAX`; the pose
    /// regressor learns from more than the paper's 20; the test demos stay the same).
    pub robot_train: usize,
    /// How the chained demonstrations are drawn.
    pub style: Style,
    /// Robot set: a third of the "on" and "in" training demos start with the cube
    /// beside its referent (edge to edge 0 to 8 cm), so the training labels hold "off"
    /// and "out" near it too; test demos and trial scenes are unchanged.
    pub near_starts: bool,
    /// Demonstrations from a scripts file (`script_file`), in place of drawn ones.
    pub specs: Option<Vec<DemoSpec>>,
    /// Robot set: the arm holding the moved object is in view (placed at each frame's
    /// gripper pose by the poser this makes, the fingers closed on the object), as on
    /// the paper's robot; `None`, the object moves alone (the sets before 2026-12-24).
    pub arm: Option<ArmSource>,
    /// Show a progress bar.
    pub show_progress: bool,
}

impl SetOptions {
    /// A set of `kind` with the default labeller, camera noise, the paper's 20 robot
    /// training demos per task and no progress bar.
    pub fn new(kind: SetKind, seed: u64, side: usize) -> SetOptions {
        SetOptions {
            kind,
            seed,
            side,
            labels: LabelConfig::default(),
            noise: SensorNoise::CAMERA,
            robot_train: ROBOT_TRAIN,
            style: Style::Natural,
            near_starts: false,
            specs: None,
            arm: None,
            show_progress: false,
        }
    }

    /// The same with camera noise `noise`.
    pub fn with_noise(self, noise: SensorNoise) -> SetOptions {
        SetOptions { noise, ..self }
    }
}

/// Why a demo set was not made.
#[derive(Debug)]
pub enum DemosError {
    /// The options ask for what no set holds.
    Options(String),
    /// Writing the set failed.
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// `frames.bin` was not written.
    Frames(shared::dataset::FramesError),
}

impl std::fmt::Display for DemosError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DemosError::Options(m) => f.write_str(m),
            DemosError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            DemosError::Frames(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DemosError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DemosError::Options(_) => None,
            DemosError::Io { source, .. } => Some(source),
            DemosError::Frames(e) => Some(e),
        }
    }
}

/// How many demos the set `o` describes has.
pub fn demo_count(o: &SetOptions) -> usize {
    scripts(o, ROBOT_TRAIN).len()
}

/// One demo of a set, by index (as [`write_set`] would number it), rendered in memory.
pub fn record_one(o: &SetOptions, index: usize) -> Result<(Vec<Frame>, DemoInfo), DemosError> {
    let scripts = scripts(o, ROBOT_TRAIN);
    let s = scripts
        .get(index)
        .ok_or_else(|| DemosError::Options(format!("{} has {} demos, not {}", o.kind, scripts.len(), index + 1)))?;
    let k = scripts[..index].iter().filter(|x| x.behaviour == s.behaviour).count();
    let mut rec = Recorder::new(o.kind, o.seed, o.side, &o.labels, o.noise).with_arm(o.arm);
    Ok(rec.record(index, s, format!("{}-{k}", s.behaviour)))
}

/// Writes a demo set to `out`; returns its index.
pub fn write_set(out: &Path, o: &SetOptions) -> Result<DemoIndex, DemosError> {
    let robot_train = o.robot_train;
    if !(ROBOT_TRAIN..=ROBOT_TRAIN_MAX).contains(&robot_train) {
        return Err(DemosError::Options(format!(
            "--robot-train {robot_train}: between {ROBOT_TRAIN} and {ROBOT_TRAIN_MAX} training demos per task"
        )));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| DemosError::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let (kind, seed, side) = (o.kind, o.seed, o.side);
    let mut rec = Recorder::new(kind, seed, side, &o.labels, o.noise).with_arm(o.arm);
    if o.specs.is_some() && kind != SetKind::Chained {
        return Err(DemosError::Options(format!("--scripts makes chained sets, not {kind}")));
    }
    let scripts = scripts(o, robot_train);
    let bar = if o.show_progress { progress(scripts.len() as u64, "demos") } else { indicatif::ProgressBar::hidden() };
    let mut all = Vec::new();
    let mut demos: Vec<DemoInfo> = Vec::new();
    for (n, s) in scripts.iter().enumerate() {
        let name = format!("{}-{}", s.behaviour, demos.iter().filter(|d| d.behaviour == s.behaviour).count());
        let (frames, mut info) = rec.record(n, s, name);
        info.start = all.len();
        demos.push(info);
        all.extend(frames);
        bar.inc(1);
    }
    bar.finish();
    write_frames(&out.join("frames.bin"), side, Kind::Demos, seed, &all).map_err(DemosError::Frames)?;
    let index = DemoIndex { kind, seed, side, fps: FPS, groups: kind.groups().to_vec(), demos };
    let json = serde_json::to_string_pretty(&index).map_err(|e| DemosError::Options(e.to_string()))?;
    let path = out.join("demos.json");
    std::fs::write(&path, json + "\n").map_err(io(&path))?;
    Ok(index)
}

/// The starting scene of a robot task trial ("on", "facing" or "in"), drawn like the
/// test demos from random stream `stream` (use streams the demo sets do not, 5000 and
/// up, for unseen trials); the target is id 1 and the referent id 2.
pub fn robot_trial_scene(task: RobotTask, stream: u64, seed: u64) -> (Scene, String) {
    let s = robot(task, 20, stream, seed, false);
    (s.scene, s.instruction)
}
