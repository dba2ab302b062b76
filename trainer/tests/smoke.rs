//! The trainer end to end on tiny data (the smoke profile at 32 x 32): the loss falls,
//! the exported artifact decodes with `shared` and loads into the runtime, the same
//! seed and data give the same bytes, a run stopped and resumed gives the bytes of an
//! uninterrupted one, and the pose regressor trains on robot demos.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use shared::artifact::{Ablation, Artifact};
use trainer::Profile;
use trainer::Weights;
use trainer::{Outcome, TrainOptions, train, with_suffix};
use world::LabelConfig;

fn scratch(name: &str) -> testkit::TempDir {
    testkit::TempDir::new(&format!("trainer-{name}"))
}

/// A 60-scene BlocksWorld dataset at 32 x 32, made once per test binary.
fn blocksworld() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("bw32");
        world::write_blocksworld(&dir, 60, 4, 32, &LabelConfig::default(), world::SensorNoise::CAMERA, false).unwrap();
        dir.keep()
    })
}

fn options(data: &Path, out: PathBuf) -> TrainOptions {
    TrainOptions {
        data: data.to_path_buf(),
        profile: Profile::SMOKE,
        ablation: Ablation::Full,
        weights: Weights::paper(Ablation::Full),
        seed: 9,
        out,
        resume: false,
        progress: false,
        stop_after: None,
        epochs: None,
        device: trainer::DeviceChoice::Cpu,
        heads: trainer::HeadInput::Sample,
        head_kind: trainer::HeadKind::Linear,
    }
}

fn totals(csv: &Path) -> Vec<f64> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn smoke_training_lowers_the_loss_and_exports_a_loadable_artifact() {
    let dir = scratch("smoke");
    let out = dir.join("m.xnr");
    let opts = TrainOptions { epochs: Some(6), ..options(blocksworld(), out.clone()) };
    let Outcome::Finished(summary) = train(&opts).unwrap() else { panic!("not finished") };
    let t = totals(&with_suffix(&out, ".metrics.csv"));
    assert_eq!(t.len() as u64, summary.steps);
    let shares: f32 = summary.loss_shares.iter().map(|s| s.1).sum();
    assert!((shares - 1.0).abs() < 1e-3, "the weighted terms' shares add up: {:?}", summary.loss_shares);
    assert!(summary.loss_shares.iter().all(|s| s.1 > 0.0), "the full model has every term: {:?}", summary.loss_shares);
    let head: f64 = t[..5].iter().sum::<f64>() / 5.0;
    let tail: f64 = t[t.len() - 5..].iter().sum::<f64>() / 5.0;
    assert!(tail < 0.8 * head, "loss did not fall: first steps {head:.0}, last steps {tail:.0}");

    let bytes = std::fs::read(&out).unwrap();
    let art = Artifact::decode(&bytes).expect("the artifact decodes (decode rejects non-finite weights)");
    assert_eq!(art.shape.side, 32);
    assert_eq!(art.vocabulary.groups.as_slice(), &shared::BLOCKSWORLD_GROUPS);
    assert_eq!(art.meta.profile, "smoke");
    assert_eq!(art.quality.group_accuracy.len(), 6);
    assert!(art.encoder.fc.weight.first_non_finite().is_none());
    for k in &art.gaussians {
        assert!(k.labels.iter().all(|n| n.std > 0.0 && n.mean.is_finite()));
    }
    let model = trainer::load_runtime_model(&art, None).expect("the runtime loads it");
    assert_eq!(model.side(), 32);
    for suffix in [".loss.png", ".violins.png", ".summary.json", ".ckpt/model.bpk"] {
        assert!(with_suffix(&out, suffix).exists(), "{suffix} missing");
    }
    let text = trainer::artifact_report(&bytes).unwrap();
    assert!(text.contains("left-right") && text.contains("profile smoke"), "{text}");

    // K refitted on the trained model: weighted components, accuracy and unknown rate
    // per group, the weights and everything else unchanged.
    let refit = dir.join("refit.xnr");
    let q = trainer::refit(&out, blocksworld(), 1, &refit).unwrap();
    assert_eq!((q.group_accuracy.len(), q.group_unknown.len()), (6, 6));
    let rb = std::fs::read(&refit).unwrap();
    let ra = Artifact::decode(&rb).unwrap();
    assert_eq!(ra.encoder, art.encoder);
    for k in &ra.gaussians {
        assert!(k.labels.iter().chain(&k.unknown).all(|n| n.std > 0.0 && n.weight > 0.0));
    }
    // The loss weights are in the metadata (format 4) and inspect prints them.
    let w = art.meta.loss_weights.expect("loss weights recorded");
    assert_eq!((w.alpha, w.gamma_obj), (1.0, 50_000.0));
    assert!(text.contains("loss weights: alpha 1 (R), beta 10 (KL), gamma_obj 50000, gamma_rel 50000"), "{text}");
    // A format-4 file is not read as format 2 or 3; a damaged one is refused by its checksum.
    assert!(matches!(
        shared::artifact::upgrade_v2(&rb),
        Err(shared::artifact::ArtifactError::UnsupportedVersion { found: 4, supported: 2 })
    ));
    assert!(matches!(
        shared::artifact::upgrade_v3(&rb),
        Err(shared::artifact::ArtifactError::UnsupportedVersion { found: 4, supported: 3 })
    ));
    let mut bad = rb.clone();
    bad[8] = 2;
    assert!(matches!(
        shared::artifact::upgrade_v2(&bad),
        Err(shared::artifact::ArtifactError::ChecksumMismatch { .. })
    ));
}

