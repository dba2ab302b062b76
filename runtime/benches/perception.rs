//! `cargo bench -p runtime --bench perception`: the whole perception cycle (validate the
//! frame, four objects' masked inputs, four encodings, twelve pairs' relations, the
//! explanation and a goal pose) at 128 x 128 and 64 x 64, median and p99 over 300
//! cycles, with the detected instruction set and the portable kernels in the same run;
//! the 64 x 64 cycle again with the robot's own segmenter and tracker as its source
//! (`Source::ROBOT`: the masks the cycle encodes are the segmenter's, every ordered pair
//! of the objects found is related, the heads name each object, and the self-filter
//! takes the PR2's body out first, placed at a holding posture before the robot's head
//! camera); then where a cycle's time goes with the detected set (each part alone,
//! median).

use std::time::Instant;

use runtime_core::Isa;
use runtime_core::Model;
use runtime_core::Perception;
use runtime_core::{CameraPose, DepthSegmenter, Masks, SegmenterConfig, SelfFilter, Tracker, TrackerConfig};
use runtime_core::{Rules, Source};
use shared::artifact::{Artifact, OwnedArtifact};
use shared::messages::Gripper;
use shared::messages::{CameraFrame, Intrinsics, Message, ObjectEntry, Stamp};
use shared::{Attributes, ROBOT_GROUPS, Relation};

fn frame<const S: usize>(shift: usize) -> Box<CameraFrame<S, S>> {
    let mut f = Box::new(CameraFrame::<S, S>::zeroed());
    f.intrinsics = Intrinsics { fx: S as f32, fy: S as f32, cx: S as f32 / 2.0, cy: S as f32 / 2.0 };
    for row in f.depth.iter_mut() {
        row.fill(6.0);
    }
    let q = S / 4;
    for (k, (x0, y0)) in
        [(q / 4 + shift, q / 4), (2 * q, q / 4), (q / 4, 2 * q), (2 * q, 2 * q)].into_iter().enumerate()
    {
        let id = k as u8 + 1;
        f.objects.push(ObjectEntry::new(id, &Attributes::default())).unwrap();
        for y in y0..y0 + q {
            for x in x0..x0 + q {
                f.instance[y][x] = id;
                f.rgb[y][x] = [200, 40 * id, 30];
                f.depth[y][x] = 5.0;
            }
        }
    }
    f
}

/// The robot's head camera and the PR2's body holding a cube before it, as the
/// runtime's self-filter places it (the URDF's capsules and the closed gripper's jaw).
fn robot_view() -> (CameraPose, Vec<shared::Capsule>, Option<runtime_core::Jaw>) {
    let camera = CameraPose::look_at([0.05, -0.1, 1.45], [0.58, -0.18, 0.72]).unwrap();
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
    let mut body = runtime::BodyModel::new(arm);
    let (capsules, jaw) = body.place(&[-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0], Gripper::Closed);
    (camera, capsules.to_vec(), jaw)
}

fn cycle<const S: usize>(isa: Isa) -> (f64, f64) {
    cycle_with::<S>(isa, false)
}

/// The cycle on the given masks, or with the segmenter and tracker as its source when
/// `segment`.
fn cycle_with<const S: usize>(isa: Isa, segment: bool) -> (f64, f64) {
    let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5).view().encode_to_vec().unwrap();
    let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), isa).unwrap();
    let source = if segment { Source::ROBOT } else { Source::Given };
    let mut p: Perception<S, 3, 4, 12, 64> = Perception::with_source(model, Rules::DEFAULT, source);
    let (camera, body, jaw) = robot_view();
    let mut frames = [frame::<S>(0), frame::<S>(2)];
    let pairs: Vec<(u8, u8)> =
        (1..=4u8).flat_map(|t| (1..=4u8).filter(move |&r| r != t).map(move |r| (t, r))).collect();
    let mut times = runtime::Series::new();
    for i in 0..320u64 {
        let f = &mut frames[(i % 2) as usize];
        f.stamp = Stamp::new(i + 1, (i + 1) * 33_000_000);
        if i % 30 == 0 {
            p.reset();
        }
        let t = Instant::now();
        if segment {
            p.set_robot(&camera, &body, jaw).unwrap();
            p.cycle_all(f).unwrap();
            assert_eq!(p.objects().len(), 4);
        } else {
            p.cycle(f, &pairs).unwrap();
        }
        std::hint::black_box(p.goal_pose(1, 2, Relation::On).unwrap());
        if i >= 20 {
            times.push(t.elapsed().as_nanos() as u64);
        }
    }
    let s = times.summary();
    (s.median as f64 / 1e6, s.p99 as f64 / 1e6)
}

