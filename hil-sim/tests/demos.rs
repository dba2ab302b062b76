//! Demonstration sets: their shape (behaviours, counts, splits), the ground truth (S,
//! symbols, plan Y) against what the scripts do, labelling of robot demos, the gripper
//! pose, occlusion, and determinism.

use shared::dataset::{DemoSet, SetKind, Split};
use shared::{ConceptGroup, Relation};
use world::SensorNoise;
use world::{SetOptions, write_set};

fn set(kind: SetKind, seed: u64, name: &str) -> (testkit::TempDir, DemoSet) {
    set_at(kind, seed, name, 32)
}

fn set_at(kind: SetKind, seed: u64, name: &str, side: usize) -> (testkit::TempDir, DemoSet) {
    let dir = testkit::TempDir::new(name);
    write_set(&dir, &SetOptions::new(kind, seed, side)).unwrap();
    let s = DemoSet::open(&dir).unwrap();
    (dir, s)
}

#[test]
fn repetitive_behaviours_move_one_object_at_a_time_along_their_group() {
    for style in [world::Style::Natural, world::Style::Scripted] {
        repetitive_of(style);
    }
}

fn repetitive_of(style: world::Style) {
    let dir = testkit::TempDir::new("rep");
    write_set(&dir, &SetOptions { style, ..SetOptions::new(SetKind::Repetitive, 0, 32) }).unwrap();
    let s = DemoSet::open(&dir).unwrap();
    let natural = style == world::Style::Natural;
    assert_eq!(s.index.demos.len(), 30);
    let expect = [
        ("left-right", "left-right", "right"),
        ("front-behind", "front-behind", "behind"),
        ("below-above", "below-above", "above"),
        ("far-close", "far-close", "close"),
        ("off-on", "off-on", "on"),
        ("out-in", "out-in", "in"),
    ];
    for (behaviour, group, to) in expect {
        let demos: Vec<_> = s.index.demos.iter().filter(|d| d.behaviour.word() == behaviour).collect();
        assert_eq!(demos.len(), 5, "{behaviour}");
        for d in demos {
            let mut movers = std::collections::BTreeSet::new();
            for t in 0..d.frames {
                let f = s.frames.frame(d.start + t);
                assert!(f.moving.count_ones() <= 1, "{}: frame {t} moves {:#b}", d.name, f.moving);
                if f.moving != 0 {
                    movers.insert(f.moving);
                }
            }
            assert_eq!(movers.len(), 3, "{}: three objects move in turn", d.name);
            let reached: Vec<_> = d.plan.iter().filter(|p| p.group.word() == group && p.to.name() == to).collect();
            // Each of the three movers reaches the behaviour's label with respect to the
            // referent (the scripted tower of off-on: only the first lands on the
            // referent itself); a natural demo's plan is those steps alone, one a mover
            // in the order they move.
            let want = if behaviour == "off-on" && !natural { 1 } else { 3 };
            assert_eq!(reached.len(), want, "{}: plan {:?}", d.name, d.plan);
            if natural {
                let targets: Vec<u8> = d.plan.iter().map(|p| p.target).collect();
                assert_eq!((d.plan.len(), targets), (3, vec![2, 3, 4]), "{}: plan {:?}", d.name, d.plan);
            }
            // Moves in time order; within a move (one target), group order.
            let group = |p: &shared::dataset::PlanStep| s.index.groups.iter().position(|g| *g == p.group);
            assert!(
                d.plan.windows(2).all(|w| if w[0].target == w[1].target {
                    group(&w[0]) < group(&w[1]) || w[0].frame < w[1].frame
                } else {
                    w[0].frame <= w[1].frame
                }),
                "{}: {:?}",
                d.name,
                d.plan
            );
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn chained_plans_and_occlusion() {
    // Seed 7 beside seed 0: the occluders were placed looking at a few seeds' visibility.
    for seed in [0, 7] {
        chained_plans_and_occlusion_of(seed);
    }
}

fn chained_plans_and_occlusion_of(seed: u64) {
    let dir = testkit::TempDir::new("chained");
    let o = SetOptions { style: world::Style::Scripted, ..SetOptions::new(SetKind::Chained, seed, 64) };
    write_set(&dir, &o).unwrap();
    let s = DemoSet::open(&dir).unwrap();
    assert_eq!(s.index.demos.len(), 24);
    for d in &s.index.demos {
        let steps: Vec<(&str, &str)> = d.plan.iter().map(|p| (p.group.word(), p.to.name())).collect();
        let has = |g: &str, to: &str| steps.iter().position(|&(a, b)| a == g && b == to);
        match d.behaviour.word() {
            "c-shape" => {
                let (b, r, f) =
                    (has("front-behind", "behind"), has("left-right", "right"), has("front-behind", "front"));
                assert!(b < r && r < f && b.is_some(), "{}: {steps:?}", d.name);
            }
            "off-on-off" => {
                let (on, off) = (has("off-on", "on"), has("off-on", "off"));
                assert!(on.is_some() && on < off, "{}: {steps:?}", d.name);
                // The second move lifts the mover off first and reaches right and behind
                // after, but its steps stand in group order: off (off-on) last.
                let (right, behind) = (has("left-right", "right"), has("front-behind", "behind"));
                assert!(right.is_some() && behind.is_some() && right < off && behind < off, "{}: {steps:?}", d.name);
                let frame = |k: Option<usize>| k.map(|k| d.plan[k].frame);
                assert!(frame(off) < frame(right), "{}: off is seen before right: {:?}", d.name, d.plan);
                // It rests beside a referent of its size, level with it: no "below".
                assert_eq!(has("below-above", "below"), None, "{}: {steps:?}", d.name);
            }
            _ => {
                // Up and across; the way down ends beside the referent, level with it
                // (the same size): no "below".
                let (up, across) = (has("below-above", "above"), has("left-right", "right"));
                assert!(up.is_some() && up < across, "{}: {steps:?}", d.name);
                assert_eq!(has("below-above", "below"), None, "{}: {steps:?}", d.name);
            }
        }
    }
    // Three of every eight have an occluder. c-shape: the mover is all but hidden for a
    // moment mid-move (under 15 % of its pixels); off-on-off: partly hidden at rest and at
    // the start of its first arc; jump-over: a distractor behind the referent, hiding nothing. In
    // every demo the mover is seen at its first and last frame, at rest.
    for b in ["c-shape", "off-on-off", "jump-over"] {
        let demos: Vec<_> = s.index.demos.iter().filter(|d| d.behaviour.word() == b).collect();
        assert_eq!(demos.iter().filter(|d| d.occluded).count(), 3, "{b}");
        for d in demos {
            let seen: Vec<f32> = d.visible.iter().map(|v| v[1]).collect();
            let least = seen.iter().copied().fold(1.0, f32::min);
            assert!(seen[0] >= 0.5 && seen[seen.len() - 1] >= 0.5, "{}: seen at rest {seen:?}", d.name);
            match (b, d.occluded) {
                ("c-shape", true) => assert!(least < 0.15, "{}: least visible {least:.2}", d.name),
                ("off-on-off", true) => assert!(least < 0.7, "{}: least visible {least:.2}", d.name),
                (_, _) => assert!(least >= 0.15, "{}: least visible {least:.2}", d.name),
            }
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn robot_demos_label_their_ends_and_record_the_gripper() {
    for near_starts in [false, true] {
        robot_demos_of(near_starts);
    }
}

fn robot_demos_of(near_starts: bool) {
    let dir = testkit::TempDir::new("robot");
    write_set(&dir, &SetOptions { near_starts, ..SetOptions::new(SetKind::Robot, 0, 32) }).unwrap();
    let s = DemoSet::open(&dir).unwrap();
    assert_eq!(s.index.groups, shared::ROBOT_GROUPS.to_vec());
    let ends = 2 * s.index.fps as usize;
    for (task, group, from, to) in [
        ("on", ConceptGroup::OffOn, Relation::Off, Relation::On),
        ("facing", ConceptGroup::Facing, Relation::NotFacing, Relation::Facing),
        ("in", ConceptGroup::OutIn, Relation::Out, Relation::In),
    ] {
        let demos: Vec<_> = s.index.demos.iter().filter(|d| d.behaviour.word() == task).collect();
        assert_eq!(demos.iter().filter(|d| d.split == Split::Train).count(), 20, "{task}");
        assert_eq!(demos.iter().filter(|d| d.split == Split::Test).count(), 10, "{task}");
        for d in demos {
            let first = s.frames.frame(d.start);
            let last = s.frames.frame(d.start + d.frames - 1);
            let mid = s.frames.frame(d.start + d.frames / 2);
            assert!(first.labelled && last.labelled && !mid.labelled, "{}", d.name);
            assert!(s.frames.frame(d.start + ends - 1).labelled && !s.frames.frame(d.start + ends).labelled);
            let label = |f: &shared::dataset::Frame| {
                f.pairs.iter().find(|p| p.0 == d.target && p.1 == d.referent).unwrap().2.get(group)
            };
            assert_eq!(label(&first), Some(from), "{} starts {from:?} (near starts: {near_starts})", d.name);
            assert_eq!(label(&last), Some(to), "{} ends {to:?}", d.name);
            assert!(mid.pairs.iter().all(|p| p.2.is_empty()), "the middle is unlabelled");
            assert!(d.plan.iter().any(|p| p.to == to), "{}: {:?}", d.name, d.plan);
            // The gripper holds the target: the recorded pose is its centre.
            for t in [0, d.frames / 2, d.frames - 1] {
                let f = s.frames.frame(d.start + t);
                let held = f.objects.iter().find(|o| o.id == d.target).unwrap();
                assert_eq!(&f.pose[..3], &held.centre[..], "{} frame {t}", d.name);
                assert!((f.pose[4] - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
            }
            // Only the held object moves, and only in the middle.
            for t in 0..d.frames {
                let m = s.frames.frame(d.start + t).moving;
                assert!(m & !1 == 0, "{} frame {t}: {m:#b}", d.name);
                if t < ends - 1 || t + ends > d.frames {
                    assert_eq!(m, 0, "{} frame {t} moves during a labelled hold", d.name);
                }
            }
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn robot_goals_are_within_the_right_arms_reach() {
    use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, pr2};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).unwrap();
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let q0 = JointVector::<7>::from_column_slice(&[-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0]);
    let (dir, plain) = set(SetKind::Robot, 1, "reach");
    std::fs::remove_dir_all(dir).ok();
    let dir = testkit::TempDir::new("reach-near");
    write_set(&dir, &SetOptions { near_starts: true, ..SetOptions::new(SetKind::Robot, 1, 32) }).unwrap();
    let near = DemoSet::open(&dir).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let start = |s: &DemoSet, i: usize| s.frames.frame(s.index.demos[i].start).pose;
    // Every seventh demo of the paper's set, and every demo that starts near.
    let mut picked: Vec<(&DemoSet, usize)> = (0..plain.index.demos.len()).step_by(7).map(|i| (&plain, i)).collect();
    picked.extend((0..near.index.demos.len()).filter(|&i| start(&near, i) != start(&plain, i)).map(|i| (&near, i)));
    assert!(picked.len() > plain.index.demos.len().div_ceil(7), "some demos start near");
    for (s, i) in picked {
        let d = &s.index.demos[i];
        for t in [0, d.frames - 1] {
            let p = s.frames.frame(d.start + t).pose;
            let goal = Isometry3::from_parts(
                Translation3::new(p[0] as f64, p[1] as f64, p[2] as f64),
                UnitQuaternion::from_euler_angles(p[3] as f64, p[4] as f64, p[5] as f64),
            );
            let r = ik.reach(&arm, &q0, &goal, &ReachSettings::default());
            assert_eq!(r.status, ReachStatus::Reached, "{} frame {t}: {:?}", d.name, p);
        }
    }
}

#[test]
fn every_demo_instruction_parses_and_names_its_objects() {
    for (kind, name) in [(SetKind::Repetitive, "ins-r"), (SetKind::Chained, "ins-c"), (SetKind::Robot, "ins-b")] {
        let (dir, s) = set(kind, 0, name);
        for d in &s.index.demos {
            let i = shared::Instruction::parse(&d.instruction)
                .unwrap_or_else(|e| panic!("{}: {:?}: {e}", d.name, d.instruction));
            let f = s.frames.frame(d.start);
            let t = f.objects.iter().find(|o| i.target.matches(&o.attributes())).map(|o| o.id);
            assert!(t.is_some(), "{}: {:?} names an object in view", d.name, d.instruction);
        }
        std::fs::remove_dir_all(dir).ok();
    }
}

#[test]
fn demo_sets_are_deterministic() {
    let (a, sa) = set(SetKind::Chained, 3, "det-a");
    let (b, _) = set(SetKind::Chained, 3, "det-b");
    let (c, _) = set(SetKind::Chained, 4, "det-c");
    assert_eq!(std::fs::read(a.join("frames.bin")).unwrap(), std::fs::read(b.join("frames.bin")).unwrap());
    assert_eq!(std::fs::read(a.join("demos.json")).unwrap(), std::fs::read(b.join("demos.json")).unwrap());
    assert_ne!(std::fs::read(a.join("frames.bin")).unwrap(), std::fs::read(c.join("frames.bin")).unwrap());
    assert_eq!(sa.index.seed, 3);
    // A broken index is refused with the file named.
    std::fs::write(a.join("demos.json"), "{").unwrap();
    let e = DemoSet::open(&a).err().unwrap();
    assert!(e.to_string().contains("demos.json"), "{e}");
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn more_robot_training_demos_leave_the_test_demos_as_they_were() {
    let write = |n: usize, name: &str| {
        let dir = testkit::TempDir::new(name);
        let o = SetOptions { robot_train: n, ..SetOptions::new(SetKind::Robot, 4, 32).with_noise(SensorNoise::CLEAN) };
        write_set(&dir, &o).unwrap();
        let set = DemoSet::open(&dir).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        set
    };
    let (paper, more) = (write(20, "robot-20"), write(23, "robot-23"));
    let split = |s: &DemoSet, which: &str| s.index.demos.iter().filter(|d| d.split.word() == which).count();
    assert_eq!((split(&paper, "train"), split(&paper, "test")), (60, 30));
    assert_eq!((split(&more, "train"), split(&more, "test")), (69, 30));
    // The same test demos, frame for frame.
    // Per test demo: its name and, per frame, colour, depth and gripper pose.
    type Seen = (Vec<[u8; 3]>, Vec<f32>, [f32; 6]);
    let tests = |s: &DemoSet| -> Vec<(String, Vec<Seen>)> {
        s.index
            .demos
            .iter()
            .filter(|d| d.split == Split::Test)
            .map(|d| {
                let frames = (0..d.frames)
                    .map(|t| {
                        let f = s.frames.frame(d.start + t);
                        (f.image.rgb, f.image.depth, f.pose)
                    })
                    .collect();
                (d.name.clone(), frames)
            })
            .collect()
    };
    let (a, b) = (tests(&paper), tests(&more));
    for ((na, fa), (nb, fb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        for (t, (x, y)) in fa.iter().zip(fb).enumerate() {
            assert_eq!(x.2, y.2, "{na} frame {t}: pose");
            assert!(x.0 == y.0, "{na} frame {t}: colour");
            assert!(x.1 == y.1, "{na} frame {t}: depth");
        }
    }
    let dir = testkit::TempDir::new("robot-bad");
    let e = write_set(&dir, &SetOptions { robot_train: 91, ..SetOptions::new(SetKind::Robot, 4, 32) }).unwrap_err();
    assert!(e.to_string().contains("--robot-train 91"), "{e}");
}

/// A demo of no frames used to reach a division by zero in the strip's layout.
#[test]
fn a_demo_of_no_frames_is_refused_by_the_strip_renderer() {
    let (dir, s) = set(SetKind::Repetitive, 3, "empty-demo");
    let mut index = s.index.clone();
    let mut empty = index.demos[0].clone();
    empty.name = "empty".into();
    empty.start = s.frames.len();
    empty.frames = 0;
    empty.visible.clear();
    empty.truth_labels.clear();
    index.demos.push(empty);
    std::fs::write(dir.join("demos.json"), serde_json::to_string(&index).unwrap()).unwrap();
    let e = world::render_demo(&dir, "empty", &dir.join("strip.png"), 1).unwrap_err().to_string();
    assert!(e.contains("no frames"), "{e}");
    assert!(!dir.join("strip.png").exists());
}

/// The robot camera at the model's 64 x 64 keeps every object of every robot demo (a
/// cube stacked on the far cup, a cup carried sideways, a cube started beside its
/// referent) at least 2 pixels inside the image, so the segmenter never has to refuse
/// a demo's frame for an object the border cuts (the 26-degree camera cut 3-11 % of
/// the "on" and "in" demos' frames). Seeds 0 and 1, with and without near starts.
#[test]
fn the_robot_camera_frames_every_robot_demo_with_a_margin() {
    for (seed, near_starts) in [(0, false), (1, false), (0, true), (1, true)] {
        let dir = testkit::TempDir::new("framing");
        let o = SetOptions { near_starts, ..SetOptions::new(SetKind::Robot, seed, 64).with_noise(SensorNoise::CLEAN) };
        write_set(&dir, &o).unwrap();
        let s = DemoSet::open(&dir).unwrap();
        for d in &s.index.demos {
            for t in 0..d.frames {
                let f = s.frames.frame(d.start + t);
                let side = f.image.width;
                let margin = f
                    .image
                    .instance
                    .iter()
                    .enumerate()
                    .filter(|(_, id)| **id != 0)
                    .map(|(i, _)| {
                        let (u, v) = (i % side, i / side);
                        u.min(v).min(side - 1 - u).min(side - 1 - v)
                    })
                    .min();
                assert!(
                    margin.is_some_and(|m| m >= 2),
                    "seed {seed} (near starts {near_starts}) {} frame {t}: margin {margin:?}",
                    d.name
                );
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// Near starts move only the cube of some "on" and "in" training demos, to beside its
/// referent (edge to edge 0 to 8 cm); test demos, facing demos and every other training
/// demo are the same, frame for frame.
#[test]
fn near_starts_change_only_some_training_starts() {
    let write = |near_starts: bool, name: &str| {
        let dir = testkit::TempDir::new(name);
        let o = SetOptions { near_starts, ..SetOptions::new(SetKind::Robot, 5, 32).with_noise(SensorNoise::CLEAN) };
        write_set(&dir, &o).unwrap();
        let set = DemoSet::open(&dir).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        set
    };
    let (plain, near) = (write(false, "near-0"), write(true, "near-1"));
    let mut moved = 0;
    for (a, b) in plain.index.demos.iter().zip(&near.index.demos) {
        assert_eq!(a.name, b.name);
        let (fa, fb) = (plain.frames.frame(a.start), near.frames.frame(b.start));
        let cube = |f: &shared::dataset::Frame| f.objects.iter().find(|o| o.id == a.target).unwrap().centre;
        let referent = fb.objects.iter().find(|o| o.id == a.referent).unwrap();
        if cube(&fa) == cube(&fb) {
            assert_eq!(a.frames, b.frames, "{}", a.name);
            for t in 0..a.frames {
                let (x, y) = (plain.frames.frame(a.start + t), near.frames.frame(b.start + t));
                assert!(
                    x.image.rgb == y.image.rgb && x.pose == y.pose,
                    "{} frame {t}: an unmoved demo is the same",
                    a.name
                );
            }
            continue;
        }
        moved += 1;
        assert_eq!(a.split, Split::Train, "{}: a test demo moved", a.name);
        assert_ne!(a.behaviour.word(), "facing", "{}", a.name);
        let c = cube(&fb);
        let gap = ((c[0] - referent.centre[0]).powi(2) + (c[1] - referent.centre[1]).powi(2)).sqrt() - referent.radius;
        assert!((0.02..=0.12).contains(&gap), "{}: the cube's centre is {gap} m from the referent's edge", a.name);
    }
    // A third of 40 training demos, give or take.
    assert!((6..=22).contains(&moved), "{moved} demos start near");
}