#[test]
fn same_seed_same_bytes_and_a_resumed_run_equals_an_uninterrupted_one() {
    let dir = scratch("determinism");
    let (a, b, c) = (dir.join("a.xnr"), dir.join("b.xnr"), dir.join("c.xnr"));
    assert!(matches!(train(&options(blocksworld(), a.clone())).unwrap(), Outcome::Finished(_)));
    assert!(matches!(train(&options(blocksworld(), b.clone())).unwrap(), Outcome::Finished(_)));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "same seed, different weights");

    let stop = TrainOptions { stop_after: Some(7), ..options(blocksworld(), c.clone()) };
    match train(&stop).unwrap() {
        Outcome::Interrupted { step, .. } => assert_eq!(step, 7),
        Outcome::Finished(_) => panic!("did not stop"),
    }
    assert!(!c.exists(), "an interrupted run exported an artifact");
    let resume = TrainOptions { resume: true, ..options(blocksworld(), c.clone()) };
    assert!(matches!(train(&resume).unwrap(), Outcome::Finished(_)));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap(), "resumed run differs");
    assert_eq!(totals(&with_suffix(&a, ".metrics.csv")), totals(&with_suffix(&c, ".metrics.csv")));

    let other = TrainOptions { seed: 10, ..options(blocksworld(), dir.join("d.xnr")) };
    assert!(matches!(train(&other).unwrap(), Outcome::Finished(_)));
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(dir.join("d.xnr")).unwrap(), "the seed is ignored");
}

#[test]
fn resume_refuses_changed_hyper_parameters_by_name() {
    let dir = scratch("resume-changed");
    let out = dir.join("m.xnr");
    let first = TrainOptions { stop_after: Some(3), ..options(blocksworld(), out.clone()) };
    assert!(matches!(train(&first).unwrap(), Outcome::Interrupted { .. }));
    let mut weights = Weights::paper(Ablation::Full);
    weights.alpha *= 2.0;
    let changed = TrainOptions {
        resume: true,
        weights,
        seed: 10,
        heads: trainer::HeadInput::Mean,
        head_kind: trainer::HeadKind::Quadratic,
        ..options(blocksworld(), out.clone())
    };
    let e = match train(&changed) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a resume with other values went on"),
    };
    assert!(e.contains("alpha: checkpoint 1, this run 2") && e.contains("seed: checkpoint 9, this run 10"), "{e}");
    assert!(
        e.contains("heads-read: checkpoint sample, this run mean")
            && e.contains("object-heads: checkpoint linear, this run quadratic"),
        "{e}"
    );
    assert!(!e.contains("beta"), "only what changed is named: {e}");
    // The same values resume.
    let same = TrainOptions { resume: true, epochs: Some(1), ..options(blocksworld(), out.clone()) };
    assert!(matches!(train(&same).unwrap(), Outcome::Finished(_)));
}

