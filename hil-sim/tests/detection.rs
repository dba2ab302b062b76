//! The robot's own segmenter on rendered robot demos (#26): scored against the clean
//! instance image of the same scenes, it finds the objects about as well as the masks
//! an external segmenter sends (the camera's noisy instance image), and a frame it
//! refuses is one whose object really leaves the view.

use hil_sim::score_set;
use runtime_core::{SegmenterConfig, TrackerConfig};
use shared::dataset::SetKind;
use world::SetOptions;

#[test]
fn the_segmenter_finds_the_robot_demos_objects() {
    // Seed 11: not one the thresholds were chosen on (seed 0).
    let r = score_set(&SetOptions::new(SetKind::Robot, 11, 64), SegmenterConfig::ROBOT, TrackerConfig::ROBOT, None, 4)
        .unwrap();
    let (s, g) = (&r.segmenter, &r.given);
    assert!(s.frames > 100 && s.frames == g.frames && s.truth_objects == g.truth_objects, "{r:?}");
    assert!(s.mean_iou >= 0.85, "mean IoU {}", s.mean_iou);
    assert!(s.object_precision >= 0.85 && s.object_recall >= 0.85, "{s:?}");
    assert!(g.mean_iou < 0.98 && g.mean_iou > 0.8, "the given masks are noisy: {}", g.mean_iou);
    assert!(s.faults.keys().all(|k| k == "TouchesBorder"), "{:?}", s.faults);
    // A refused frame is one the truth too has an object cut in.
    assert_eq!(s.border_false_alarms, 0, "{s:?}");
    assert!(s.faults.get("TouchesBorder").copied().unwrap_or(0) <= s.truth_cut_frames, "{s:?}");
    assert!(s.id_switches_per_100_frames <= 1.0 && g.id_switches_per_100_frames <= 1.0, "{r:?}");
}

#[test]
fn a_tracker_that_never_associates_switches_every_object_every_frame() {
    let never = TrackerConfig { min_iou: 2.0, max_jump: 0.0, keep_frames: 0 };
    let r = score_set(&SetOptions::new(SetKind::Robot, 11, 64), SegmenterConfig::ROBOT, never, None, 1).unwrap();
    // Two objects in view, each a new id every frame but the first of the demo.
    assert!(r.given.id_switches_per_100_frames > 150.0, "{r:?}");
}

#[test]
fn the_shipped_robot_models_heads_name_what_the_segmenter_found() {
    let mut model = hil_sim::load_model(&hil_sim::shipped_robot_model()).unwrap();
    let o = SetOptions::new(SetKind::Robot, 11, 64);
    let r = score_set(&o, SegmenterConfig::ROBOT, TrackerConfig::ROBOT, Some(&mut model), 2).unwrap();
    let a = &r.segmenter.attribute_accuracy;
    assert_eq!(a.keys().map(String::as_str).collect::<Vec<_>>(), ["colour", "shape", "size"], "{r:?}");
    // The shipped model's quadratic heads (results/segmenter/: colour 0.965-0.989, shape
    // 0.99 or more on nine sets); the bars here leave room for two demos' worth.
    assert!(a["size"] >= 0.9 && a["colour"] >= 0.9 && a["shape"] >= 0.9, "{a:?}");
    let g = r.segmenter.grounding_accuracy;
    assert!((0.0..=1.0).contains(&g), "grounding {g}");
}
