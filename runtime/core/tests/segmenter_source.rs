//! The perception cycle with the robot's own segmenter as its source: it finds the
//! objects in colour and depth alone, names them with the model's heads, relates every
//! ordered pair; a frame it cannot trust (an object cut by the border) is refused with
//! the segmenter's named fault and adds no object (the last accepted frame's stand), and
//! the next good frame runs again.

mod common;

use common::{S, frame};
use runtime_core::SegmentFault;
use runtime_core::{CycleError, Isa, Model, Perception, Rules, Source};
use shared::ROBOT_GROUPS;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::messages::{CameraFrame, Stamp};

fn perception(source: Source) -> Perception<S, 3, 4, 12, 32> {
    let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5).view().encode_to_vec().unwrap();
    let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
    Perception::with_source(model, Rules::DEFAULT, source)
}

/// `frame(0)` as a real camera sends it: no table, no instance image.
fn raw(seq: u64) -> Box<CameraFrame<S, S>> {
    let mut f = frame(0);
    f.objects = Default::default();
    f.instance = [[0; S]; S];
    f.stamp = Stamp::new(seq, seq * 33_000_000);
    f
}

#[test]
fn the_segmenter_source_finds_names_and_relates_the_objects_of_a_raw_frame() {
    let mut p = perception(Source::ROBOT);
    let first = raw(1);
    p.cycle_all(&first).unwrap();
    let ids: Vec<u8> = p.objects().iter().map(|o| o.id).collect();
    assert_eq!(ids.len(), 4, "four blocks found: {ids:?}");
    assert_eq!(p.pairs().len(), 12, "every ordered pair related");
    for o in p.objects() {
        // The random model has colour, shape and size heads: each names something, surely or not.
        assert!(o.attributes.colour.is_some() && o.attributes.shape.is_some(), "{o}");
        assert!(o.confidence[0] > 0.0 && o.confidence[0] <= 1.0, "{o}");
        let pixels = p.instance(&first).as_flattened().iter().filter(|&&i| i == o.id).count();
        assert_eq!(pixels, 64, "each 8 x 8 block is its mask: {o}");
    }
    // The same objects keep their ids in the next frame.
    p.cycle_all(&raw(2)).unwrap();
    assert_eq!(p.objects().iter().map(|o| o.id).collect::<Vec<_>>(), ids);
}

#[test]
fn an_object_cut_by_the_border_refuses_the_frame_by_name_and_makes_nothing_up() {
    let mut p = perception(Source::ROBOT);
    p.cycle_all(&raw(1)).unwrap();
    let before: Vec<u8> = p.objects().iter().map(|o| o.id).collect();
    let mut cut = raw(2);
    for row in &mut cut.depth[12..16] {
        row[..3].fill(5.5);
    }
    let e = p.cycle_all(&cut).unwrap_err();
    assert!(matches!(e, CycleError::Segment(SegmentFault::TouchesBorder { u: 0, .. })), "{e}");
    assert!(e.to_string().contains("touches the image border"), "{e}");
    let after: Vec<u8> = p.objects().iter().map(|o| o.id).collect();
    assert_eq!(after, before, "the refused frame adds no object; the last accepted frame's stand");
    assert_eq!(p.rejected(), 1);
    p.cycle_all(&raw(3)).unwrap();
    assert_eq!(p.objects().iter().map(|o| o.id).collect::<Vec<_>>(), before, "the next good frame runs again");
}

#[test]
fn the_given_source_reads_the_frames_table_and_masks() {
    let mut p = perception(Source::Given);
    let mut f = frame(0);
    f.stamp = Stamp::new(1, 33_000_000);
    p.cycle_all(&f).unwrap();
    assert_eq!(p.objects().iter().map(|o| o.id).collect::<Vec<_>>(), [1, 2, 3, 4]);
    assert_eq!(p.pairs().len(), 12);
    // A raw frame has no objects for a given source: nothing is segmented.
    p.cycle_all(&raw(2)).unwrap();
    assert!(p.objects().is_empty());
}

#[test]
fn a_pair_whose_target_left_the_view_does_not_hold() {
    // A random model whose K decides some relation of some pair in the first frame (the
    // seeds are tried in order: deterministic).
    let (mut p, (t, r, y)) = (1..=64)
        .find_map(|seed| {
            let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, seed).view().encode_to_vec().unwrap();
            let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
            let mut p = Perception::<S, 3, 4, 12, 32>::with_source(model, Rules::DEFAULT, Source::ROBOT);
            p.cycle_all(&raw(1)).unwrap();
            let decided =
                p.pairs().iter().find_map(|s| s.decided.iter().flatten().next().map(|&y| (s.target, s.referent, y)));
            decided.map(|d| (p, d))
        })
        .expect("some random model's K decides a relation");
    assert!(p.holds(t, r, y));
    // The target's block goes: its pixels become the far background.
    let mut gone = raw(2);
    let mask = p.instance(&raw(1)).map(|row| row.map(|id| id == t));
    for (v, row) in mask.iter().enumerate() {
        for (u, &m) in row.iter().enumerate() {
            if m {
                gone.depth[v][u] = 6.0;
                gone.rgb[v][u] = [0; 3];
            }
        }
    }
    p.cycle_all(&gone).unwrap();
    assert!(!p.objects().iter().any(|o| o.id == t), "the target is out of view");
    assert!(p.pairs().iter().any(|s| s.target == t && s.referent == r), "its pair's last state is kept");
    assert!(!p.holds(t, r, y), "but a pair not in view does not hold");
}
