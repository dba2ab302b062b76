//! The arm in the camera's view (#26): the simulator renders its links and gripper from
//! forward kinematics, and the runtime's self-filter (the URDF's padded capsules at the
//! same joints, the closed gripper's jaw) takes it out before segmenting, so the masks
//! are the objects' own, the held one included.

use hil_sim::trial_setup;
use runtime_core::{CameraPose, DepthSegmenter, Masks, SegmenterConfig, SelfFilter};
use shared::dataset::{Image, RobotTask};
use shared::messages::{CameraFrame, Gripper};
use world::{Camera, Domain, Renderer, finger_gap, robot_parts};

const SIDE: usize = 64;

struct Seen {
    frame: Box<CameraFrame<SIDE, SIDE>>,
    truth: Vec<u8>,
    held_id: u8,
}

/// Trial `stream`'s first frame of `task`, the arm holding the target, without noise.
fn seen(task: RobotTask, stream: u64, arm_in_view: bool) -> Seen {
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
    let s = trial_setup(&arm, task, stream, 11).unwrap();
    let cam = Camera::for_domain(Domain::Robot, SIDE, SIDE);
    let mut r = Renderer::default();
    let mut parts = Vec::new();
    if arm_in_view {
        let gap = finger_gap(Gripper::Closed, Some(s.scene.objects[s.target].radius));
        robot_parts(&arm, &s.q0, gap, &mut parts);
    }
    r.set_robot(&parts);
    let mut img = Image::new(SIDE, SIDE);
    r.render(&s.scene, &cam, &mut img);
    let mut frame = Box::new(CameraFrame::zeroed());
    frame.intrinsics = cam.intrinsics;
    frame.depth.as_flattened_mut().copy_from_slice(&img.depth);
    frame.rgb.as_flattened_mut().copy_from_slice(&img.rgb);
    Seen { frame, truth: img.instance, held_id: s.scene.objects[s.target].id }
}

/// The runtime's view of `seen`: self-filtered (at the trial's joints, gripper
/// closed) or not, then segmented. The masks, and the robot pixels.
fn segment(task: RobotTask, stream: u64, filtered: bool) -> (Seen, Option<Box<Masks<SIDE, SIDE>>>, usize) {
    let s = seen(task, stream, true);
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
    let q0 = trial_setup(&arm, task, stream, 11).unwrap().q0;
    let mut body = runtime::BodyModel::new(arm);
    let camera = CameraPose::look_at([0.05, -0.1, 1.45], [0.58, -0.18, 0.72]).unwrap();
    let mut filter = SelfFilter::<SIDE, SIDE>::new(f64::from(SegmenterConfig::ROBOT.robot_padding));
    let (capsules, jaw) = body.place(&q0, Gripper::Closed);
    filter.set_body(&camera, capsules, jaw).unwrap();
    let robot = filter.mark(&s.frame);
    let mut masks = Box::new(Masks::empty());
    let mut seg = DepthSegmenter::<SIDE, SIDE>::new(SegmenterConfig::ROBOT);
    let ok = seg.segment_around(&s.frame, filtered.then(|| filter.pixels()), &mut masks).is_ok();
    (s, ok.then_some(masks), robot)
}

fn iou(truth: &[u8], id: u8, masks: &Masks<SIDE, SIDE>, m: u8) -> f32 {
    let inst = masks.instance.as_flattened();
    let (mut both, mut either) = (0, 0);
    for (t, x) in truth.iter().zip(inst) {
        let (a, b) = (*t == id, *x == m);
        both += usize::from(a && b);
        either += usize::from(a || b);
    }
    both as f32 / either.max(1) as f32
}

#[test]
fn the_camera_sees_the_arm_and_it_hides_part_of_the_scene() {
    let with = seen(RobotTask::In, 1, true);
    let without = seen(RobotTask::In, 1, false);
    let changed =
        with.frame.depth.as_flattened().iter().zip(without.frame.depth.as_flattened()).filter(|(a, b)| a != b);
    assert!(changed.count() > SIDE * SIDE / 8, "the arm covers a good part of the view");
    let held = |s: &Seen| s.truth.iter().filter(|&&i| i == s.held_id).count();
    assert!(held(&with) < held(&without), "the gripper hides part of what it holds");
    assert!(held(&with) > 0, "and not all of it");
}

