//! The explanation rule on synthetic traces: K's decision (a random-weight model whose
//! K puts the two labels of every group at -1 and +1, an unknown component at 0;
//! S_stat = 0.1, S_mov = 1), moving segments with hysteresis, committed symbols, plan
//! steps, applicability, capacities, the essence.

use runtime_core::Isa;
use runtime_core::Model;
use runtime_core::{CapacityError, Explainer, Rules, Step};
use runtime_core::{StepKey, essence};
use shared::artifact::{Artifact, OwnedArtifact};
use shared::{ROBOT_GROUPS, Relation};

use Relation::*;

fn model() -> Model<32, 3> {
    let bytes = OwnedArtifact::random(32, &ROBOT_GROUPS, true, 3).view().encode_to_vec().unwrap();
    Model::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap()
}

const ALL: [bool; 3] = [true; 3];

#[test]
fn symbols_come_from_k_with_unknown_between_and_labels_beyond() {
    let m = model();
    // ROBOT_GROUPS = [off-on, facing, out-in]; labels()[0] at -1, labels()[1] at +1.
    assert_eq!(m.symbol(0, -1.0), Some(Off));
    assert_eq!(m.symbol(0, 1.1), Some(On));
    assert_eq!(m.symbol(0, 0.0), None, "between the labels: unknown");
    assert_eq!(m.symbol(2, 3.0), Some(In), "beyond a label's mean: that label");
    assert_eq!(m.symbol(1, 0.9), Some(Facing));
}

#[test]
fn the_likelihood_ratio_separates_still_from_moving() {
    let m = model();
    let c0 = [0.2, -0.5, 0.7];
    // The crossover of N(d; 0, 0.1) and N(d; 0, 1) per dimension is |d| = 0.72 for one
    // dimension; summed over three, small jitter is still, a jump is moving.
    assert!(!m.moving(&c0, &[0.25, -0.45, 0.72]));
    assert!(m.moving(&c0, &[1.2, -0.5, 0.7]));
    assert!(m.movement_llr(&c0, &[1.2, -0.5, 0.7]) > 0.0);
}

/// Feeds one pair frames of (fired, symbol of group 0) with the default rules.
fn run(frames: &[(bool, Option<Relation>)], applies: [bool; 3]) -> Vec<(u64, Option<Relation>, Relation)> {
    let mut e: Explainer<4, 16, 3> = Explainer::new(Rules::DEFAULT);
    for (t, &(fired, s)) in frames.iter().enumerate() {
        e.observe(t as u64, (2, 1), applies, [0.0; 3], fired, [s, None, None]).unwrap();
    }
    e.plan().iter().map(|s| (s.frame, s.from, s.to)).collect()
}

fn still(n: usize, s: Option<Relation>) -> Vec<(bool, Option<Relation>)> {
    vec![(false, s); n]
}

#[test]
fn a_change_on_a_slow_start_or_end_of_a_move_is_a_step() {
    // Off until the move's last frame, where the test no longer fires (minimum-jerk
    // ends barely move): on holds from there.
    let mut f = still(6, Some(Off));
    f.extend(vec![(true, Some(Off)); 6]);
    f.extend(still(8, Some(On)));
    assert_eq!(run(&f, ALL), [(12, Some(Off), On)]);
    // The change just before the test first fires belongs to the move too.
    let mut f = still(6, Some(Off));
    f.push((false, Some(On)));
    f.extend(vec![(true, Some(On)); 5]);
    f.extend(still(8, Some(On)));
    assert_eq!(run(&f, ALL), [(6, Some(Off), On)]);
}

#[test]
fn a_dip_through_unknown_and_a_one_frame_blip_are_no_steps() {
    let mut f = still(6, Some(Off));
    for s in [None, None, Some(Off), Some(On), Some(Off), None, Some(Off), Some(Off)] {
        f.push((true, s));
    }
    f.extend(still(8, Some(Off)));
    assert_eq!(run(&f, ALL), []);
}

