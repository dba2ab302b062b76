//! `trainer eval`: the paper's evaluation, run with the runtime's own code (its forward
//! pass, `Explainer` and `essence`) on hil-sim's demo sets:
//!
//! - plan-segmentation accuracy Acc(S, S^) (paper eq. 2) per repetitive group and per
//!   chained behaviour: for every target (each object but the demo's referent) and
//!   frame, whether the movement test on c(target, referent) between this frame and
//!   the next agrees with the ground truth S. A target hidden in either frame cannot be
//!   tested and counts as "not moving" (ours; the runtime rejects empty masks);
//! - the task essence's edit distance (eq. 3) to the ground truth and its length,
//!   against the number of demonstrations (figure 5);
//! - the pose regressor's MAE per axis on the unseen robot demos (figure 6).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use hil_sim::demos::{DemoInfo, DemoSet};
use runtime::essence::{StepKey, edit_fraction, essence};
use runtime::explain::{Explainer, Step};
use runtime::kernels::Isa;
use runtime::model::Model;
use shared::artifact::Artifact;
use shared::{ConceptGroup, Relation};

use crate::plot;
use crate::runtime_model::fill_input_hwc;

/// The paper's plan-segmentation accuracy of the full model (Table 2).
pub const PAPER_REPETITIVE: [(&str, f32); 6] = [
    ("left-right", 0.80),
    ("front-behind", 0.88),
    ("below-above", 0.91),
    ("far-close", 0.86),
    ("off-on", 0.76),
    ("out-in", 0.56),
];
/// The paper's chained-behaviour accuracy (all models).
pub const PAPER_CHAINED: [(&str, f32); 3] = [("c-shape", 1.0), ("off-on-off", 0.74), ("jump-over", 1.0)];

/// Most plan steps one demo may produce before it is reported as a capacity error.
const PLAN_CAPACITY: usize = 128;

/// One demo's outcome.
#[derive(Clone, Debug)]
pub struct DemoOutcome {
    /// Behaviour key.
    pub behaviour: String,
    /// (target, frame) decisions that matched S.
    pub correct: usize,
    /// (target, frame) decisions.
    pub total: usize,
    /// (target, frame) pairs where the target is still: what "never moving" scores.
    pub still: usize,
    /// The plan the runtime explained.
    pub plan: Vec<StepKey>,
    /// The ground-truth plan.
    pub truth: Vec<StepKey>,
}

/// Ground-truth plan of a demo as runtime step keys.
pub fn truth_plan(demo: &DemoInfo) -> Vec<StepKey> {
    demo.plan
        .iter()
        .filter_map(|s| {
            let g = ConceptGroup::ALL.iter().copied().find(|g| g.word() == s.group)?;
            let to = Relation::ALL.into_iter().find(|r| r.name() == s.to && r.group() == g)?;
            Some(StepKey { target: s.target, referent: s.referent, to })
        })
        .collect()
}

/// Runs every demo of `set` through the runtime's model and explainer.
fn explain_set<const S: usize, const G: usize>(
    model: &mut Model<S, G>,
    set: &DemoSet,
) -> Result<Vec<DemoOutcome>, String> {
    let mut buf = vec![0.0f32; S * S * 5];
    let mut explainer: Explainer<12, PLAN_CAPACITY, G> = Explainer::default();
    let mut out = Vec::new();
    for demo in &set.index.demos {
        explainer.reset();
        let referent = demo.referent;
        let first = set.frames.frame(demo.start);
        let targets: Vec<u8> = first.objects.iter().map(|o| o.id).filter(|&id| id != referent).collect();
        // moving[k][t]: the runtime's movement test for target k between t - 1 and t.
        let mut tested: Vec<Vec<Option<bool>>> = vec![vec![None; demo.frames]; targets.len()];
        let mut truth: Vec<Vec<bool>> = vec![vec![false; demo.frames]; targets.len()];
        for t in 0..demo.frames {
            let rec = demo.start + t;
            let frame = set.frames.frame(rec);
            for (k, &id) in targets.iter().enumerate() {
                if let Some(pos) = frame.objects.iter().position(|o| o.id == id) {
                    truth[k][t] = frame.moving >> pos & 1 == 1;
                }
            }
            let raw = set.frames.record(rec);
            if fill_input_hwc(raw, S, referent, &mut buf) == 0 {
                continue;
            }
            let zr = model.encode(&buf);
            for (k, &id) in targets.iter().enumerate() {
                if fill_input_hwc(raw, S, id, &mut buf) == 0 {
                    continue;
                }
                let zt = model.encode(&buf);
                let c = model.relate(&zt, &zr);
                let state = explainer
                    .update(model, t as u64, id, referent, c)
                    .map_err(|e| format!("demo {}: {e}", demo.name))?;
                tested[k][t] = Some(state.moving);
            }
        }
        let (mut correct, mut total, mut still) = (0, 0, 0);
        for k in 0..targets.len() {
            // S at t is "moves between t and t + 1": the test seen at t + 1. A test
            // needs the target in both frames; otherwise the decision is "not moving".
            for t in 0..demo.frames.saturating_sub(1) {
                let predicted = match (tested[k][t], tested[k][t + 1]) {
                    (Some(_), Some(m)) => m,
                    _ => false,
                };
                correct += usize::from(predicted == truth[k][t]);
                still += usize::from(!truth[k][t]);
                total += 1;
            }
        }
        out.push(DemoOutcome {
            behaviour: demo.behaviour.clone(),
            correct,
            total,
            still,
            plan: explainer.plan().iter().map(StepKey::from).collect(),
            truth: truth_plan(demo),
        });
    }
    Ok(out)
}