#[test]
fn quadratic_heads_export_two_inputs_that_the_runtime_loads() {
    let dir = scratch("quadratic");
    let out = dir.join("q.xnr");
    let opts = TrainOptions { head_kind: trainer::HeadKind::Quadratic, ..options(blocksworld(), out.clone()) };
    let Outcome::Finished(summary) = train(&opts).unwrap() else { panic!("did not finish") };
    assert_eq!(summary.object_heads, "quadratic");
    let bytes = std::fs::read(&out).unwrap();
    let art = shared::artifact::Artifact::decode(&bytes).unwrap();
    assert!(art.object_heads.iter().all(|h| h.inputs == 2), "a head exported with one input");
    trainer::load_runtime_model(&art, None).unwrap();
    // The confusion counts are the held-out accuracy's: its diagonal over its total.
    for ((name, acc), (_, m)) in summary.object_accuracy.iter().zip(&summary.object_confusion) {
        let total: u32 = m.iter().flatten().sum();
        let right: u32 = (0..m.len()).map(|i| m[i][i]).sum();
        if total > 0 {
            assert!((right as f32 / total as f32 - acc).abs() < 1e-6, "{name}: {right}/{total} against {acc}");
        }
    }
}

#[test]
fn a_dataset_at_another_side_is_refused_by_name() {
    let dir = scratch("side");
    let opts = TrainOptions { profile: Profile::CPU, ..options(blocksworld(), dir.join("m.xnr")) };
    let err = train(&opts).err().expect("side mismatch accepted").to_string();
    assert!(err.contains("32 x 32") && err.contains("64 x 64"), "{err}");
}

#[test]
fn the_split_is_by_scene_and_seeded() {
    let ds = trainer::Dataset::open(blocksworld()).unwrap();
    let (train_a, val_a) = ds.split(1);
    let (train_b, _) = ds.split(1);
    let (train_c, _) = ds.split(2);
    assert_eq!(train_a, train_b);
    assert_ne!(train_a, train_c);
    assert_eq!(train_a.len() + val_a.len(), ds.entries.len());
    assert_eq!(val_a.len(), 12, "20 % of 60 scenes");
    for v in &val_a {
        assert!(train_a.iter().all(|t| ds.entries[*t].scene != ds.entries[*v].scene));
    }
}

#[test]
fn robot_model_and_pose_regressor_train_on_robot_demos() {
    let dir = scratch("robot");
    let demos = dir.join("robot32");
    world::write_set(&demos, &world::SetOptions::new(shared::dataset::SetKind::Robot, 0, 32)).unwrap();
    let out = dir.join("robot.xnr");
    assert!(matches!(train(&options(&demos, out.clone())).unwrap(), Outcome::Finished(_)));
    let report = trainer::train_pose(&out, &demos, None, 1, 2, trainer::DeviceChoice::Cpu).unwrap();
    assert!(report.train_examples > 100 && report.test_examples > 50);
    assert_eq!(report.test_mae.len(), 3, "one MAE row per task: {:?}", report.test_mae.keys());
    let bytes = std::fs::read(&out).unwrap();
    let art = Artifact::decode(&bytes).unwrap();
    assert_eq!(art.vocabulary.groups.as_slice(), &shared::ROBOT_GROUPS);
    let pose = art.pose.as_ref().expect("pose regressor written");
    // concat(z_tar, z_ref, c): 8 + 8 + 3.
    assert_eq!(pose.layers[0].inputs, 19);
    // The regressor predicts within the workspace: its error is far below the spread
    // of goal poses (a few cm against tens of cm).
    for mae in report.test_mae.values() {
        assert!(mae[..3].iter().all(|e| e.is_finite() && *e < 0.2), "{mae:?}");
    }
}

/// Repetitive, chained and robot demo sets at 32 x 32, made once per test binary. The
/// repetitive set is the scripted one, whose movers stay in view: the always-moving
/// check below holds only where every moving frame is seen (a natural far-close mover
/// may end behind the referent, and a pair not seen is not segmented at all).
fn demo_sets() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("demos32");
        for (name, kind) in [
            ("repetitive", shared::dataset::SetKind::Repetitive),
            ("chained", shared::dataset::SetKind::Chained),
            ("robot", shared::dataset::SetKind::Robot),
        ] {
            let style = if name == "repetitive" { world::Style::Scripted } else { world::Style::Natural };
            let o = world::SetOptions { style, ..world::SetOptions::new(kind, 0, 32) };
            world::write_set(&dir.join(name), &o).unwrap();
        }
        dir.keep()
    })
}