#[test]
fn a_still_pair_changing_label_at_a_boundary_makes_no_step() {
    let mut f = still(10, Some(Off));
    f.extend(still(10, Some(On)));
    assert_eq!(run(&f, ALL), []);
}

#[test]
fn a_group_that_does_not_apply_makes_no_step_and_no_symbol() {
    let mut f = still(6, Some(Off));
    f.extend(vec![(true, Some(On)); 6]);
    f.extend(still(6, Some(On)));
    assert_eq!(run(&f, [false, true, true]), []);
    let mut e: Explainer<4, 16, 3> = Explainer::default();
    let s = e.observe(0, (2, 1), [false, true, true], [0.0; 3], false, [Some(Off), None, None]).unwrap();
    assert_eq!(s.symbols[0], None);
}

#[test]
fn a_moves_steps_stand_in_group_order_and_moves_in_time_order() {
    // ROBOT_GROUPS = [off-on, facing, out-in]. In the first move out-in (group 2)
    // commits two frames before off-on (group 0); in the second, facing (group 1)
    // commits first. Each move's steps stand in group order, the moves in time order.
    let mut e: Explainer<4, 16, 3> = Explainer::default();
    let mut t = 0u64;
    let mut feed = |e: &mut Explainer<4, 16, 3>, fired, d: [Option<Relation>; 3]| {
        e.observe(t, (2, 1), ALL, [0.0; 3], fired, d).unwrap();
        t += 1;
    };
    let start = [Some(Off), Some(NotFacing), Some(Out)];
    for _ in 0..6 {
        feed(&mut e, false, start);
    }
    for k in 0..6 {
        let d = [if k < 3 { Some(Off) } else { Some(On) }, Some(NotFacing), Some(In)];
        feed(&mut e, true, d);
    }
    let placed = [Some(On), Some(NotFacing), Some(In)];
    for _ in 0..8 {
        feed(&mut e, false, placed);
    }
    for k in 0..6 {
        let d = [if k < 3 { Some(On) } else { Some(Off) }, Some(Facing), Some(In)];
        feed(&mut e, true, d);
    }
    for _ in 0..8 {
        feed(&mut e, false, [Some(Off), Some(Facing), Some(In)]);
    }
    let plan: Vec<Relation> = e.plan().iter().map(|s| s.to).collect();
    assert_eq!(plan, [On, In, Off, Facing]);
    let frames: Vec<u64> = e.plan().iter().map(|s| s.frame).collect();
    assert!(frames[1] < frames[0] && frames[3] < frames[2], "the later group committed first: {frames:?}");
}

#[test]
fn segments_open_on_a_fire_bridge_short_gaps_and_close_after_still_frames() {
    let mut e: Explainer<4, 16, 3> = Explainer::default();
    let fires = [false, true, false, true, true, false, false, false, false];
    let mut moving = Vec::new();
    let mut closed = None;
    for (t, &f) in fires.iter().enumerate() {
        let s = e.observe(t as u64, (2, 1), ALL, [0.0; 3], f, [None; 3]).unwrap();
        moving.push(s.moving);
        if s.closed {
            closed = s.segment;
        }
    }
    assert_eq!(moving, [false, true, true, true, true, true, true, false, false]);
    let seg = closed.expect("the segment closed");
    assert_eq!((seg.first, seg.last), (1, 4));
}

#[test]
fn creeping_frames_extend_a_segment_but_never_open_one() {
    // c creeps by 0.5 a frame (above a creep of 0.45) on frames 3-4 and 9-10 around
    // fires on 5-8; alone, on frames 20-23, it opens nothing.
    let mut e: Explainer<4, 16, 3> = Explainer::new(Rules { creep: 0.45, ..Rules::DEFAULT });
    let mut c = 0.0f32;
    let mut segments = Vec::new();
    for t in 0..30u64 {
        let fired = (5..=8).contains(&t);
        c += match t {
            3 | 4 | 9 | 10 | 20..=23 => 0.5,
            5..=8 => 2.0,
            _ => 0.0,
        };
        let s = e.observe(t, (2, 1), ALL, [c, 0.0, 0.0], fired, [None; 3]).unwrap();
        if s.closed {
            segments.extend(s.segment);
        }
        assert!(!(s.moving && t >= 20), "frame {t}: creep alone opened a segment");
    }
    let seg: Vec<(u64, u64)> = segments.iter().map(|s| (s.first, s.last)).collect();
    assert_eq!(seg, [(3, 10)]);
}