/// Explains every demo of `set` with the artifact's runtime model.
pub fn explain(art: &Artifact<'_>, set: &DemoSet) -> Result<Vec<DemoOutcome>, String> {
    crate::runtime_model::with_model!(
        art,
        Isa::detect(),
        |m| explain_set(&mut m.map_err(|e| e.to_string())?, set),
        Err(format!("no runtime build for {0} x {0} images with {1} groups", art.shape.side, art.shape.groups))
    )
}

/// Accuracy per behaviour, in first-seen order; with `baseline`, the accuracy of always
/// answering "not moving" instead.
pub fn accuracy(outcomes: &[DemoOutcome], baseline: bool) -> Vec<(String, f32)> {
    let mut acc: Vec<(String, usize, usize)> = Vec::new();
    for o in outcomes {
        let right = if baseline { o.still } else { o.correct };
        match acc.iter_mut().find(|a| a.0 == o.behaviour) {
            Some(a) => {
                a.1 += right;
                a.2 += o.total;
            }
            None => acc.push((o.behaviour.clone(), right, o.total)),
        }
    }
    acc.into_iter().map(|(b, c, t)| (b, c as f32 / t.max(1) as f32)).collect()
}

/// Step keys as text ("2|1 behind": target 2 relative to referent 1 became "behind").
pub fn describe(steps: &[StepKey]) -> Vec<String> {
    steps.iter().map(|k| format!("{}|{} {}", k.target, k.referent, k.to.name())).collect()
}

/// Per behaviour: the essence over all its demos, explained and ground truth, as text.
pub fn final_essences(outcomes: &[DemoOutcome]) -> Result<BTreeMap<String, [Vec<String>; 2]>, String> {
    let mut by: BTreeMap<String, Vec<&DemoOutcome>> = BTreeMap::new();
    for o in outcomes {
        by.entry(o.behaviour.clone()).or_default().push(o);
    }
    let steps = |keys: &[StepKey]| -> Vec<Step> {
        keys.iter().map(|k| Step { frame: 0, target: k.target, referent: k.referent, from: None, to: k.to }).collect()
    };
    let mut out = BTreeMap::new();
    for (b, demos) in by {
        let mut pair: [Vec<String>; 2] = [Vec::new(), Vec::new()];
        for (i, pick) in [0usize, 1].into_iter().enumerate() {
            let plans: Vec<Vec<Step>> =
                demos.iter().map(|d| steps(if pick == 0 { &d.plan } else { &d.truth })).collect();
            let refs: Vec<&[Step]> = plans.iter().map(Vec::as_slice).collect();
            let mut e: heapless::Vec<StepKey, PLAN_CAPACITY> = heapless::Vec::new();
            essence(&refs, &mut e).map_err(|err| format!("{b}: {err}"))?;
            pair[i] = describe(&e);
        }
        out.insert(b, pair);
    }
    Ok(out)
}

/// For n demos: (edit distance of the explained essence to the ground-truth essence,
/// explained essence length, ground-truth essence length).
pub type EssencePoint = (f32, usize, usize);

