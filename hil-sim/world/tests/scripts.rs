//! Natural chained demonstrations and scripts files: the authors' setting (a large
//! referent, movers of both sizes, occluders that hide the mover), the designed plan as
//! the truth, a scripts file that records the same demos as the draw it was written
//! from, and malformed files refused by field.

use shared::dataset::{DemoSet, SetKind};
use shared::{Relation, Size};
use world::{SetOptions, parse_scripts, script_json, write_set};

fn natural(seed: u64, name: &str) -> (testkit::TempDir, DemoSet) {
    let dir = testkit::TempDir::new(name);
    write_set(&dir, &SetOptions::new(SetKind::Chained, seed, 64)).unwrap();
    let s = DemoSet::open(&dir).unwrap();
    (dir, s)
}

#[test]
fn natural_demos_draw_the_authors_setting_and_score_the_designed_plan() {
    for seed in [0, 5] {
        let (_dir, s) = natural(seed, "natural");
        assert_eq!(s.index.demos.len(), 24);
        let mut sizes = std::collections::BTreeSet::new();
        for d in &s.index.demos {
            let first = s.frames.frame(d.start);
            let referent = first.objects.iter().find(|o| o.id == d.referent).unwrap();
            let mover = first.objects.iter().find(|o| o.id == d.target).unwrap();
            assert_eq!(referent.size, Size::Large, "{}", d.name);
            sizes.insert(mover.size);
            let plan: Vec<Relation> = d.plan.iter().map(|p| p.to).collect();
            let want: &[Relation] = match d.behaviour.word() {
                "c-shape" => &[Relation::Behind, Relation::Right, Relation::Front],
                "off-on-off" => &[Relation::Above, Relation::On, Relation::Off],
                _ => &[Relation::Above, Relation::Right],
            };
            assert_eq!(plan, want, "{}", d.name);
            // The path ends where the plan does: at the last frame the labels hold its
            // last step (earlier steps may be passed through: off-on-off is above the
            // referent only while on it).
            let end = d.plan.last().unwrap();
            assert_eq!(d.truth_label(d.frames - 1, d.target, d.referent, end.group), Some(end.to), "{}", d.name);
            // Dated in order.
            assert!(d.plan.windows(2).all(|w| w[0].frame <= w[1].frame), "{}: {:?}", d.name, d.plan);
        }
        assert_eq!(sizes.len(), 2, "seed {seed}: movers of both sizes");
        // Occluders hide the mover for part of the path in some demonstrations (an
        // off-on-off path stays by the referent, where a stack in front may hide less
        // than half of the mover), never at its rests.
        let hidden = s.index.demos.iter().filter(|d| d.occluded && d.visible.iter().any(|v| v[1] < 0.5)).count();
        assert!(hidden >= 1, "seed {seed}: {hidden} occluders hide the mover");
        for b in ["c-shape", "off-on-off", "jump-over"] {
            let demos: Vec<_> = s.index.demos.iter().filter(|d| d.behaviour.word() == b).collect();
            let occluded: Vec<_> = demos.iter().filter(|d| d.occluded).collect();
            assert!(!occluded.is_empty() && occluded.len() <= 3, "{b}: {} occluded", occluded.len());
            for d in &demos {
                let seen: Vec<f32> = d.visible.iter().map(|v| v[1]).collect();
                if d.occluded {
                    assert!(seen[0] >= 0.5 && seen[seen.len() - 1] >= 0.5, "{}: seen at rest {seen:?}", d.name);
                }
            }
        }
    }
}

#[test]
fn a_scripts_file_records_the_demos_it_was_written_from() {
    let (dir, _) = natural(3, "natural-3");
    let file = world::ScriptFile { demos: world::natural_chained(3).iter().map(script_json).collect() };
    let text = serde_json::to_string_pretty(&file).unwrap();
    let specs = parse_scripts(&text).unwrap();
    let again = testkit::TempDir::new("from-file");
    write_set(&again, &SetOptions { specs: Some(specs), ..SetOptions::new(SetKind::Chained, 3, 64) }).unwrap();
    let a = std::fs::read(dir.join("frames.bin")).unwrap();
    let b = std::fs::read(again.join("frames.bin")).unwrap();
    assert!(a == b, "the file's demos are the draw's, frame for frame");
    assert_eq!(std::fs::read(dir.join("demos.json")).unwrap(), std::fs::read(again.join("demos.json")).unwrap());
}