#[test]
fn the_model_path_commits_a_move_from_off_to_on() {
    let m = model();
    // Unsmoothed: the jumps below are sized against the test itself.
    let mut e: Explainer<4, 8, 3> = Explainer::new(Rules { smoothing: 1.0, ..Rules::DEFAULT });
    let mut trace = vec![[-1.0, -1.0, -1.0]; 5];
    // Jumps of 1.3 in one dimension fire the test (the two still dimensions count
    // against it), the last 0.6 does not.
    trace.extend([[0.3, -1.0, -1.0], [1.6, -1.0, -1.0]]);
    trace.extend(vec![[1.0, -1.0, -1.0]; 6]);
    for (t, c) in trace.iter().enumerate() {
        e.update(&m, t as u64, (1, 2), ALL, *c).unwrap();
    }
    let plan: Vec<(Option<Relation>, Relation)> = e.plan().iter().map(|s| (s.from, s.to)).collect();
    assert_eq!(plan, [(Some(Off), On)]);
}

/// Frames on which the model's movement test fires for a pair whose `c` is `trace`.
fn fires(rules: Rules, trace: &[[f32; 3]]) -> Vec<bool> {
    let m = model();
    let mut e: Explainer<4, 8, 3> = Explainer::new(rules);
    let mut prev: Option<[f32; 3]> = None;
    let mut out = Vec::new();
    for (t, c) in trace.iter().enumerate() {
        let s = e.update(&m, t as u64, (1, 2), ALL, *c).unwrap();
        out.push(prev.is_some_and(|p| m.moving(&p, &s.c)));
        prev = Some(s.c);
    }
    out
}

#[test]
fn smoothing_quiets_a_jittering_still_pair_and_keeps_a_steady_move() {
    // A still pair whose c jumps by 1.4 in one dimension every other frame (a mask
    // changing by a pixel here and there): each jump fires the raw test.
    let jitter: Vec<[f32; 3]> = (0..12).map(|t| [if t % 2 == 0 { -1.0 } else { 0.4 }, -1.0, -1.0]).collect();
    let raw = Rules { smoothing: 1.0, ..Rules::DEFAULT };
    assert!(fires(raw, &jitter).iter().skip(1).all(|&f| f), "{:?}", fires(raw, &jitter));
    let smooth = fires(Rules::DEFAULT, &jitter);
    assert!(smooth.iter().skip(3).all(|&f| !f), "smoothed still frames fired: {smooth:?}");
    // A steady move of 3 per frame fires once under way, smoothed or not.
    let ramp: Vec<[f32; 3]> = (0..12).map(|t| [-10.0 + 3.0 * t as f32, -1.0, -1.0]).collect();
    let smooth = fires(Rules::DEFAULT, &ramp);
    assert!(smooth.iter().skip(2).all(|&f| f), "a steady move was missed: {smooth:?}");
    let r = Rules::DEFAULT;
    assert_eq!(r.smoothed(Some(&[1.0f32]), [2.0]), [r.smoothing * 2.0 + (1.0 - r.smoothing)]);
    assert_eq!(r.smoothed(None, [2.0f32]), [2.0], "a pair's first frame is its own");
}