#[test]
fn eval_writes_the_papers_metrics_and_they_respond_to_the_movement_test() {
    let dir = scratch("eval");
    let model = dir.join("m.xnr");
    assert!(matches!(train(&options(blocksworld(), model.clone())).unwrap(), Outcome::Finished(_)));
    let m = trainer::eval::run(&model, None, demo_sets(), &dir.join("eval")).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("eval/metrics.json")).unwrap()).unwrap();
    for g in ["left-right", "front-behind", "below-above", "far-close", "off-on", "out-in"] {
        let a = json["segmentation"]["repetitive"][g].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&a), "{g}: {a}");
    }
    for b in ["c-shape", "off-on-off", "jump-over"] {
        assert!(json["segmentation"]["chained"][b].is_number(), "{b}");
        assert_eq!(json["essence"][b].as_array().unwrap().len(), 8, "one edit distance per number of demos");
        assert_eq!(json["plan_exact"][b].as_array().unwrap().len(), 8, "one exact fraction per number of demos");
        assert!(json["segmentation_alg1"]["chained"][b].is_number(), "{b}");
        for n in 0..8 {
            let e = json["essence"][b][n].as_f64().unwrap();
            let x = json["plan_exact"][b][n].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&e) && (0.0..=1.0).contains(&x), "{b} after {}: {e} {x}", n + 1);
        }
    }
    for g in ["left-right", "front-behind", "below-above", "far-close", "off-on", "out-in"] {
        let a = json["segmentation_alg1"]["repetitive"][g].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&a), "alg1 {g}: {a}");
        let x = json["repetitive_plan_exact"][g].as_array().unwrap();
        assert_eq!(x.len(), 5, "{g}: one exact fraction per number of demos");
        assert!(x.iter().all(|v| (0.0..=1.0).contains(&v.as_f64().unwrap())), "{g}: {x:?}");
    }
    assert!(json["pose_mae"].is_object());
    for f in ["results.md", "essence_edit_distance.png", "plan_length.png"] {
        assert!(dir.join("eval").join(f).exists(), "{f}");
    }

    // Covariances that make every change "moving" (S_stat huge): the accuracy becomes
    // the moving fraction, i.e. 1 - the "never moving" baseline.
    let bytes = std::fs::read(&model).unwrap();
    let mut owned = shared::artifact::OwnedArtifact::from_view(&Artifact::decode(&bytes).unwrap());
    owned.movement.stationary = (0..6).map(|_| 1e6).collect();
    let always = dir.join("always.xnr");
    std::fs::write(&always, owned.view().encode_to_vec().unwrap()).unwrap();
    let a = trainer::eval::run(&always, None, demo_sets(), &dir.join("eval-always")).unwrap();
    for (g, acc) in &a.segmentation["repetitive"] {
        let base = m.segmentation_baseline["repetitive"][g];
        assert!((acc - (1.0 - base)).abs() < 0.05, "{g}: always-moving accuracy {acc}, baseline {base}");
        assert!(*acc < base, "{g}");
    }
}

#[test]
fn ctrl_c_leaves_a_checkpoint_that_resumes() {
    let dir = scratch("ctrlc");
    let out = dir.join("m.xnr");
    let args = |resume: bool| {
        let mut a = vec![
            "train".to_string(),
            "--data".into(),
            blocksworld().display().to_string(),
            "--profile".into(),
            "smoke".into(),
            "--epochs".into(),
            "400".into(),
            "--out".into(),
            out.display().to_string(),
        ];
        if resume {
            a[6] = "2".into();
            a.push("--resume".into());
        }
        a
    };
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_trainer"))
        .args(args(false))
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let state = trainer::checkpoint_dir(&out).join("state.json");
    let t0 = std::time::Instant::now();
    while !state.exists() {
        assert!(t0.elapsed().as_secs() < 120, "no checkpoint after the first epoch");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let status = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let code = child.wait().unwrap().code();
    assert_eq!(code, Some(130), "Ctrl-C should stop with 130 after writing the checkpoint");
    assert!(!out.exists(), "an interrupted run exported an artifact");
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&state).unwrap()).unwrap();
    let step = saved["global_step"].as_u64().unwrap();
    assert!(step > 0);
    // The checkpoint is of a 400-epoch run; resuming it under another epoch count is
    // allowed (the count is not part of the run's identity), and finishes from it.
    let resumed = std::process::Command::new(env!("CARGO_BIN_EXE_trainer"))
        .args(args(true))
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(resumed.success());
    assert!(Artifact::decode(&std::fs::read(&out).unwrap()).is_ok());
    let rows = totals(&with_suffix(&out, ".metrics.csv")).len() as u64;
    assert!(rows >= step, "the resumed run kept the interrupted run's {step} metrics rows ({rows})");
}