const GOOD: &str = r#"{"demos": [{
  "behaviour": "c-shape",
  "objects": [
    {"id": 1, "shape": "cube", "size": "large", "colour": "red", "at": [0.0, 0.0]},
    {"id": 2, "shape": "sphere", "size": "small", "colour": "blue", "material": "metal", "at": [-2.0, -1.8]}
  ],
  "mover": 2, "referent": 1,
  "path": [{"kind": "line", "to": [-2.0, 1.9]}, {"kind": "line", "to": [1.8, 1.9]},
           {"kind": "arc", "to": [1.8, -1.6], "lift": 0.5}],
  "timing": {"law": "constant", "speed": 0.3},
  "plan": ["behind", "right", "front"]
}]}"#;

#[test]
fn a_good_scripts_file_records_its_plan() {
    let specs = parse_scripts(GOOD).unwrap();
    let dir = testkit::TempDir::new("good");
    let index =
        write_set(&dir, &SetOptions { specs: Some(specs), ..SetOptions::new(SetKind::Chained, 0, 32) }).unwrap();
    assert_eq!(index.demos.len(), 1);
    let d = &index.demos[0];
    assert_eq!(d.name, "c-shape-0");
    assert_eq!(d.plan.iter().map(|p| p.to).collect::<Vec<_>>(), [Relation::Behind, Relation::Right, Relation::Front]);
    assert!(d.frames > 30, "three segments at 0.3 units a frame with holds: {} frames", d.frames);
}

#[test]
fn malformed_scripts_are_refused_by_field() {
    let cases: [(&str, &str, &str); 12] = [
        ("\"c-shape\"", "\"c-shap\"", "demos[0].behaviour"),
        ("\"c-shape\"", "\"left-right\"", "demos[0].behaviour"),
        ("\"shape\": \"sphere\"", "\"shape\": \"cup\"", "demos[0].objects[1].shape"),
        ("\"size\": \"small\"", "\"size\": \"tiny\"", "demos[0].objects[1].size"),
        ("\"at\": [-2.0, -1.8]", "\"at\": [-2.0]", "demos[0].objects[1].at"),
        ("\"at\": [0.0, 0.0]", "\"at\": [0.0, 0.0, -3.0]", "demos[0].objects[0].at"),
        ("\"mover\": 2", "\"mover\": 7", "demos[0].mover"),
        ("\"lift\": 0.5", "\"lift\": -1.0", "demos[0].path[2].lift"),
        ("\"to\": [1.8, 1.9]", "\"to\": [1.8, NaN]", ""),
        ("\"speed\": 0.3", "\"speed\": 0.0", "demos[0].timing.speed"),
        ("\"right\", \"front\"", "\"right\", \"in\"", "demos[0].plan[2]"),
        ("\"right\", \"front\"", "\"rigth\", \"front\"", "demos[0].plan[1]"),
    ];
    for (from, to, field) in cases {
        assert!(GOOD.contains(from), "{from}");
        let text = GOOD.replacen(from, to, 1);
        let err = parse_scripts(&text).unwrap_err();
        assert_eq!(err.field, field, "{to}: {err}");
        assert!(!err.problem.is_empty());
    }
    let err = parse_scripts(&GOOD.replacen("\"mover\"", "\"movr\"", 1)).unwrap_err();
    assert!(err.to_string().contains("movr"), "{err}");
    let err = parse_scripts(&GOOD.replacen("\"id\": 2", "\"id\": 1", 1)).unwrap_err();
    assert_eq!(err.field, "demos[0].objects[1].id", "{err}");
    assert_eq!(parse_scripts(r#"{"demos": []}"#).unwrap_err().field, "demos");
}
