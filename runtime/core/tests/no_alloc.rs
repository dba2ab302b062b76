//! No allocation after start-up, proved: a counting global allocator sees zero
//! allocations and zero frees over 10,000 perception cycles (4 objects, 12 ordered
//! pairs, explanation and a goal pose every cycle) after warm-up.

mod common;

use common::{S, frame};
use runtime_core::Isa;
use runtime_core::Model;
use runtime_core::Perception;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::messages::Stamp;
use shared::{ROBOT_GROUPS, Relation};

#[global_allocator]
static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();

#[test]
fn ten_thousand_cycles_allocate_nothing() {
    let mut owned = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5);
    // Random weights move c only a little when an object moves: tight covariances make
    // the movement test fire, so the explanation's every path runs.
    owned.movement.stationary.iter_mut().for_each(|v| *v = 1e-8);
    owned.movement.moving.iter_mut().for_each(|v| *v = 1e-4);
    let bytes = owned.view().encode_to_vec().unwrap();
    let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
    let mut p: Perception<S, 3, 4, 12, 32> = Perception::new(model);
    let frames = [frame(0), frame(6)];
    let pairs: Vec<(u8, u8)> =
        (1..=4u8).flat_map(|t| (1..=4u8).filter(move |&r| r != t).map(move |r| (t, r))).collect();
    assert_eq!(pairs.len(), 12);
    let mut f = [frames[0].clone(), frames[1].clone()];
    let mut run = |p: &mut Perception<S, 3, 4, 12, 32>, n: u64, from: u64| {
        let mut poses = 0.0f32;
        let mut moved = 0usize;
        for i in from..from + n {
            let fr = &mut f[(i / 3 % 2) as usize];
            fr.stamp = Stamp::new(i + 1, (i + 1) * 33_000_000);
            if i % 40 == 0 {
                p.reset();
            }
            p.cycle(fr, &pairs).unwrap();
            poses += p.goal_pose(1, 2, Relation::On).unwrap()[0];
            moved += p.pairs().iter().filter(|s| s.moving).count();
        }
        (poses, moved)
    };
    run(&mut p, 20, 0);
    PROBE.start();
    let (sum, moved) = run(&mut p, 10_000, 20);
    let counts = PROBE.stop();
    assert!(sum.is_finite());
    assert_eq!(p.pairs().len(), 12);
    assert!(moved > 1000, "the movement test fired {moved} times: the explanation ran");
    assert_eq!(counts, (0, 0), "(allocations, frees) over 10,000 cycles");
}
