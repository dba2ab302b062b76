//! The explanation rules without the network: the oracle (the labeller's labels
//! on the frames a camera can judge, and the true motion) in place of the model, through
//! the runtime's explainer and essence, on every repetitive and chained demonstration of
//! sets of several seeds. Where the truth is read from the labels (repetitive and
//! scripted chained sets) the explained plans must equal it and the task essence must
//! be exact for every behaviour and every demonstration order: whatever a model's
//! figures miss then comes from its latent, not from the rules. Where the truth is the
//! designed plan (natural chained sets), the labels must read every designed step in
//! order (an occluder may hide one): the one labeller says the demos do what they were
//! designed to.

use std::path::Path;

use shared::dataset::{DemoSet, SetKind};
use trainer::eval::{describe, explain_oracle};
use trainer::plan_metrics::{ORDERS, essence_of, order};
use world::SensorNoise;
use world::{SetOptions, Style, write_set};

fn set(dir: &Path, kind: SetKind, seed: u64, style: Style) -> DemoSet {
    let out = dir.join(format!("{kind:?}-{seed}-{}", style.word()));
    let o = SetOptions { style, ..SetOptions::new(kind, seed, 32).with_noise(SensorNoise::CLEAN) };
    write_set(&out, &o).unwrap();
    DemoSet::open(&out).unwrap()
}

#[test]
fn the_labels_read_every_designed_step_of_a_natural_demonstration() {
    let dir = tests::TempDir::new("oracle-natural");
    for seed in [3, 41] {
        let s = set(&dir, SetKind::Chained, seed, Style::Natural);
        for (o, d) in explain_oracle(&s).unwrap().iter().zip(&s.index.demos) {
            let mut rest = o.plan.iter();
            let found = o.truth.iter().filter(|step| rest.any(|p| p == *step)).count();
            let why = format!("seed {seed}, {}: {:?} within {:?}", o.name, describe(&o.truth), describe(&o.plan));
            if d.occluded {
                // An occluder may hide a whole designed step (the rise of a jump over
                // behind a stack): the truth keeps it, no camera sees it. The mover is
                // seen again at rest, so the plan's last step is read.
                assert!(o.truth.last().is_some_and(|l| o.plan.contains(l)), "{why}");
            } else {
                assert_eq!(found, o.truth.len(), "{why}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_oracle_explains_every_demonstration_exactly() {
    let dir = tests::TempDir::new("oracle");
    for seed in [3, 41] {
        for kind in [SetKind::Repetitive, SetKind::Chained] {
            let s = set(&dir, kind, seed, Style::Scripted);
            let outcomes = explain_oracle(&s).unwrap();
            assert_eq!(outcomes.len(), s.index.demos.len());
            for o in &outcomes {
                assert!(!o.truth.is_empty(), "{}: a demonstration has steps", o.name);
                assert_eq!(describe(&o.plan), describe(&o.truth), "seed {seed}, {}", o.name);
                assert!(o.correct > o.still, "seed {seed}, {}: segmentation beats never moving", o.name);
            }
            if kind != SetKind::Chained {
                continue;
            }
            for b in ["c-shape", "off-on-off", "jump-over"] {
                let demos: Vec<_> = outcomes.iter().filter(|o| o.behaviour == b).collect();
                let truth: Vec<&[_]> = demos.iter().map(|o| o.truth.as_slice()).collect();
                let y = essence_of(&truth).unwrap();
                assert!(y.len() >= 2, "{b}: the true essence has steps");
                for k in 0..ORDERS {
                    let ord = order(demos.len(), k);
                    for n in 1..=demos.len() {
                        let plans: Vec<&[_]> = ord[..n].iter().map(|&i| demos[i].plan.as_slice()).collect();
                        let e = essence_of(&plans).unwrap();
                        for d in &demos {
                            let filtered = essence_of(&[d.plan.as_slice(), e.as_slice()]).unwrap();
                            assert_eq!(filtered, y, "seed {seed}, {b}, order {k}, n {n}: ed > 0");
                        }
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