#[test]
fn capacities_are_typed_errors() {
    let mut e: Explainer<1, 1, 3> = Explainer::default();
    e.observe(0, (1, 2), ALL, [0.0; 3], false, [None; 3]).unwrap();
    let err = e.observe(0, (2, 1), ALL, [0.0; 3], false, [None; 3]).unwrap_err();
    assert_eq!(err, CapacityError::Pairs(1));
    let mut t = 1;
    let mut feed = |e: &mut Explainer<1, 1, 3>, fired, s| {
        t += 1;
        e.observe(t, (1, 2), ALL, [0.0; 3], fired, [Some(s), None, None])
    };
    for _ in 0..5 {
        feed(&mut e, false, Off).unwrap();
    }
    for _ in 0..4 {
        feed(&mut e, true, On).unwrap();
    }
    assert_eq!(e.plan().len(), 1, "off -> on fits");
    let mut last = Ok(());
    for _ in 0..4 {
        last = last.and(feed(&mut e, true, Off).map(|_| ()));
    }
    assert_eq!(last.unwrap_err(), CapacityError::PlanSteps(1));
}

fn step(frame: u64, to: Relation) -> Step {
    Step { frame, target: 1, referent: 2, from: None, to }
}

fn essence_of(plans: &[&[Step]]) -> Vec<Relation> {
    let mut out: heapless::Vec<StepKey, 16> = heapless::Vec::new();
    essence(plans, &mut out).unwrap();
    out.iter().map(|k| k.to).collect()
}

/// Every order of `0..n`.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for at in 0..=p.len() {
            let mut q = p.clone();
            q.insert(at, n - 1);
            out.push(q);
        }
    }
    out
}

fn plan(to: &[Relation]) -> Vec<Step> {
    to.iter().enumerate().map(|(i, &r)| step(i as u64 + 1, r)).collect()
}

#[test]
fn one_missing_and_one_extra_step_do_not_decide_the_essence_in_any_order() {
    // Five demonstrations of [above, on, off]: one misses "above", one has an extra
    // "left" in the middle, one an extra "far" first. The paper's rule (steps in all of
    // them) would lose "above"; the consensus keeps the three steps, in every one of the
    // 120 orders.
    let truth = [Above, On, Off];
    let plans =
        [plan(&truth), plan(&[On, Off]), plan(&[Above, Left, On, Off]), plan(&[Far, Above, On, Off]), plan(&truth)];
    for order in permutations(plans.len()) {
        let ordered: Vec<&[Step]> = order.iter().map(|&i| plans[i].as_slice()).collect();
        assert_eq!(essence_of(&ordered), truth, "order {order:?}");
    }
}

#[test]
fn the_essence_orders_steps_as_most_plans_do() {
    // Two plans put "right" before "above", one puts it after: right comes first. An
    // order of the plans changes nothing.
    let a = plan(&[Behind, Right, Above, Front]);
    let b = plan(&[Behind, Above, Right, Front]);
    let c = plan(&[Behind, Right, Above, Front]);
    let plans: [&[Step]; 3] = [&a, &b, &c];
    for order in permutations(3) {
        let ordered: Vec<&[Step]> = order.iter().map(|&i| plans[i]).collect();
        assert_eq!(essence_of(&ordered), [Behind, Right, Above, Front], "order {order:?}");
    }
}

#[test]
fn the_essence_keeps_what_more_than_half_share_and_counts_repeats_apart() {
    // One plan: all of it. Two: what both share. The second "off" of off-on-off is a
    // step of its own.
    let a = [step(1, Above), step(2, Close), step(3, On), step(9, Left)];
    let b = [step(4, Above), step(5, Close), step(6, On)];
    let c = [step(1, Above), step(2, On), step(3, Right)];
    assert_eq!(essence_of(&[&a]), [Above, Close, On, Left]);
    assert_eq!(essence_of(&[&a, &c]), [Above, On]);
    assert_eq!(essence_of(&[&a, &b, &c]), [Above, Close, On]);
    let twice = plan(&[Off, On, Off]);
    let once = plan(&[On, Off]);
    assert_eq!(essence_of(&[&twice, &twice, &once]), [Off, On, Off]);
    assert_eq!(essence_of(&[&twice, &once, &once]), [On, Off]);
    assert_eq!(essence_of(&[]), []);
    let mut small: heapless::Vec<StepKey, 2> = heapless::Vec::new();
    assert_eq!(essence(&[&a], &mut small).unwrap_err(), CapacityError::PlanSteps(2));
}
