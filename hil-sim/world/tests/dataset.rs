//! The BlocksWorld dataset: determinism, the unknown fractions against the paper's,
//! descriptions that parse back to their labels, and readers that refuse damaged files.

use std::path::Path;
use world::Geometry as _;

use shared::Instruction;
use shared::dataset::{Frames, FramesError, HeaderError, RecordError};
use world::LabelConfig;
use world::SensorNoise;
use world::{PAPER_UNKNOWN, write_blocksworld};

fn tmp(name: &str) -> testkit::TempDir {
    testkit::TempDir::new(name)
}

fn write(dir: &Path, scenes: usize, seed: u64, side: usize) -> world::DatasetSummary {
    write_blocksworld(dir, scenes, seed, side, &LabelConfig::default(), SensorNoise::CLEAN, false).unwrap()
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let (a, b, c) = (tmp("det-a"), tmp("det-b"), tmp("det-c"));
    write(&a, 12, 7, 64);
    write(&b, 12, 7, 64);
    write(&c, 12, 8, 64);
    for f in ["frames.bin", "summary.json", "preview.png"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f}");
    }
    assert_ne!(std::fs::read(a.join("frames.bin")).unwrap(), std::fs::read(c.join("frames.bin")).unwrap());
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn unknown_fractions_stay_near_the_papers() {
    let dir = tmp("fractions");
    let s = write(&dir, 200, 0, 32);
    println!("{}", s.table());
    assert_eq!(s.ordered_pairs, 200 * 12);
    assert_eq!(s.relationships, 200 * 12 * 6);
    for ((g, ours, paper), want) in s.unknown_percent.iter().zip(PAPER_UNKNOWN) {
        assert_eq!(*paper, want);
        assert!(
            (ours - paper).abs() <= 12.0,
            "{g}: {ours:.1}% unknown, the paper {paper}% (more than 12 points apart)"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn every_description_parses_back_to_its_labels() {
    let dir = tmp("descriptions");
    write(&dir, 60, 5, 32);
    let frames = Frames::open(&dir.join("frames.bin")).unwrap();
    let mut checked = 0;
    for i in 0..frames.len() {
        let f = frames.frame(i);
        assert_eq!(f.objects.len(), 4);
        assert_eq!(f.pairs.len(), 12);
        for ((t, r, labels), text) in f.pairs.iter().zip(&f.descriptions) {
            let mut blocksworld = *labels;
            blocksworld.set(shared::ConceptGroup::Facing, None);
            if labels.is_empty() {
                assert!(text.is_empty());
                continue;
            }
            let parsed = Instruction::parse(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            assert_eq!(parsed.relations, *labels, "{text:?}");
            let target = f.objects.iter().find(|o| o.id == *t).unwrap();
            let referent = f.objects.iter().find(|o| o.id == *r).unwrap();
            assert!(parsed.target.matches(&target.attributes()), "{text:?}");
            assert!(parsed.referent.matches(&referent.attributes()), "{text:?}");
            assert_eq!(blocksworld, *labels, "BlocksWorld pairs carry no facing label");
            checked += 1;
        }
    }
    assert!(checked > 600, "checked {checked}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn every_object_has_at_least_100_pixels_at_128() {
    let dir = tmp("pixels");
    write(&dir, 30, 2, 128);
    let frames = Frames::open(&dir.join("frames.bin")).unwrap();
    for i in 0..frames.len() {
        let f = frames.frame(i);
        let counts = f.image.pixel_counts();
        for o in &f.objects {
            assert!(counts[usize::from(o.id)] >= 100, "scene {i} object {} has {} px", o.id, counts[usize::from(o.id)]);
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn readers_refuse_truncated_and_corrupted_files_naming_them() {
    let dir = tmp("damaged");
    write(&dir, 4, 1, 32);
    let path = dir.join("frames.bin");
    let good = std::fs::read(&path).unwrap();
    let bad = dir.join("bad.bin");

    std::fs::write(&bad, &good[..good.len() - 10]).unwrap();
    let e = Frames::open(&bad).unwrap_err();
    assert!(matches!(e, FramesError::Invalid { source: HeaderError::Truncated { .. }, .. }), "{e}");
    assert!(e.to_string().contains("bad.bin"), "{e}");

    let mut c = good.clone();
    c[64 + 100] ^= 0x40;
    std::fs::write(&bad, &c).unwrap();
    let e = Frames::open(&bad).unwrap_err();
    assert!(
        matches!(
            e,
            FramesError::Invalid { source: HeaderError::Record { index: 0, error: RecordError::Checksum }, .. }
        ),
        "{e}"
    );
    assert_eq!(e.path(), bad.as_path());

    let mut c = good.clone();
    let last = c.len() - 1;
    c[last] ^= 1;
    std::fs::write(&bad, &c).unwrap();
    let e = Frames::open(&bad).unwrap_err();
    assert!(
        matches!(
            e,
            FramesError::Invalid { source: HeaderError::Record { index: 3, error: RecordError::Checksum }, .. }
        ),
        "{e}"
    );

    // A record whose checksum holds but whose object has a shape code no build knows:
    // a typed error naming the record, the object and the code, not a silent default.
    let mut c = good.clone();
    let rlen = shared::dataset::record_len(32);
    let shape_at = 64 + rlen + 8 * 32 * 32 + 4 + 1; // record 1, object 0, shape byte
    c[shape_at] = 200;
    let crc = shared::artifact::crc32(&c[64 + rlen..64 + 2 * rlen - 4]);
    c[64 + 2 * rlen - 4..64 + 2 * rlen].copy_from_slice(&crc.to_le_bytes());
    std::fs::write(&bad, &c).unwrap();
    let e = Frames::open(&bad).unwrap_err();
    let want = RecordError::BadCode { object: 0, attribute: "shape", code: 200 };
    assert!(
        matches!(e, FramesError::Invalid { source: HeaderError::Record { index: 1, error }, .. } if error == want),
        "{e}"
    );
    assert!(e.to_string().contains("record 1: object 0: shape code 200"), "{e}");

    let mut c = good.clone();
    c[17] ^= 1;
    std::fs::write(&bad, &c).unwrap();
    assert!(matches!(Frames::open(&bad).unwrap_err(), FramesError::Invalid { source: HeaderError::BadHeader, .. }));

    let mut c = good.clone();
    c[0] = b'Y';
    std::fs::write(&bad, &c).unwrap();
    assert!(matches!(Frames::open(&bad).unwrap_err(), FramesError::Invalid { source: HeaderError::BadMagic, .. }));

    std::fs::write(&bad, &good[..20]).unwrap();
    assert!(matches!(
        Frames::open(&bad).unwrap_err(),
        FramesError::Invalid { source: HeaderError::Truncated { .. }, .. }
    ));

    let missing = dir.join("missing.bin");
    let e = Frames::open(&missing).unwrap_err();
    assert!(matches!(&e, FramesError::Io { path, .. } if path == &missing), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn records_round_trip() {
    let dir = tmp("roundtrip");
    write(&dir, 3, 4, 32);
    let frames = Frames::open(&dir.join("frames.bin")).unwrap();
    let again = world::Placement::default().scene(4, 1);
    let stored = again.objects.clone();
    assert_eq!(frames.frame(1).objects, stored, "stored objects are the generated scene");
    let image = world::render_scene(&again, 32);
    assert_eq!(frames.frame(1).image, image);
    // With camera noise (the default of `hil-sim dataset`) colour, depth and masks
    // differ from the exact render; the masks in a pixel here and there.
    let noisy = tmp("roundtrip-noisy");
    write_blocksworld(&noisy, 3, 4, 32, &LabelConfig::default(), SensorNoise::CAMERA, false).unwrap();
    let n = Frames::open(&noisy.join("frames.bin")).unwrap().frame(1).image;
    let differ = n.instance.iter().zip(&image.instance).filter(|(a, b)| a != b).count();
    let objects = image.instance.iter().filter(|&&i| i != 0).count();
    assert!(differ > 0 && differ * 4 < objects, "{differ} mask pixels of {objects} differ");
    assert_ne!(n.depth, image.depth);
    assert_ne!(n.rgb, image.rgb);
    std::fs::remove_dir_all(dir).ok();
    std::fs::remove_dir_all(noisy).ok();
}

#[test]
fn lifted_objects_are_above_and_off_what_is_below_them() {
    use shared::{ConceptGroup, Relation};
    use world::Domain;
    use world::Labeller;
    use world::Placement;
    let labeller = Labeller::new(&LabelConfig::default(), Domain::BlocksWorld);
    let (mut lifted, mut over) = (0, 0);
    for i in 0..300 {
        let scene = Placement::default().scene(3, i);
        for j in &scene.objects {
            let table = Domain::BlocksWorld.table_z();
            let clear = j.bottom(Domain::BlocksWorld) - table;
            if j.shape.is_container() || clear < 0.25 {
                continue;
            }
            // Resting on something also raises the bottom; a lifted object rests on nothing.
            let rests = scene
                .objects
                .iter()
                .any(|i| i.id != j.id && labeller.label(j, i).get(ConceptGroup::OffOn) == Some(Relation::On));
            let in_tray = scene
                .objects
                .iter()
                .any(|i| i.id != j.id && labeller.label(j, i).get(ConceptGroup::OutIn) == Some(Relation::In));
            if rests || in_tray {
                continue;
            }
            lifted += 1;
            for i in scene.objects.iter().filter(|i| i.id != j.id && !i.shape.is_container()) {
                let d = (j.centre[0] - i.centre[0]).abs().max((j.centre[1] - i.centre[1]).abs());
                if d < i.radius && j.centre[2] > i.centre[2] {
                    over += 1;
                    let l = labeller.label(j, i);
                    assert_eq!(l.get(ConceptGroup::OffOn), Some(Relation::Off), "scene {i:?}");
                    assert_eq!(l.get(ConceptGroup::BelowAbove), Some(Relation::Above));
                }
            }
        }
    }
    // About a sixth of the non-tray objects are lifted; some hover over another.
    assert!(lifted >= 90, "{lifted} lifted objects in 300 scenes");
    assert!(over >= 20, "{over} lifted objects over another");
}
