//! Explanation on synthetic latent traces (a random-weight model whose K puts the two
//! labels of every group at -1 and +1 and unknown components at 0 and +-2.5; S_stat =
//! 0.1, S_mov = 1): the movement test, symbols, plan steps, capacities, the essence.

use runtime::essence::{StepKey, edit_fraction, essence};
use runtime::explain::{CapacityError, Explainer, Step};
use runtime::kernels::Isa;
use runtime::model::Model;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::{ROBOT_GROUPS, Relation};

fn model() -> Model<32, 3> {
    let bytes = OwnedArtifact::random(32, &ROBOT_GROUPS, true, 3).view().encode_to_vec().unwrap();
    Model::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap()
}

#[test]
fn symbols_come_from_k_with_unknown_between() {
    let m = model();
    // ROBOT_GROUPS = [off-on, facing, out-in]; labels()[0] at -1, labels()[1] at +1.
    assert_eq!(m.symbol(0, -1.0), Some(Relation::Off));
    assert_eq!(m.symbol(0, 1.1), Some(Relation::On));
    assert_eq!(m.symbol(0, 0.0), None, "between the labels: unknown");
    assert_eq!(m.symbol(2, 3.0), None, "beyond the labels: unknown");
    assert_eq!(m.symbol(1, 0.9), Some(Relation::Facing));
}

#[test]
fn the_likelihood_ratio_separates_still_from_moving() {
    let m = model();
    let c0 = [0.2, -0.5, 0.7];
    // The crossover of N(d; 0, 0.1) and N(d; 0, 1) per dimension is |d| = 0.72 for one
    // dimension; summed over three, small jitter is still, a jump is moving.
    assert!(!m.moving(&c0, &[0.25, -0.45, 0.72]));
    assert!(m.moving(&c0, &[1.2, -0.5, 0.7]));
}

#[test]
fn plan_steps_are_symbol_changes_while_moving() {
    let m = model();
    let mut e: Explainer<4, 8, 3> = Explainer::default();
    let trace = [[-1.0, -1.0, -1.0], [-1.02, -1.0, -1.0], [1.0, -1.0, -1.0], [1.01, -1.0, -1.0], [1.0, -1.0, 1.0]];
    let mut moving = Vec::new();
    for (t, c) in trace.iter().enumerate() {
        let s = e.update(&m, t as u64, 1, 2, *c).unwrap();
        moving.push(s.moving);
    }
    assert_eq!(moving, [false, false, true, false, true]);
    let plan: Vec<(u64, Option<Relation>, Relation)> = e.plan().iter().map(|s| (s.frame, s.from, s.to)).collect();
    assert_eq!(plan, [(2, Some(Relation::Off), Relation::On), (4, Some(Relation::Out), Relation::In)]);
    // A still pair's symbol change (noise at a boundary) is no step.
    let mut e: Explainer<4, 8, 3> = Explainer::default();
    e.update(&m, 0, 1, 2, [-0.3, 0.0, 0.0]).unwrap();
    e.update(&m, 1, 1, 2, [-0.45, 0.0, 0.0]).unwrap();
    assert!(e.plan().is_empty());
}

#[test]
fn capacities_are_typed_errors() {
    let m = model();
    let mut e: Explainer<1, 1, 3> = Explainer::default();
    e.update(&m, 0, 1, 2, [0.0; 3]).unwrap();
    assert_eq!(e.update(&m, 0, 2, 1, [0.0; 3]).unwrap_err(), CapacityError::Pairs(1));
    // The first move gives the one step the plan holds (unknown -> off), the second
    // (off -> on) does not fit.
    e.update(&m, 1, 1, 2, [-1.0, 0.0, 0.0]).unwrap();
    assert_eq!(e.plan().len(), 1);
    assert_eq!(e.update(&m, 2, 1, 2, [1.0, 0.0, 0.0]).unwrap_err(), CapacityError::PlanSteps(1));
}

fn step(frame: u64, to: Relation) -> Step {
    Step { frame, target: 1, referent: 2, from: None, to }
}

#[test]
fn essence_keeps_the_steps_every_demo_shares_in_order() {
    use Relation::*;
    let a = [step(1, Above), step(2, Close), step(3, On), step(9, Left)];
    let b = [step(4, Above), step(5, Close), step(6, On)];
    let c = [step(1, Above), step(2, On), step(3, Right)];
    let mut out: heapless::Vec<StepKey, 16> = heapless::Vec::new();
    essence(&[&a, &b, &c], &mut out).unwrap();
    let to: Vec<Relation> = out.iter().map(|k| k.to).collect();
    assert_eq!(to, [Above, On]);
    essence(&[&a], &mut out).unwrap();
    assert_eq!(out.len(), 4);
    let mut small: heapless::Vec<StepKey, 2> = heapless::Vec::new();
    assert_eq!(essence(&[&a], &mut small).unwrap_err(), CapacityError::PlanSteps(2));
    let ka: Vec<StepKey> = a.iter().map(StepKey::from).collect();
    let kc: Vec<StepKey> = c.iter().map(StepKey::from).collect();
    assert_eq!(edit_fraction(&ka, &ka), 0.0);
    assert_eq!(edit_fraction(&ka, &kc), 0.75);
}
