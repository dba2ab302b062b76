//! No allocation after start-up with the robot's own segmenter as the source, proved
//! as `no_alloc.rs` proves it for given masks (its own test binary: the probe is
//! global, so a second test beside it would count that test's allocations too): 10,000
//! cycles of the self-filter (the PR2's body placed at the arm's joints each cycle, as
//! the perception half does), segmentation, tracking, encoding, naming by the heads,
//! every ordered pair related and a goal pose, on frames that carry colour and depth
//! only.

#[path = "../core/tests/common/mod.rs"]
mod common;

use common::{S, frame};
use runtime_core::Isa;
use runtime_core::Model;
use runtime_core::Perception;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::messages::{Gripper, Stamp};
use shared::{ROBOT_GROUPS, Relation};

#[global_allocator]
static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();

#[test]
fn ten_thousand_cycles_with_the_robot_segmenter_allocate_nothing() {
    let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5).view().encode_to_vec().unwrap();
    let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
    let mut p: Perception<S, 3, 4, 12, 32> =
        Perception::with_source(model, runtime_core::Rules::DEFAULT, runtime_core::Source::ROBOT);
    let mut f = [frame(0), frame(2)];
    // The segmenter reads colour and depth only: the frames' table and instance image
    // say nothing (a real camera's frame).
    for fr in f.iter_mut() {
        fr.objects = Default::default();
        fr.instance = [[0; S]; S];
    }
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
    let mut body = runtime::BodyModel::new(arm);
    let camera = runtime_core::CameraPose::look_at([0.05, -0.1, 1.45], [0.58, -0.18, 0.72]).unwrap();
    let mut run = |p: &mut Perception<S, 3, 4, 12, 32>, n: u64, from: u64| {
        let mut found = 0usize;
        for i in from..from + n {
            let fr = &mut f[(i / 3 % 2) as usize];
            fr.stamp = Stamp::new(i + 1, (i + 1) * 33_000_000);
            let q = [-0.3, 0.2 + 1e-5 * i as f64, -1.0, -1.2, 0.0, -0.8, 0.0];
            let gripper = if i % 2 == 0 { Gripper::Open } else { Gripper::Closed };
            let (capsules, jaw) = body.place(&q, gripper);
            p.set_robot(&camera, capsules, jaw).unwrap();
            p.cycle_all(fr).unwrap();
            found += p.objects().len();
            assert!(p.goal_pose(1, 2, Relation::On).unwrap()[0].is_finite());
        }
        found
    };
    run(&mut p, 20, 0);
    PROBE.start();
    let found = run(&mut p, 10_000, 20);
    let counts = PROBE.stop();
    assert_eq!(found, 40_000, "four objects found in every frame");
    assert_eq!(p.pairs().len(), 12);
    assert_eq!(counts, (0, 0), "(allocations, frees) over 10,000 cycles with the segmenter");
}