/// The median of `n` runs of `f`, in microseconds.
fn median_us(n: usize, mut f: impl FnMut()) -> f64 {
    let mut times = runtime::Series::new();
    for _ in 0..n {
        let t0 = Instant::now();
        f();
        times.push(t0.elapsed().as_nanos() as u64);
    }
    times.summary().median as f64 / 1e3
}

/// Each part of a cycle alone: the frame check, the largest depth, four masked inputs,
/// four encodings, twelve relations (the explainer and goal pose are the rest).
fn parts<const S: usize>(isa: Isa) {
    let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5).view().encode_to_vec().unwrap();
    let mut model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), isa).unwrap();
    let mut f = frame::<S>(0);
    f.stamp = Stamp::new(1, 33_000_000);
    let mut inputs = vec![vec![0.0f32; Model::<S, 3>::INPUT_LEN]; 4];
    let md = runtime_core::max_depth(&f);
    let z: Vec<_> = (0..4)
        .map(|k| {
            runtime_core::fill_input(&f, k as u8 + 1, md, &mut inputs[k]);
            model.encode(&inputs[k])
        })
        .collect();
    let n = 200;
    let validate = median_us(n, || std::hint::black_box(f.validate(None)).unwrap());
    let depth = median_us(n, || {
        std::hint::black_box(runtime_core::max_depth(&f));
    });
    let fill = median_us(n, || {
        for (k, input) in inputs.iter_mut().enumerate() {
            std::hint::black_box(runtime_core::fill_input(&f, k as u8 + 1, md, input));
        }
    });
    // Together, as the cycle encodes a frame (`Model::encode_many`).
    let mut zs = [[0.0f32; shared::spec::Z_DIM]; 4];
    let encode = median_us(n, || {
        model.encode_many(&inputs, &mut zs);
        std::hint::black_box(&zs);
    });
    let relate = median_us(n, || {
        for t in 0..4 {
            for r in (0..4).filter(|&r| r != t) {
                std::hint::black_box(model.relate(&z[t], &z[r]));
            }
        }
    });
    let mut segmenter = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT);
    let (mut masks, mut ids) = (Box::new(Masks::<S, S>::empty()), Box::new([[0u8; S]; S]));
    let (camera, body, jaw) = robot_view();
    let mut filter = SelfFilter::<S, S>::new(0.01);
    filter.set_body(&camera, &body, jaw).unwrap();
    let self_filter = median_us(n, || {
        std::hint::black_box(filter.mark(&f));
    });
    let segment = median_us(n, || segmenter.segment_around(&f, Some(filter.pixels()), &mut masks).unwrap());
    let mut tracker = Tracker::<S, S>::new(TrackerConfig::ROBOT);
    let track = median_us(n, || {
        std::hint::black_box(tracker.update(&f, &masks, &mut ids));
    });
    println!(
        "  {S}x{S}, {isa:?}: frame check {validate:.0} us, largest depth {depth:.0} us, 4 inputs {fill:.0} us, \
         4 encodings {encode:.0} us, 12 relations {relate:.0} us; self-filter {self_filter:.0} us, segmenter \
         {segment:.0} us, tracker {track:.0} us"
    );
}

fn main() {
    let isa = Isa::detect();
    println!("perception cycle (4 objects, 12 pairs, explanation, goal pose), one thread");
    let mut rows = vec![
        (format!("128x128, {isa:?}"), cycle::<128>(isa)),
        ("128x128, portable (baseline)".to_string(), cycle::<128>(Isa::Portable)),
        (format!("64x64, {isa:?}"), cycle::<64>(isa)),
        ("64x64, portable (baseline)".to_string(), cycle::<64>(Isa::Portable)),
        (format!("64x64, {isa:?}, + self-filter, segmenter, tracker"), cycle_with::<64>(isa, true)),
    ];
    // The opt-in bf16 convolutions, where the processor has them.
    if Isa::Avx512Bf16.available() {
        rows.push(("128x128, Avx512Bf16 (opt-in)".to_string(), cycle::<128>(Isa::Avx512Bf16)));
        rows.push(("64x64, Avx512Bf16 (opt-in)".to_string(), cycle::<64>(Isa::Avx512Bf16)));
    } else {
        println!("  bf16 rows skipped: this processor has no AVX-512 BF16");
    }
    for (name, (med, p99)) in rows {
        println!("  {name:<32} median {med:7.3} ms   p99 {p99:7.3} ms");
    }
    println!("  budget at the 30 Hz camera rate: 33.3 ms");
    println!("where a cycle's time goes (each part alone, median of 200):");
    parts::<128>(isa);
    parts::<64>(isa);
}