#[test]
fn the_self_filter_leaves_each_object_its_own_mask_and_the_held_one_stays() {
    let mut matched = 0;
    let mut objects = 0;
    for task in [RobotTask::On, RobotTask::Facing, RobotTask::In] {
        for stream in 1..4 {
            let (s, masks, robot) = segment(task, stream, true);
            assert!(robot > SIDE * SIDE / 8, "{task:?} {stream}: the arm is in view ({robot} pixels)");
            let masks = masks.unwrap_or_else(|| panic!("{task:?} {stream}: the filtered frame is refused"));
            let ids: std::collections::BTreeSet<u8> = s.truth.iter().copied().filter(|&i| i != 0).collect();
            for &id in &ids {
                let visible = s.truth.iter().filter(|&&i| i == id).count();
                if visible < SegmenterConfig::ROBOT.min_pixels as usize {
                    continue;
                }
                objects += 1;
                let best = (1..=masks.count() as u8).map(|m| iou(&s.truth, id, &masks, m)).fold(0.0, f32::max);
                matched += usize::from(best >= 0.5);
                if id == s.held_id {
                    assert!(best >= 0.5, "{task:?} {stream}: the held object is an object (IoU {best})");
                }
            }
            // Every mask is an object's, none the arm's.
            for m in 1..=masks.count() as u8 {
                let of_objects = (1..=255u8).map(|id| iou(&s.truth, id, &masks, m)).fold(0.0, f32::max);
                assert!(of_objects >= 0.3, "{task:?} {stream}: mask {m} is no object's (IoU {of_objects})");
            }
        }
    }
    assert!(matched as f32 >= 0.9 * objects as f32, "{matched} of {objects} objects found");
}

#[test]
fn without_the_self_filter_the_arm_spoils_some_frames() {
    // Unfiltered, the arm is a region above the table: where it is small enough to be
    // an object it is cut by the border (a refused frame) or becomes a made-up object.
    let mut spoiled = 0;
    for task in [RobotTask::On, RobotTask::Facing, RobotTask::In] {
        for stream in 1..4 {
            let (s, masks, _) = segment(task, stream, false);
            let made_up = masks.as_ref().is_some_and(|m| {
                (1..=m.count() as u8).any(|k| (1..=255u8).map(|id| iou(&s.truth, id, m, k)).fold(0.0, f32::max) < 0.3)
            });
            spoiled += usize::from(masks.is_none() || made_up);
        }
    }
    assert!(spoiled >= 1, "the filter would be doing nothing");
}

#[test]
fn the_clear_view_pose_is_out_of_the_cameras_view() {
    use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus};
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let pose = runtime::config::Repeat::default().clear_view_isometry();
    // From where a placing leaves the arm: each task's trial start.
    for task in [RobotTask::On, RobotTask::Facing, RobotTask::In] {
        let from = trial_setup(&arm, task, 1, 11).unwrap().q0;
        let r = ik.reach(&arm, &JointVector::<7>::from_column_slice(&from), &pose, &ReachSettings::default());
        assert_eq!(r.status, ReachStatus::Reached, "{task:?}");
        let q: [f64; 7] = std::array::from_fn(|d| r.q[d]);
        let mut parts = Vec::new();
        robot_parts(&arm, &q, world::finger_gap(Gripper::Open, None), &mut parts);
        let cam = Camera::for_domain(Domain::Robot, SIDE, SIDE);
        let scene = world::Scene { domain: Domain::Robot, objects: vec![] };
        let (mut with, mut without) = (Image::new(SIDE, SIDE), Image::new(SIDE, SIDE));
        let mut r = Renderer::default();
        r.set_robot(&parts);
        r.render(&scene, &cam, &mut with);
        Renderer::default().render(&scene, &cam, &mut without);
        assert_eq!(with.depth, without.depth, "{task:?}: no pixel shows the arm");
    }
}

#[test]
fn an_arm_part_out_of_the_view_draws_nothing_and_breaks_nothing() {
    // Beside the image on either side, and behind the camera.
    let cam = Camera::for_domain(Domain::Robot, SIDE, SIDE);
    let scene = trial_setup(&kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap(), RobotTask::On, 1, 11)
        .unwrap()
        .scene;
    let far = |y: f32, z: f32| world::BodyPart {
        a: world::V3::new(0.5, y, z),
        b: world::V3::new(0.6, y, z),
        radius: 0.03,
        rgb: [200, 200, 205],
    };
    let (mut with, mut without) = (Image::new(SIDE, SIDE), Image::new(SIDE, SIDE));
    let mut r = Renderer::default();
    r.set_robot(&[far(-2.0, 0.8), far(2.0, 0.8), far(-0.1, 3.0)]);
    r.render(&scene, &cam, &mut with);
    Renderer::default().render(&scene, &cam, &mut without);
    assert_eq!((with.rgb, with.depth), (without.rgb, without.depth));
}
