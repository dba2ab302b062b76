//! The segmenter and the tracker allocate only when they are made: a counting global
//! allocator sees zero allocations and frees over 1,000 frames at 64 x 64 (objects
//! found, holes filled, fragments merged, tracked, and faulted frames alike).

use runtime_core::{DepthSegmenter, Masks, Segmenter, SegmenterConfig, Tracker, TrackerConfig};
use shared::messages::CameraFrame;

#[global_allocator]
static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();

const S: usize = 64;

fn frame(shift: usize, border: bool) -> Box<CameraFrame<S, S>> {
    let mut f = Box::new(CameraFrame::<S, S>::zeroed());
    for v in 0..S {
        for u in 0..S {
            f.depth[v][u] = 1.0 / (1.0 + 0.005 * (v as f32 + 0.5) - 0.001 * (u as f32 + 0.5));
            f.rgb[v][u] = [150, 140, 125];
        }
    }
    let mut block = |us: std::ops::Range<usize>, vs: std::ops::Range<usize>, rise: f32, rgb: [u8; 3]| {
        for v in vs {
            for u in us.clone() {
                f.depth[v][u] -= rise;
                f.rgb[v][u] = rgb;
            }
        }
    };
    block(10 + shift..20 + shift, 10..20, 0.02, [40, 160, 40]);
    block(30..44, 30..44, 0.015, [120, 40, 160]);
    block(33..41, 33..41, -0.013, [110, 35, 150]);
    if border {
        block(0..3, 50..55, 0.03, [200, 30, 30]);
    }
    f
}

#[test]
fn a_thousand_frames_allocate_nothing() {
    let frames = [frame(0, false), frame(3, false), frame(0, true)];
    let mut seg = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT);
    let mut masks = Box::new(Masks::<S, S>::empty());
    let mut tracker = Tracker::<S, S>::new(TrackerConfig::ROBOT);
    let mut ids = Box::new([[0u8; S]; S]);
    assert_eq!(seg.segment(&frames[0], &mut masks), Ok(()));
    assert_eq!(masks.count(), 2);
    PROBE.start();
    let mut found = 0usize;
    let mut faults = 0usize;
    for i in 0..1000 {
        match seg.segment(&frames[i % 3], &mut masks) {
            Ok(()) => {
                found += masks.count();
                std::hint::black_box(tracker.update(&frames[i % 3], &masks, &mut ids));
            }
            Err(_) => faults += 1,
        }
    }
    let counts = PROBE.stop();
    assert_eq!((found, faults), (2 * 667, 333));
    assert_eq!(counts, (0, 0), "(allocations, frees) over 1,000 frames");
    assert_eq!(tracker.in_view().count(), 2, "the green block, shifting by 3 pixels, kept one track");
}
