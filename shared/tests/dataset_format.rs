//! The dataset contract on its own: a frame written and read back is the same frame,
//! every refusal is typed, and the demo index keeps its JSON words.

use shared::dataset::{
    Behaviour, DemoIndex, DemoInfo, Frame, FramesView, HEADER_LEN, Header, HeaderError, Image, Kind, ObjectRecord,
    PlanStep, Record, RecordError, RobotTask, SetKind, Split, record_len,
};
use shared::{Colour, ConceptGroup, Material, Relation, RelationSet, Shape, Size};

const SIDE: usize = 8;

fn frame() -> Frame {
    let mut image = Image::new(SIDE, SIDE);
    for (i, p) in image.rgb.iter_mut().enumerate() {
        *p = [i as u8, 2 * i as u8, 255 - i as u8];
    }
    image.depth.iter_mut().enumerate().for_each(|(i, d)| *d = 1.0 + i as f32 / 64.0);
    image.instance[9] = 3;
    let object = ObjectRecord {
        id: 3,
        shape: Shape::Cup,
        colour: Colour::Purple,
        size: Size::Small,
        material: Material::Metal,
        centre: [0.5, -0.25, 0.75],
        radius: 0.04,
        yaw: 0.3,
        facing: [1.0, 0.0, 0.0],
    };
    let mut set = RelationSet::EMPTY;
    set.set(ConceptGroup::OffOn, Some(Relation::On));
    Frame {
        image,
        objects: vec![object, ObjectRecord { id: 4, shape: Shape::Cube, ..object }],
        moving: 0b10,
        labelled: true,
        pairs: vec![(3, 4, set), (4, 3, RelationSet::EMPTY)],
        pose: [0.1, 0.2, 0.3, 0.0, 1.5, -0.5],
        descriptions: vec!["the purple cup is on the cube".into(), String::new()],
    }
}

fn file(frames: &[Frame]) -> Vec<u8> {
    let mut out = Header { side: SIDE, kind: Kind::Demos, count: frames.len(), seed: 7 }.encode().to_vec();
    for f in frames {
        f.encode(SIDE, &mut out).unwrap();
    }
    out
}

#[test]
fn a_frame_round_trips_through_the_borrowed_view() {
    let f = frame();
    let bytes = file(&[f.clone(), f.clone()]);
    assert_eq!(bytes.len(), HEADER_LEN + 2 * record_len(SIDE));
    let view = FramesView::new(&bytes).unwrap();
    assert_eq!(view.header(), Header { side: SIDE, kind: Kind::Demos, count: 2, seed: 7 });
    let r = view.record(1).unwrap();
    assert!(view.record(2).is_none());
    assert_eq!(r.object_count(), 2);
    assert_eq!(r.object(0), Some(f.objects[0]));
    assert_eq!(r.pair(0), Some(f.pairs[0]));
    assert_eq!(r.pair(5), None);
    assert_eq!(r.description(0), "the purple cup is on the cube");
    assert_eq!(r.depth(63), f.image.depth[63]);
    assert_eq!(Frame::decode(SIDE, &r), f);
}

#[test]
fn every_refusal_is_typed() {
    let bytes = file(&[frame()]);
    assert_eq!(
        FramesView::new(&bytes[..bytes.len() - 1]).unwrap_err(),
        HeaderError::Truncated { expected: bytes.len() as u64, found: bytes.len() as u64 - 1 }
    );
    let mut bad = bytes.clone();
    bad[HEADER_LEN + 5] ^= 1;
    assert_eq!(FramesView::new(&bad).unwrap_err(), HeaderError::Record { index: 0, error: RecordError::Checksum });
    let mut bad = bytes.clone();
    bad[8] = 9;
    assert_eq!(FramesView::new(&bad).unwrap_err(), HeaderError::UnsupportedVersion(9));
    let rec = &bytes[HEADER_LEN..];
    assert_eq!(
        Record::new(SIDE + 1, rec).unwrap_err(),
        RecordError::Length { expected: record_len(SIDE + 1), found: rec.len() }
    );
    let mut f = frame();
    f.descriptions[0] = "x".repeat(1000);
    assert!(f.encode(SIDE, &mut Vec::new()).is_err(), "an over-long description is refused, not cut");
    let mut f = frame();
    f.image.depth.pop();
    let mut out = Vec::new();
    assert!(f.encode(SIDE, &mut out).is_err() && out.is_empty(), "nothing is written on error");
}

#[test]
fn the_index_keeps_its_words_and_types() {
    let info = DemoInfo {
        name: "on-20".into(),
        behaviour: RobotTask::On.into(),
        split: Split::Test,
        start: 0,
        frames: 1,
        target: 1,
        referent: 2,
        occluded: false,
        instruction: "put the red cube on the purple cup".into(),
        plan: vec![PlanStep {
            frame: 0,
            target: 1,
            referent: 2,
            group: ConceptGroup::OffOn,
            from: Some(Relation::Off),
            to: Relation::On,
        }],
        visible: vec![vec![1.0, 1.0]],
        truth_labels: vec![DemoInfo::pack_labels(&frame().pairs)],
    };
    let index = DemoIndex {
        kind: SetKind::Robot,
        seed: 0,
        side: SIDE,
        fps: 10,
        groups: shared::ROBOT_GROUPS.to_vec(),
        demos: vec![info],
    };
    let json = serde_json::to_string(&index).unwrap();
    for word in ["\"robot\"", "\"on\"", "\"test\"", "\"off-on\"", "\"from\":\"off\"", "\"facing\""] {
        assert!(json.contains(word), "{word} in {json}");
    }
    let back: DemoIndex = serde_json::from_str(&json).unwrap();
    assert_eq!(back, index);
    assert_eq!(back.demos[0].truth_label(0, 3, 4, ConceptGroup::OffOn), Some(Relation::On));
    assert_eq!(back.demos[0].truth_label(0, 4, 3, ConceptGroup::OffOn), None);
    assert_eq!(Behaviour::On.task(), Some(RobotTask::On));
    assert_eq!(Behaviour::of(SetKind::Chained).count(), 3);
    let bad = json.replace("\"off-on\"", "\"sideways\"");
    let e = serde_json::from_str::<DemoIndex>(&bad).unwrap_err().to_string();
    assert!(e.contains("sideways"), "{e}");
}
