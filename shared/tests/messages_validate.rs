//! Each IPC message's `validate()` accepts a good message and rejects every class of
//! bad field with a typed error.

use shared::messages::*;
use shared::{Attributes, Colour, Relation, Shape};

fn good_frame() -> Box<Frame64> {
    let mut f = Box::new(Frame64::zeroed());
    f.stamp = Stamp::new(5, 5_000_000);
    f.intrinsics = Intrinsics { fx: 70.0, fy: 70.0, cx: 32.0, cy: 32.0 };
    let red = Attributes { colour: Some(Colour::Red), shape: Some(Shape::Cube), ..Default::default() };
    f.objects.push(ObjectEntry::new(1, &red)).unwrap();
    f.objects.push(ObjectEntry::new(2, &Attributes::default())).unwrap();
    for row in f.depth.iter_mut() {
        row.fill(6.5);
    }
    f.instance[10][10] = 1;
    f.instance[20][30] = 2;
    f
}

#[test]
fn camera_frame() {
    let prev = Some(Stamp::new(4, 4_000_000));
    good_frame().validate(prev).unwrap();

    let mut f = good_frame();
    f.depth[3][7] = f32::NAN;
    assert_eq!(f.validate(prev), Err(MessageError::NonFinite { field: "depth", index: 3 * 64 + 7 }));

    let mut f = good_frame();
    f.depth[0][1] = -0.5;
    assert_eq!(f.validate(prev), Err(MessageError::OutOfRange { field: "depth", index: 1 }));

    let mut f = good_frame();
    f.instance[1][2] = 9;
    assert_eq!(f.validate(prev), Err(MessageError::UnknownObjectId { id: 9, pixel: 64 + 2 }));

    let mut f = good_frame();
    f.instance[20][30] = 0;
    assert_eq!(f.validate(prev), Err(MessageError::EmptyMask { id: 2 }));

    let mut f = good_frame();
    f.objects.entries[1].id = 1;
    assert_eq!(f.validate(prev), Err(MessageError::DuplicateObjectId { id: 1 }));

    let mut f = good_frame();
    f.objects.entries[1].colour = 77;
    assert_eq!(f.validate(prev), Err(MessageError::OutOfRange { field: "objects.attributes", index: 1 }));

    let mut f = good_frame();
    f.objects.count = (MAX_OBJECTS + 1) as u8;
    assert!(matches!(f.validate(prev), Err(MessageError::CountExceeded { .. })));

    let mut f = good_frame();
    f.intrinsics.fx = f32::INFINITY;
    assert_eq!(f.validate(prev), Err(MessageError::NonFinite { field: "intrinsics", index: 0 }));
    f.intrinsics.fx = 0.0;
    assert_eq!(f.validate(prev), Err(MessageError::OutOfRange { field: "intrinsics", index: 0 }));

    let f = good_frame();
    assert_eq!(
        f.validate(Some(Stamp::new(5, 1))),
        Err(MessageError::NonIncreasing { field: "sequence", previous: 5, found: 5 })
    );
    assert_eq!(
        f.validate(Some(Stamp::new(1, 5_000_000))),
        Err(MessageError::NonIncreasing { field: "timestamp_ns", previous: 5_000_000, found: 5_000_000 })
    );
}

#[test]
fn object_table_is_bounded() {
    let mut t = ObjectTable::default();
    for id in 1..=MAX_OBJECTS as u8 {
        t.push(ObjectEntry::new(id, &Attributes::default())).unwrap();
    }
    assert!(t.push(ObjectEntry::new(99, &Attributes::default())).is_err());
    assert_eq!(t.index_of(3), Some(2));
}

#[test]
fn joint_messages() {
    let s = JointState { stamp: Stamp::new(2, 2), ..Default::default() };
    s.validate(Some(Stamp::new(1, 1))).unwrap();
    let mut bad = s;
    bad.velocity[4] = f64::NAN;
    assert_eq!(bad.validate(None), Err(MessageError::NonFinite { field: "velocity", index: 4 }));
    let mut bad = s;
    bad.effort[6] = f64::INFINITY;
    assert_eq!(bad.validate(None), Err(MessageError::NonFinite { field: "effort", index: 6 }));
    assert!(matches!(s.validate(Some(Stamp::new(3, 3))), Err(MessageError::NonIncreasing { .. })));

    let c = JointCommand { stamp: Stamp::new(2, 2), ..Default::default() };
    c.validate(None).unwrap();
    assert_eq!(c.gripper(), Some(shared::messages::Gripper::Closed), "the default holds");
    let mut bad = c;
    bad.gripper = 2;
    assert_eq!(bad.validate(None), Err(MessageError::OutOfRange { field: "gripper", index: 0 }));
    let mut bad = c;
    bad.position[0] = f64::NAN;
    assert_eq!(bad.validate(None), Err(MessageError::NonFinite { field: "position", index: 0 }));
    let mut bad = c;
    bad.acceleration[2] = f64::NEG_INFINITY;
    assert_eq!(bad.validate(None), Err(MessageError::NonFinite { field: "acceleration", index: 2 }));
}

