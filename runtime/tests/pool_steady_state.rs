//! Both loops in steady state, the dependencies included: with the pool allocator
//! armed after start-up, 10,000 control cycles (each a clarabel IK solve, which
//! allocates, and a Ruckig update) interleaved with 10,000 perception cycles make no
//! call to the system allocator; the pool served the dependencies' allocations.

#[path = "../core/tests/common/mod.rs"]
mod common;

use common::{S, frame};
use kinematics::JointVector;
use runtime::PoolAllocator;
use runtime::{ControlConfig, Controller};
use runtime_core::Isa;
use runtime_core::Model;
use runtime_core::Perception;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::messages::JOINTS;
use shared::messages::Stamp;
use shared::{ROBOT_GROUPS, Relation};

#[global_allocator]
static POOL: PoolAllocator<{ 8 << 20 }> = PoolAllocator::new();

#[test]
fn ten_thousand_cycles_of_both_loops_never_call_the_system_allocator() {
    let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5).view().encode_to_vec().unwrap();
    let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
    let mut perception: Perception<S, 3, 4, 12, 32> = Perception::new(model);
    let mut frames = [frame(0), frame(6)];
    let pairs: Vec<(u8, u8)> =
        (1..=4u8).flat_map(|t| (1..=4u8).filter(move |&r| r != t).map(move |r| (t, r))).collect();
    let arm = kinematics::pr2::right_arm(0.1).unwrap();
    let q0 = [-0.3, 0.2, -0.5, -1.2, 0.3, -0.8, 0.1];
    let goals = [
        arm.fk(&JointVector::<JOINTS>::from_column_slice(&[-0.6, 0.4, -0.2, -0.9, 0.6, -0.5, 0.4])),
        arm.fk(&JointVector::<JOINTS>::from_column_slice(&q0)),
    ];
    let cfg = ControlConfig::for_arm(&arm);
    let mut control = Controller::new(arm, cfg, q0);
    let mut run = |n: u64, from: u64| {
        let mut checksum = 0.0;
        for i in from..from + n {
            if i % 2500 == 0 {
                control.set_goal(goals[(i / 2500 % 2) as usize]);
            }
            checksum += control.tick().position[0];
            let f = &mut frames[(i / 3 % 2) as usize];
            f.stamp = Stamp::new(i + 1, (i + 1) * 33_000_000);
            perception.cycle(f, &pairs).unwrap();
            checksum += f64::from(perception.goal_pose(1, 2, Relation::On).unwrap()[0]);
        }
        checksum
    };
    run(50, 0);
    POOL.arm();
    // Start-up ends once the first armed cycles have freed what warm-up left behind
    // (clarabel replaces its previous timer map on the next solve).
    run(50, 50);
    let after_warmup = POOL.system_calls();
    POOL.reset_counters();
    let sum = run(10_000, 100);
    let (system, pooled) = (POOL.system_calls(), POOL.pool_allocations());
    assert!(sum.is_finite());
    assert!(after_warmup <= 2, "{after_warmup} system calls while the armed warm-up freed start-up memory");
    assert_eq!(system, 0, "{system} calls reached the system allocator after start-up");
    assert!(pooled >= 10_000, "the pool served only {pooled} allocations: did the IK stop allocating?");
    assert!(POOL.carved() < 1 << 20, "the pool grew to {} bytes: blocks are not recycled", POOL.carved());
}