/// Per behaviour: an [`EssencePoint`] for n = 1..=N demos.
pub fn essence_curves(outcomes: &[DemoOutcome]) -> Result<BTreeMap<String, Vec<EssencePoint>>, String> {
    let mut by: BTreeMap<String, Vec<&DemoOutcome>> = BTreeMap::new();
    for o in outcomes {
        by.entry(o.behaviour.clone()).or_default().push(o);
    }
    let mut curves = BTreeMap::new();
    for (b, demos) in by {
        let steps = |keys: &[StepKey]| -> Vec<Step> {
            keys.iter()
                .map(|k| Step { frame: 0, target: k.target, referent: k.referent, from: None, to: k.to })
                .collect()
        };
        let plans: Vec<Vec<Step>> = demos.iter().map(|d| steps(&d.plan)).collect();
        let truths: Vec<Vec<Step>> = demos.iter().map(|d| steps(&d.truth)).collect();
        let mut curve = Vec::new();
        for n in 1..=demos.len() {
            let mut ours: heapless::Vec<StepKey, PLAN_CAPACITY> = heapless::Vec::new();
            let mut theirs: heapless::Vec<StepKey, PLAN_CAPACITY> = heapless::Vec::new();
            let p: Vec<&[Step]> = plans[..n].iter().map(Vec::as_slice).collect();
            let t: Vec<&[Step]> = truths[..n].iter().map(Vec::as_slice).collect();
            essence(&p, &mut ours).map_err(|e| format!("{b}: {e}"))?;
            essence(&t, &mut theirs).map_err(|e| format!("{b}: {e}"))?;
            curve.push((edit_fraction(&ours, &theirs), ours.len(), theirs.len()));
        }
        curves.insert(b, curve);
    }
    Ok(curves)
}

/// What `eval` writes.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Metrics {
    /// The artifact's ablation.
    pub ablation: String,
    /// `{"repetitive": {group: acc}, "chained": {behaviour: acc}}`.
    pub segmentation: BTreeMap<String, BTreeMap<String, f32>>,
    /// The same for the trivial answer "never moving" (what the accuracy must beat).
    pub segmentation_baseline: BTreeMap<String, BTreeMap<String, f32>>,
    /// Per chained behaviour: edit distance for 1..N demos.
    pub essence: BTreeMap<String, Vec<f32>>,
    /// Per chained behaviour: (explained, ground-truth) essence length for 1..N demos.
    pub plan_length: BTreeMap<String, Vec<(usize, usize)>>,
    /// Per chained behaviour: [explained, ground-truth] essence over all its demos.
    pub essence_steps: BTreeMap<String, [Vec<String>; 2]>,
    /// Per robot task: MAE of x, y, z, roll, pitch, yaw (empty without a robot artifact).
    pub pose_mae: BTreeMap<String, [f32; 6]>,
}

/// Runs the evaluation and writes `metrics.json`, `results.md` and the plots to `out`.
pub fn run(artifact: &Path, robot: Option<&Path>, demos: &Path, out: &Path) -> Result<Metrics, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let bytes = std::fs::read(artifact).map_err(|e| format!("{}: {e}", artifact.display()))?;
    let art = Artifact::decode(&bytes).map_err(|e| format!("{}: {e}", artifact.display()))?;
    let open = |name: &str| -> Result<DemoSet, String> { DemoSet::open(&demos.join(name)) };
    let repetitive = explain(&art, &open("repetitive")?)?;
    let chained = explain(&art, &open("chained")?)?;
    let mut segmentation = BTreeMap::new();
    segmentation.insert("repetitive".to_string(), accuracy(&repetitive, false).into_iter().collect());
    segmentation.insert("chained".to_string(), accuracy(&chained, false).into_iter().collect());
    let mut segmentation_baseline = BTreeMap::new();
    segmentation_baseline.insert("repetitive".to_string(), accuracy(&repetitive, true).into_iter().collect());
    segmentation_baseline.insert("chained".to_string(), accuracy(&chained, true).into_iter().collect());
    let curves = essence_curves(&chained)?;
    let essence = curves.iter().map(|(b, c)| (b.clone(), c.iter().map(|x| x.0).collect())).collect();
    let plan_length = curves.iter().map(|(b, c)| (b.clone(), c.iter().map(|x| (x.1, x.2)).collect())).collect();
    let mut pose_mae = BTreeMap::new();
    if let Some(robot) = robot {
        let rb = std::fs::read(robot).map_err(|e| format!("{}: {e}", robot.display()))?;
        let ra = Artifact::decode(&rb).map_err(|e| format!("{}: {e}", robot.display()))?;
        if ra.pose.is_none() {
            return Err(format!("{}: no pose regressor (run `trainer train-pose`)", robot.display()));
        }
        let mut model = crate::runtime_model::load(&ra, None).map_err(|e| e.to_string())?;
        let set = open("robot")?;
        let test: Vec<_> =
            crate::pose::examples(model.as_mut(), &set, "test").into_iter().filter(|e| e.before).collect();
        pose_mae = crate::pose::mae(model.as_ref(), &test);
    }
    let metrics = Metrics {
        ablation: art.meta.ablation.name().into(),
        segmentation,
        segmentation_baseline,
        essence,
        plan_length,
        essence_steps: final_essences(&chained)?,
        pose_mae,
    };
    let json = serde_json::to_string_pretty(&metrics).expect("json");
    let mp = out.join("metrics.json");
    std::fs::write(&mp, json).map_err(|e| format!("{}: {e}", mp.display()))?;
    write_plots(&metrics, out)?;
    let md = out.join("results.md");
    std::fs::write(&md, markdown(&metrics, &art, artifact)).map_err(|e| format!("{}: {e}", md.display()))?;
    Ok(metrics)
}