#[test]
fn task_request() {
    let t = TaskRequest::new(Stamp::new(1, 1), "put the red cube on the purple cup").unwrap();
    t.validate(None).unwrap();
    assert_eq!(t.instruction().unwrap().relations.get(shared::ConceptGroup::OffOn), Some(Relation::On));

    let long = "a".repeat(INSTRUCTION_CAPACITY + 1);
    assert!(matches!(TaskRequest::new(Stamp::new(1, 1), &long), Err(MessageError::CountExceeded { .. })));

    let bad = TaskRequest::new(Stamp::new(1, 1), "put the red cube on").unwrap();
    assert!(matches!(bad.validate(None), Err(MessageError::BadInstruction { offset: 19, .. })));

    let mut bad = t;
    bad.text[4] = 0xFF;
    assert_eq!(bad.validate(None), Err(MessageError::NotUtf8 { offset: 4 }));

    let mut bad = t;
    bad.len = (INSTRUCTION_CAPACITY + 5) as u16;
    assert!(matches!(bad.validate(None), Err(MessageError::CountExceeded { .. })));

    assert!(matches!(t.validate(Some(Stamp::new(1, 0))), Err(MessageError::NonIncreasing { .. })));
}

fn good_explanation() -> Explanation {
    let mut e = Explanation::default();
    e.stamp = Stamp::new(3, 3);
    e.frame_sequence = 40;
    e.pairs[0] = PairExplanation::new(1, 2, true, &[Some(Relation::Off), None, Some(Relation::Out)]);
    e.pairs[1] = PairExplanation::new(2, 1, false, &[None, None, None]);
    e.pair_count = 2;
    e.plan[0] = PlanStep::new(30, 1, 2, None, Relation::Off);
    e.plan[1] = PlanStep::new(38, 1, 2, Some(Relation::Off), Relation::On);
    e.plan_len = 2;
    e
}

#[test]
fn explanation() {
    good_explanation().validate(None).unwrap();

    let mut e = good_explanation();
    e.pairs[1].referent = 2;
    assert_eq!(e.validate(None), Err(MessageError::Inconsistent { field: "pairs.ids", index: 1 }));

    let mut e = good_explanation();
    e.pairs[0].moving = 2;
    assert_eq!(e.validate(None), Err(MessageError::OutOfRange { field: "pairs.moving", index: 0 }));

    let mut e = good_explanation();
    e.pairs[0].symbols[1] = 200;
    assert_eq!(e.validate(None), Err(MessageError::OutOfRange { field: "pairs.symbols", index: 0 }));

    let mut e = good_explanation();
    e.pairs[0].symbols[1] = Relation::On.code();
    assert_eq!(e.validate(None), Err(MessageError::Inconsistent { field: "pairs.symbols", index: 0 }));

    let mut e = good_explanation();
    e.plan[1].from = Relation::Left.code();
    assert_eq!(e.validate(None), Err(MessageError::Inconsistent { field: "plan.from", index: 1 }));

    let mut e = good_explanation();
    e.plan[1].to = NONE_CODE;
    assert_eq!(e.validate(None), Err(MessageError::OutOfRange { field: "plan.to", index: 1 }));

    let mut e = good_explanation();
    e.plan[1].frame_sequence = 10;
    assert_eq!(e.validate(None), Err(MessageError::Inconsistent { field: "plan.frame_sequence", index: 1 }));

    let mut e = good_explanation();
    e.plan_len = (MAX_PLAN_STEPS + 1) as u8;
    assert!(matches!(e.validate(None), Err(MessageError::CountExceeded { field: "plan_len", .. })));

    let mut e = good_explanation();
    e.pair_count = (MAX_PAIRS + 1) as u8;
    assert!(matches!(e.validate(None), Err(MessageError::CountExceeded { field: "pair_count", .. })));

    assert!(matches!(good_explanation().validate(Some(Stamp::new(9, 9))), Err(MessageError::NonIncreasing { .. })));
}

#[test]
fn runtime_status() {
    let mut s = RuntimeStatus::default();
    s.stamp = Stamp::new(1, 1);
    s.perception_cycles = 10;
    s.perception_overruns = 1;
    s.validate(None).unwrap();
    assert_eq!(s.mode(), Some(RuntimeMode::Idle));
    let mut bad = s;
    bad.mode = 99;
    assert_eq!(bad.validate(None), Err(MessageError::OutOfRange { field: "mode", index: 0 }));
    let mut bad = s;
    bad.last_fault = 99;
    assert_eq!(bad.validate(None), Err(MessageError::OutOfRange { field: "last_fault", index: 0 }));
    assert_eq!(s.task_outcome(), Some(shared::messages::TaskOutcome::None));
    let mut bad = s;
    bad.task_outcome = 5;
    assert_eq!(bad.validate(None), Err(MessageError::OutOfRange { field: "task_outcome", index: 0 }));
    let mut bad = s;
    bad.control_overruns = 1;
    assert_eq!(bad.validate(None), Err(MessageError::Inconsistent { field: "control_overruns", index: 0 }));
    assert!(matches!(s.validate(Some(Stamp::new(1, 0))), Err(MessageError::NonIncreasing { .. })));
}

#[test]
fn messages_have_fixed_sizes() {
    // The layouts are part of the contract between processes; a change here is a
    // protocol change.
    assert_eq!(core::mem::size_of::<Stamp>(), 16);
    assert_eq!(core::mem::size_of::<JointState>(), 16 + 3 * 7 * 8);
    assert_eq!(core::mem::size_of::<JointCommand>(), 16 + 3 * 7 * 8 + 8);
    assert_eq!(core::mem::size_of::<TaskRequest>(), 16 + 8 + INSTRUCTION_CAPACITY);
    assert_eq!(core::mem::size_of::<Frame128>(), 16 + 16 + 8 + 8 * MAX_OBJECTS + 128 * 128 * (4 + 3 + 1));
}