fn write_plots(m: &Metrics, out: &Path) -> Result<(), String> {
    let series = |f: &dyn Fn(&str) -> Vec<(f64, f64)>| -> Vec<plot::Series> {
        m.essence.keys().map(|b| plot::Series { name: b.clone(), points: f(b) }).collect()
    };
    let ed = series(&|b| m.essence[b].iter().enumerate().map(|(i, v)| ((i + 1) as f64, f64::from(*v))).collect());
    plot::line_chart(
        &out.join("essence_edit_distance.png"),
        "task essence edit distance vs demonstrations",
        "demos",
        "ed",
        &ed,
        false,
    )?;
    let mut len = series(&|b| m.plan_length[b].iter().enumerate().map(|(i, v)| ((i + 1) as f64, v.0 as f64)).collect());
    for b in m.plan_length.keys() {
        len.push(plot::Series {
            name: format!("{b} truth"),
            points: m.plan_length[b].iter().enumerate().map(|(i, v)| ((i + 1) as f64, v.1 as f64)).collect(),
        });
    }
    plot::line_chart(&out.join("plan_length.png"), "essence length vs demonstrations", "demos", "steps", &len, false)?;
    if !m.pose_mae.is_empty() {
        let axes: Vec<plot::Series> = m
            .pose_mae
            .iter()
            .map(|(task, v)| plot::Series {
                name: task.clone(),
                points: v.iter().enumerate().map(|(a, e)| (a as f64, f64::from(*e))).collect(),
            })
            .collect();
        plot::line_chart(
            &out.join("pose_mae.png"),
            "pose MAE per axis (0-2: x y z m, 3-5: roll pitch yaw rad)",
            "axis",
            "MAE",
            &axes,
            false,
        )?;
    }
    Ok(())
}

fn markdown(m: &Metrics, art: &Artifact<'_>, path: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Evaluation of `{}`\n", path.display());
    let _ = writeln!(
        s,
        "Ablation **{}**, profile {}, {} epochs, seed {}, data {}, source {}.\n",
        art.meta.ablation.name(),
        art.meta.profile,
        art.meta.epochs,
        art.meta.seed,
        art.meta.dataset_id,
        art.meta.source_revision
    );
    let _ = writeln!(s, "## Plan segmentation accuracy Acc(S, S^) (paper Table 2)\n");
    let _ = writeln!(s, "| behaviour | ours | \"never moving\" | paper (full model) |\n|---|---|---|---|");
    for (key, paper) in [("repetitive", &PAPER_REPETITIVE[..]), ("chained", &PAPER_CHAINED[..])] {
        for (b, p) in paper {
            let f = |m: &BTreeMap<String, BTreeMap<String, f32>>| {
                m[key].get(*b).map_or("-".to_string(), |v| format!("{v:.2}"))
            };
            let _ = writeln!(s, "| {b} | {} | {} | {p:.2} |", f(&m.segmentation), f(&m.segmentation_baseline));
        }
    }
    let _ = writeln!(s, "\n## Task essence edit distance vs demonstrations (figure 5)\n");
    for (b, v) in &m.essence {
        let lens: Vec<String> = m.plan_length[b].iter().map(|(a, t)| format!("{a}/{t}")).collect();
        let _ = writeln!(
            s,
            "- {b}: ed {} ; essence length ours/truth {}",
            v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(" "),
            lens.join(" ")
        );
        if let Some([ours, truth]) = m.essence_steps.get(b) {
            let _ = writeln!(s, "  - essence explained: [{}]; ground truth: [{}]", ours.join(", "), truth.join(", "));
        }
    }
    if !m.pose_mae.is_empty() {
        let _ = writeln!(s, "\n## Pose MAE on the unseen robot demos (figure 6)\n");
        let _ =
            writeln!(s, "| task | x (m) | y (m) | z (m) | roll | pitch | yaw (rad) |\n|---|---|---|---|---|---|---|");
        for (t, v) in &m.pose_mae {
            let _ = writeln!(
                s,
                "| {t} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                v[0], v[1], v[2], v[3], v[4], v[5]
            );
        }
    }
    let _ = writeln!(
        s,
        "\nPlots: essence_edit_distance.png, plan_length.png{}.",
        if m.pose_mae.is_empty() { "" } else { ", pose_mae.png" }
    );
    s
}
