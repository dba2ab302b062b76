//! `trainer eval`: the paper's evaluation, run with the runtime's own code (its forward
//! pass, `Explainer` and `essence`) on hil-sim's demo sets:
//!
//! - plan-segmentation accuracy Acc(S, S^) (paper eq. 2) per repetitive group and per
//!   chained behaviour, over the demo's movers (O_tar: the objects that move) and
//!   frames: S^ at t is "a moving segment of (target, referent) spans t -> t + 1"; also
//!   over the moving and the still ground-truth frames apart;
//! - the task essence's distance to the ground truth for 1..N demonstrations (figure 5
//!   protocol, [`crate::evaluation::plan_metrics`]);
//! - per robot task, the fraction of unseen robot demonstrations explained exactly;
//! - the pose regressor's MAE per axis on the unseen robot demos (figure 6);
//! - per demonstration, a latent trace (CSV) and its figure (module `demo_trace`).
//!
//! The same loop runs on an oracle in place of the model (the labeller's labels
//! on the frames a camera can judge, the true motion): what the rules alone give.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use runtime_core::Isa;
use runtime_core::Model;
use runtime_core::StepKey;
use runtime_core::{Explainer, PairState, Rules, Segment, Step};
use shared::artifact::Artifact;
use shared::dataset::{DemoInfo, DemoSet, VISIBLE_ENOUGH};
use shared::dataset::{Frame, Record, Split};
use shared::{ConceptGroup, Relation};

use crate::error::EvalError;
use crate::evaluation::demo_trace::{self, TraceRow};
use crate::evaluation::plan_metrics;
use crate::evaluation::plot;
use crate::evaluation::runtime_model::fill_input_hwc;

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
const PLAN_CAPACITY: usize = plan_metrics::CAPACITY;

/// One demo's outcome.
#[derive(Clone, Debug, Default)]
pub struct DemoOutcome {
    /// Behaviour key.
    pub behaviour: String,
    /// Demo name.
    pub name: String,
    /// (mover, frame) decisions that matched S, and all of them.
    pub correct: usize,
    /// (mover, frame) decisions.
    pub total: usize,
    /// (mover, frame) pairs where the mover is still: what "never moving" scores.
    pub still: usize,
    /// Still frames decided still.
    pub still_correct: usize,
    /// Moving frames decided moving.
    pub moving_correct: usize,
    /// Algorithm 1's (mover, frame) decisions that matched S (of `total`).
    pub alg1_correct: usize,
    /// Wrong decisions on a move's edge: a frame where S changes from or to the next
    /// or the previous frame (a move's first or last frame, or the still frame beside it).
    pub edge_errors: usize,
    /// The plan the runtime explained (committed steps).
    pub plan: Vec<StepKey>,
    /// The same steps with their frames and previous labels.
    pub steps: Vec<Step>,
    /// The ground-truth plan.
    pub truth: Vec<StepKey>,
    /// The trace of every explained pair.
    pub rows: Vec<TraceRow>,
    /// Ground-truth steps on frames no moving segment of their pair reaches.
    pub truth_on_still: usize,
    /// Explained steps back to the label a pair's group held before its previous step,
    /// within `dwell + close_after + reach` frames of it (flicker).
    pub reentries: usize,
    /// Explained steps dated to a frame where the target is mostly hidden.
    pub on_hidden: usize,
}

/// Ground-truth plan of a demo as runtime step keys.
pub fn truth_plan(demo: &DemoInfo) -> Vec<StepKey> {
    demo.plan.iter().map(|s| StepKey { target: s.target, referent: s.referent, to: s.to }).collect()
}

/// One pair's perception on one frame: `c`, the movement test's log-likelihood ratio
/// against `prev` (0 without one) and K's symbol per group.
type Perceived<const G: usize> = ([f32; G], f32, [Option<Relation>; G]);

/// Where a pair's latent, movement test and symbols come from.
trait Perceiver<const G: usize> {
    /// The groups of `c`.
    fn groups(&self) -> [ConceptGroup; G];
    /// Readies frame `t` of `demo`; false when the referent cannot be seen.
    fn frame(&mut self, raw: &Record<'_>, demo: &DemoInfo, t: usize) -> bool;
    /// The pair's perception on the readied frame; `None` when the target is hidden.
    fn pair(
        &mut self,
        raw: &Record<'_>,
        frame: &Frame,
        target: u8,
        prev: Option<&[f32; G]>,
        rules: &Rules,
    ) -> Option<Perceived<G>>;
    /// Algorithm 1's decision between the pair's previous latent and this one (`llr`:
    /// what [`Perceiver::pair`] gave): the paper's test with its own covariances.
    fn alg1(&self, prev: &[f32; G], c: &[f32; G], _llr: f32) -> bool {
        alg1_moving(prev, c)
    }
}

/// The paper's movement covariances (Algorithm 1, appendix: diagonal, 1 and 0.1).
const ALG1_S_MOV: f32 = 1.0;
/// See [`ALG1_S_MOV`].
const ALG1_S_STAT: f32 = 0.1;

/// Algorithm 1's test: N(c1 | c0, S_mov) > N(c1 | c0, S_stat) over every dimension of c.
pub fn alg1_moving<const G: usize>(c0: &[f32; G], c1: &[f32; G]) -> bool {
    let log_n = |d2: f32, s: f32| -0.5 * (d2 / s + s.ln());
    let llr: f32 = (0..G)
        .map(|g| {
            let d2 = (c1[g] - c0[g]) * (c1[g] - c0[g]);
            log_n(d2, ALG1_S_MOV) - log_n(d2, ALG1_S_STAT)
        })
        .sum();
    llr > 0.0
}

/// The runtime's model: encoder, operators, the movement test and K.
struct ModelPerceiver<'m, const S: usize, const G: usize> {
    model: &'m mut Model<S, G>,
    buf: Vec<f32>,
    zr: [f32; shared::spec::Z_DIM],
}

impl<const S: usize, const G: usize> Perceiver<G> for ModelPerceiver<'_, S, G> {
    fn groups(&self) -> [ConceptGroup; G] {
        *self.model.groups()
    }
    fn frame(&mut self, raw: &Record<'_>, demo: &DemoInfo, _t: usize) -> bool {
        if fill_input_hwc(raw, demo.referent, &mut self.buf) == 0 {
            return false;
        }
        self.zr = self.model.encode(&self.buf);
        true
    }
    fn pair(
        &mut self,
        raw: &Record<'_>,
        _frame: &Frame,
        target: u8,
        prev: Option<&[f32; G]>,
        rules: &Rules,
    ) -> Option<Perceived<G>> {
        if fill_input_hwc(raw, target, &mut self.buf) == 0 {
            return None;
        }
        let zt = self.model.encode(&self.buf);
        // Smoothed as the runtime's explainer smooths it: `prev` is the pair's last
        // smoothed `c`, so Algorithm 1 and K read the runtime's own trace.
        let c = rules.smoothed(prev, self.model.relate(&zt, &self.zr));
        let llr = prev.map_or(0.0, |p| self.model.movement_llr(p, &c));
        Some((c, llr, std::array::from_fn(|g| self.model.symbol(g, c[g]))))
    }
}

/// Perfect perception: the labels the ground truth was read from (recorded in
/// the set's index) where the target is visible enough, and the true motion.
struct OraclePerceiver<const G: usize> {
    groups: [ConceptGroup; G],
    /// The readied frame's labels, one entry per ordered pair.
    labels: DemoInfo,
    referent: u8,
    visible: Vec<f32>,
    previous_moving: u8,
    moving: u8,
}

impl<const G: usize> Perceiver<G> for OraclePerceiver<G> {
    fn groups(&self) -> [ConceptGroup; G] {
        self.groups
    }
    fn frame(&mut self, _raw: &Record<'_>, demo: &DemoInfo, t: usize) -> bool {
        self.visible = demo.visible.get(t).cloned().unwrap_or_default();
        self.labels.truth_labels = demo.truth_labels.get(t).map(|l| vec![l.clone()]).unwrap_or_default();
        self.referent = demo.referent;
        self.previous_moving = if t == 0 { 0 } else { self.moving };
        true
    }
    fn pair(
        &mut self,
        _raw: &Record<'_>,
        frame: &Frame,
        target: u8,
        _prev: Option<&[f32; G]>,
        _rules: &Rules,
    ) -> Option<Perceived<G>> {
        let k = frame.objects.iter().position(|o| o.id == target)?;
        self.moving = frame.moving;
        let fired = self.previous_moving >> k & 1 == 1;
        if self.visible.get(k).copied().unwrap_or(1.0) < VISIBLE_ENOUGH {
            // A camera cannot judge a mostly hidden target: no observation this frame.
            return None;
        }
        let decided = std::array::from_fn(|g| self.labels.truth_label(0, target, self.referent, self.groups[g]));
        let c = std::array::from_fn(|g| decided[g].map_or(0.0, |d: Relation| if d.index() == 0 { -1.0 } else { 1.0 }));
        Some((c, if fired { 1.0 } else { -1.0 }, decided))
    }
    fn alg1(&self, _prev: &[f32; G], _c: &[f32; G], llr: f32) -> bool {
        // The oracle's latents are symbols; its test is the true motion.
        llr > 0.0
    }
}

/// Every demo of `set` (of `split` only, if given) through a perceiver and the
/// runtime's explainer.
fn explain_with<const G: usize>(
    p: &mut dyn Perceiver<G>,
    set: &DemoSet,
    split: Option<Split>,
) -> Result<Vec<DemoOutcome>, EvalError> {
    let keep = |d: &&DemoInfo| split.is_none_or(|s| d.split == s);
    set.index.demos.iter().filter(keep).map(|demo| explain_demo(p, set, demo)).collect()
}

/// The objects of a demo other than its referent, and which of them ever move.
fn targets_of(set: &DemoSet, demo: &DemoInfo) -> (Vec<u8>, Vec<bool>) {
    let first = set.frames.frame(demo.start);
    let ids: Vec<u8> = first.objects.iter().map(|o| o.id).filter(|&id| id != demo.referent).collect();
    let mut moves = vec![false; ids.len()];
    for t in 0..demo.frames {
        let f = set.frames.frame(demo.start + t);
        for (k, id) in ids.iter().enumerate() {
            if let Some(pos) = f.objects.iter().position(|o| o.id == *id) {
                moves[k] |= f.moving >> pos & 1 == 1;
            }
        }
    }
    (ids, moves)
}

/// One demonstration's trace as it is explained: per target (against the demo's
/// referent) the closed segments, the true motion and Algorithm 1's S^ per frame, the
/// last pair state; the rows of the trace file.
struct DemoTrace<const G: usize> {
    explainer: Explainer<12, PLAN_CAPACITY, G>,
    targets: Vec<u8>,
    segments: Vec<Vec<Segment>>,
    truth_s: Vec<Vec<bool>>,
    alg1_s: Vec<Vec<bool>>,
    last: Vec<Option<PairState<G>>>,
    rows: Vec<TraceRow>,
}

fn explain_demo<const G: usize>(
    p: &mut dyn Perceiver<G>,
    set: &DemoSet,
    demo: &DemoInfo,
) -> Result<DemoOutcome, EvalError> {
    let rules = Rules::DEFAULT;
    let (targets, movers) = targets_of(set, demo);
    let n = targets.len();
    let mut tr = DemoTrace {
        explainer: Explainer::new(rules),
        segments: vec![Vec::new(); n],
        truth_s: vec![vec![false; demo.frames]; n],
        alg1_s: vec![vec![false; demo.frames]; n],
        last: vec![None; n],
        rows: Vec::new(),
        targets,
    };
    for t in 0..demo.frames {
        tr.observe(p, set, demo, t, &rules)?;
    }
    for (k, s) in tr.last.iter().enumerate() {
        if let Some(s) = s
            && s.moving
        {
            tr.segments[k].extend(s.segment);
        }
    }
    let DemoTrace { explainer, targets, segments, truth_s, alg1_s, mut rows, .. } = tr;
    let mut out =
        DemoOutcome { behaviour: demo.behaviour.word().into(), name: demo.name.clone(), ..Default::default() };
    let scored = scored_segments(&segments, demo.frames, u64::from(rules.reach));
    score_segments(&mut out, &scored, &truth_s, &movers);
    let mut alg1 = DemoOutcome::default();
    score_segments(&mut alg1, &alg1_s, &truth_s, &movers);
    out.alg1_correct = alg1.correct;
    for r in &mut rows {
        let k = targets.iter().position(|&id| id == r.target);
        r.segment = k.is_some_and(|k| scored[k][r.frame]);
    }
    out.steps = explainer.plan().to_vec();
    out.plan = out.steps.iter().map(StepKey::from).collect();
    out.truth = truth_plan(demo);
    let order: Vec<u8> = set.frames.frame(demo.start).objects.iter().map(|o| o.id).collect();
    mark_steps(&mut out, &mut rows, demo, &targets, &order, &segments, rules);
    out.rows = rows;
    Ok(out)
}

impl<const G: usize> DemoTrace<G> {
    /// Frame `t`: the true motion, then each target's pair perceived, tested and
    /// explained, and its trace row. Frame indices address the records, the truth and
    /// the trace alike.
    fn observe(
        &mut self,
        p: &mut dyn Perceiver<G>,
        set: &DemoSet,
        demo: &DemoInfo,
        t: usize,
        rules: &Rules,
    ) -> Result<(), EvalError> {
        let (groups, referent, rec) = (p.groups(), demo.referent, demo.start + t);
        let frame = set.frames.frame(rec);
        for (k, &id) in self.targets.iter().enumerate() {
            if let Some(pos) = frame.objects.iter().position(|o| o.id == id) {
                self.truth_s[k][t] = frame.moving >> pos & 1 == 1;
            }
        }
        let raw = set.frames.record(rec);
        if !p.frame(&raw, demo, t) {
            return Ok(());
        }
        let shape = |id: u8| frame.objects.iter().find(|o| o.id == id).map(|o| o.shape);
        for (k, &id) in self.targets.iter().enumerate() {
            let prev = self.explainer.pairs().iter().find(|s| s.target == id && s.referent == referent).map(|s| s.c);
            let Some((c, llr, decided)) = p.pair(&raw, &frame, id, prev.as_ref(), rules) else { continue };
            if let Some(prev) = &prev
                && t > 0
            {
                // The test on (c_{t-1}, c_t) decides S^ at t - 1.
                self.alg1_s[k][t - 1] = p.alg1(prev, &c, llr);
            }
            let applies = std::array::from_fn(|g| groups[g].applies_to(shape(id), shape(referent)));
            let fired = prev.is_some() && llr > 0.0;
            let state = self
                .explainer
                .observe(t as u64, (id, referent), applies, c, fired, decided)
                .map_err(|source| EvalError::Capacity { what: format!("demo {}", demo.name), source })?;
            if state.closed {
                self.segments[k].extend(state.segment);
            }
            self.last[k] = Some(state);
            let visible_px = frame.image.instance.iter().filter(|&&i| i == id).count();
            self.rows.push(TraceRow {
                frame: t,
                target: id,
                referent,
                c: c.to_vec(),
                llr,
                moving: state.moving,
                // Known once the demonstration's segments are finished (below).
                segment: false,
                truth_moving: self.truth_s[k][t],
                decided: state.decided.to_vec(),
                committed: state.symbols.to_vec(),
                visible_px,
                explained: Vec::new(),
                truth: Vec::new(),
            });
        }
        Ok(())
    }
}

/// S^ per target and frame t (`n` frames): a segment, reaching `reach` frames beyond
/// its first and last frame (a move's slow start and end), spans t + 1 (a frame index
/// addresses S at t and the segments' frames at t + 1).
fn scored_segments(segments: &[Vec<Segment>], n: usize, reach: u64) -> Vec<Vec<bool>> {
    let spans =
        |segs: &[Segment], u: u64| segs.iter().any(|s| s.first.saturating_sub(reach) <= u && u <= s.last + reach);
    segments.iter().map(|segs| (0..n).map(|t| spans(segs, t as u64 + 1)).collect()).collect()
}

// Targets and frames index `scored` and `truth` alike.
#[allow(clippy::needless_range_loop)]
/// Acc(S, S^) over the movers' frames, S^ from [`scored_segments`]; the last frame
/// (no move to a next one) is not scored.
fn score_segments(out: &mut DemoOutcome, scored: &[Vec<bool>], truth: &[Vec<bool>], movers: &[bool]) {
    for k in (0..truth.len()).filter(|&k| movers[k]) {
        for t in 0..truth[k].len().saturating_sub(1) {
            let predicted = scored[k][t];
            let right = predicted == truth[k][t];
            let edge =
                (t > 0 && truth[k][t - 1] != truth[k][t]) || truth[k].get(t + 1).is_some_and(|&n| n != truth[k][t]);
            out.edge_errors += usize::from(!right && edge);
            out.correct += usize::from(right);
            out.total += 1;
            if truth[k][t] {
                out.moving_correct += usize::from(right);
            } else {
                out.still += 1;
                out.still_correct += usize::from(right);
            }
        }
    }
}

/// Dates the steps into the trace rows and counts what the summary reports.
fn mark_steps(
    out: &mut DemoOutcome,
    rows: &mut [TraceRow],
    demo: &DemoInfo,
    targets: &[u8],
    order: &[u8],
    segments: &[Vec<Segment>],
    rules: Rules,
) {
    let reach = u64::from(rules.reach + rules.close_after);
    for s in &demo.plan {
        if let Some(r) = rows.iter_mut().find(|r| r.frame == s.frame && r.target == s.target) {
            r.truth.push(s.to.name().into());
        }
        let k = targets.iter().position(|&id| id == s.target);
        let near = k.is_some_and(|k| {
            segments[k]
                .iter()
                .any(|g| g.first.saturating_sub(reach) <= s.frame as u64 && s.frame as u64 <= g.last + reach)
        });
        out.truth_on_still += usize::from(!near);
    }
    for (i, s) in out.steps.iter().enumerate() {
        if let Some(r) = rows.iter_mut().find(|r| r.frame as u64 == s.frame && r.target == s.target) {
            r.explained.push(s.to.name().into());
        }
        let before = out.steps[..i]
            .iter()
            .rev()
            .find(|p| p.target == s.target && p.referent == s.referent && p.to.group() == s.to.group());
        // A flicker: back to the label held before the previous step, within one
        // segment's worth of frames of it (a C-shape's front -> behind -> front, a move
        // later, is a plan, not a re-entry).
        let window = u64::from(rules.dwell + rules.close_after + rules.reach);
        out.reentries += usize::from(before.is_some_and(|p| p.from == Some(s.to) && s.frame <= p.frame + window));
        let visible = order
            .iter()
            .position(|&id| id == s.target)
            .and_then(|k| demo.visible.get(s.frame as usize).and_then(|v| v.get(k)).copied())
            .unwrap_or(1.0);
        out.on_hidden += usize::from(visible < VISIBLE_ENOUGH);
    }
}

/// Explains every demo of `set` (of `split` only, if given) with the artifact's runtime
/// model.
pub fn explain(art: &Artifact<'_>, set: &DemoSet, split: Option<Split>) -> Result<Vec<DemoOutcome>, EvalError> {
    explain_on(art, set, split, Isa::detect())
}

/// [`explain`] with the runtime model on instruction set `isa`.
pub fn explain_on(
    art: &Artifact<'_>,
    set: &DemoSet,
    split: Option<Split>,
    isa: Isa,
) -> Result<Vec<DemoOutcome>, EvalError> {
    crate::evaluation::runtime_model::with_model!(
        art,
        isa,
        |m| {
            let mut model = m?;
            explain_with(&mut ModelPerceiver::new(&mut model), set, split)
        },
        Err(EvalError::NoRuntimeBuild { side: usize::from(art.shape.side), groups: usize::from(art.shape.groups) })
    )
}

impl<'m, const S: usize, const G: usize> ModelPerceiver<'m, S, G> {
    fn new(model: &'m mut Model<S, G>) -> Self {
        ModelPerceiver { model, buf: vec![0.0; Model::<S, G>::INPUT_LEN], zr: [0.0; shared::spec::Z_DIM] }
    }
}

/// Explains every demo of a BlocksWorld `set` with the oracle (the labeller's
/// labels where visible, the true motion) in place of the model.
pub fn explain_oracle(set: &DemoSet) -> Result<Vec<DemoOutcome>, EvalError> {
    if let Some(d) = set.index.demos.iter().find(|d| d.truth_labels.len() != d.frames) {
        return Err(EvalError::NoTruthLabels { path: set.frames.path.clone(), demo: d.name.clone() });
    }
    let mut p = OraclePerceiver::<6> {
        groups: shared::BLOCKSWORLD_GROUPS,
        labels: set.index.demos[0].clone(),
        referent: 0,
        visible: Vec::new(),
        previous_moving: 0,
        moving: 0,
    };
    explain_with(&mut p, set, None)
}

/// Segmentation accuracy per behaviour with a move's edges forgiven: a wrong frame
/// beside a change of S counts as right.
fn within_a_frame(outcomes: &[DemoOutcome]) -> Vec<(String, f32)> {
    rate(outcomes, |d| (d.correct + d.edge_errors, d.total))
}

/// Algorithm 1's segmentation accuracy per behaviour (Acc(S, S^), eq. 2, S^ from
/// [`alg1_moving`] per frame).
fn segmentation_alg1(outcomes: &[DemoOutcome]) -> Vec<(String, f32)> {
    rate(outcomes, |d| (d.alg1_correct, d.total))
}

/// Accuracy per behaviour, in first-seen order, over `pick(outcome) -> (right, total)`.
fn rate(outcomes: &[DemoOutcome], pick: impl Fn(&DemoOutcome) -> (usize, usize)) -> Vec<(String, f32)> {
    let mut acc: Vec<(String, usize, usize)> = Vec::new();
    for o in outcomes {
        let (right, total) = pick(o);
        match acc.iter_mut().find(|a| a.0 == o.behaviour) {
            Some(a) => {
                a.1 += right;
                a.2 += total;
            }
            None => acc.push((o.behaviour.clone(), right, total)),
        }
    }
    acc.into_iter().map(|(b, c, t)| (b, c as f32 / t.max(1) as f32)).collect()
}

/// Accuracy per behaviour, in first-seen order; with `baseline`, the accuracy of always
/// answering "not moving" instead.
pub fn accuracy(outcomes: &[DemoOutcome], baseline: bool) -> Vec<(String, f32)> {
    rate(outcomes, |o| (if baseline { o.still } else { o.correct }, o.total))
}

/// Step keys as text ("2|1 behind": target 2 relative to referent 1 became "behind").
pub fn describe(steps: &[StepKey]) -> Vec<String> {
    steps.iter().map(|k| format!("{}|{} {}", k.target, k.referent, k.to.name())).collect()
}

fn by_behaviour(outcomes: &[DemoOutcome]) -> BTreeMap<String, Vec<&DemoOutcome>> {
    let mut by: BTreeMap<String, Vec<&DemoOutcome>> = BTreeMap::new();
    for o in outcomes {
        by.entry(o.behaviour.clone()).or_default().push(o);
    }
    by
}

/// Per behaviour: the essence over all its demos, explained and ground truth, as text.
pub fn final_essences(outcomes: &[DemoOutcome]) -> Result<BTreeMap<String, [Vec<String>; 2]>, EvalError> {
    let mut out = BTreeMap::new();
    for (b, demos) in by_behaviour(outcomes) {
        let plans: Vec<&[StepKey]> = demos.iter().map(|d| d.plan.as_slice()).collect();
        let truths: Vec<&[StepKey]> = demos.iter().map(|d| d.truth.as_slice()).collect();
        out.insert(b, [describe(&plan_metrics::essence_of(&plans)?), describe(&plan_metrics::essence_of(&truths)?)]);
    }
    Ok(out)
}

/// For n demos: the distances by the figure 5 protocol, then the explained and the
/// ground-truth essence's length in the recorded order.
pub type EssencePoint = (plan_metrics::CurvePoint, usize, usize);

/// Per behaviour: an [`EssencePoint`] for n = 1..=N demos.
pub fn essence_curves(outcomes: &[DemoOutcome]) -> Result<BTreeMap<String, Vec<EssencePoint>>, EvalError> {
    let mut curves = BTreeMap::new();
    for (b, demos) in by_behaviour(outcomes) {
        let plans: Vec<Vec<StepKey>> = demos.iter().map(|d| d.plan.clone()).collect();
        let truths: Vec<Vec<StepKey>> = demos.iter().map(|d| d.truth.clone()).collect();
        let dist =
            plan_metrics::curves(&plans, &truths).map_err(|source| EvalError::Capacity { what: b.clone(), source })?;
        let mut curve = Vec::new();
        for (n, point) in dist.into_iter().enumerate() {
            let p: Vec<&[StepKey]> = plans[..=n].iter().map(Vec::as_slice).collect();
            let t: Vec<&[StepKey]> = truths[..=n].iter().map(Vec::as_slice).collect();
            let (ours, theirs) = (plan_metrics::essence_of(&p)?, plan_metrics::essence_of(&t)?);
            curve.push((point, ours.len(), theirs.len()));
        }
        curves.insert(b, curve);
    }
    Ok(curves)
}

/// Per robot task: the fraction of demos whose explained plan equals the ground truth.
pub fn plans_exact(outcomes: &[DemoOutcome]) -> BTreeMap<String, f32> {
    by_behaviour(outcomes)
        .into_iter()
        .map(|(b, d)| (b, d.iter().filter(|o| o.plan == o.truth).count() as f32 / d.len().max(1) as f32))
        .collect()
}

/// What the traces' summary counts, over a set.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct TraceSummary {
    /// Ground-truth steps no moving segment of their pair reaches.
    pub truth_steps_on_still_frames: usize,
    /// Explained steps that return to the label held before the previous step.
    pub explained_reentries: usize,
    /// Explained steps dated to frames where the target is mostly hidden.
    pub explained_steps_on_hidden_frames: usize,
    /// Wrong segmentation decisions (mover, frame) in all.
    pub segmentation_errors: usize,
    /// Those on a move's edge (its first or last frame, or the still frame beside it).
    pub segmentation_errors_on_move_edges: usize,
    /// Ground-truth steps in all.
    pub truth_steps: usize,
    /// Explained steps in all.
    pub explained_steps: usize,
}

fn summary_of(outcomes: &[DemoOutcome]) -> TraceSummary {
    let mut s = TraceSummary::default();
    for o in outcomes {
        s.truth_steps_on_still_frames += o.truth_on_still;
        s.explained_reentries += o.reentries;
        s.explained_steps_on_hidden_frames += o.on_hidden;
        s.segmentation_errors += o.total - o.correct;
        s.segmentation_errors_on_move_edges += o.edge_errors;
        s.truth_steps += o.truth.len();
        s.explained_steps += o.plan.len();
    }
    s
}

/// What `eval` writes.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Metrics {
    /// The artifact's ablation.
    pub ablation: String,
    /// `{"repetitive": {group: acc}, "chained": {behaviour: acc}}`, over the movers.
    pub segmentation: BTreeMap<String, BTreeMap<String, f32>>,
    /// The same over the frames where the mover moves.
    pub segmentation_moving: BTreeMap<String, BTreeMap<String, f32>>,
    /// The same over the frames where the mover is still.
    pub segmentation_still: BTreeMap<String, BTreeMap<String, f32>>,
    /// The same with a move's edges forgiven: a wrong frame beside a change of S counts
    /// as right (how far the segments are from the moves beyond a frame's timing).
    pub segmentation_within_a_frame: BTreeMap<String, BTreeMap<String, f32>>,
    /// The same for the trivial answer "never moving" (what the accuracy must beat).
    pub segmentation_baseline: BTreeMap<String, BTreeMap<String, f32>>,
    /// Algorithm 1's S^ per frame: the paper's movement test alone (S_mov = I, S_stat =
    /// 0.1 I) between a pair's consecutive latents, in the shape of `segmentation`; the
    /// figure the comparison with the paper's Table 2 uses.
    pub segmentation_alg1: BTreeMap<String, BTreeMap<String, f32>>,
    /// Per chained behaviour, for 1..N demos: paper eq. 3 (positions i <= |Y|, over
    /// |Y|), figure 5 protocol.
    pub essence: BTreeMap<String, Vec<f32>>,
    /// The same with the normalised Levenshtein distance.
    pub essence_levenshtein: BTreeMap<String, Vec<f32>>,
    /// Per chained behaviour, for 1..N demos: the fraction of demos whose plan (filtered
    /// by the essence of the first n) equals Y.
    pub plan_exact: BTreeMap<String, Vec<f32>>,
    /// Per repetitive behaviour, for 1..N demos: `plan_exact` of the per-mover plans
    /// (natural sets: each mover's designed step; scripted: every change of label read).
    pub repetitive_plan_exact: BTreeMap<String, Vec<f32>>,
    /// Per repetitive behaviour, for 1..N demos: eq. 3 of the per-mover plans.
    pub repetitive_essence: BTreeMap<String, Vec<f32>>,
    /// Per chained behaviour: (explained, ground-truth) essence length for 1..N demos.
    pub plan_length: BTreeMap<String, Vec<(usize, usize)>>,
    /// Per chained behaviour: [explained, ground-truth] essence over all its demos.
    pub essence_steps: BTreeMap<String, [Vec<String>; 2]>,
    /// Per robot task: the fraction of unseen robot demos explained exactly (empty
    /// without a robot artifact).
    pub robot_plans: BTreeMap<String, f32>,
    /// Per robot task: MAE of x, y, z, roll, pitch, yaw (empty without a robot artifact).
    pub pose_mae: BTreeMap<String, [f32; 6]>,
    /// What the traces show, per set.
    pub traces: BTreeMap<String, TraceSummary>,
    /// K's accuracy on labelled held-out pairs, per group (the artifact's `quality`).
    pub k_accuracy: BTreeMap<String, f32>,
    /// K's unknown rate on the same pairs, per group.
    pub k_unknown: BTreeMap<String, f32>,
}

fn by_set(
    sets: &[(&str, &[DemoOutcome])],
    f: impl Fn(&[DemoOutcome]) -> Vec<(String, f32)>,
) -> BTreeMap<String, BTreeMap<String, f32>> {
    sets.iter().map(|(name, o)| (name.to_string(), f(o).into_iter().collect())).collect()
}

/// Segmentation, essence and trace figures of a model's (or the oracle's) outcomes on
/// the repetitive and chained sets.
fn explanation_metrics(
    ablation: &str,
    repetitive: &[DemoOutcome],
    chained: &[DemoOutcome],
) -> Result<Metrics, EvalError> {
    let sets: [(&str, &[DemoOutcome]); 2] = [("repetitive", repetitive), ("chained", chained)];
    let curves = essence_curves(chained)?;
    let repetitive_curves = essence_curves(repetitive)?;
    // One figure of every point of every behaviour's curve.
    let of = |c: &BTreeMap<String, Vec<EssencePoint>>, f: fn(&EssencePoint) -> f32| {
        c.iter().map(|(b, c)| (b.clone(), c.iter().map(f).collect())).collect()
    };
    Ok(Metrics {
        ablation: ablation.into(),
        segmentation: by_set(&sets, |o| accuracy(o, false)),
        segmentation_moving: by_set(&sets, |o| rate(o, |d| (d.moving_correct, d.total - d.still))),
        segmentation_still: by_set(&sets, |o| rate(o, |d| (d.still_correct, d.still))),
        segmentation_within_a_frame: by_set(&sets, within_a_frame),
        segmentation_baseline: by_set(&sets, |o| accuracy(o, true)),
        segmentation_alg1: by_set(&sets, segmentation_alg1),
        essence: of(&curves, |x| x.0.eq3),
        essence_levenshtein: of(&curves, |x| x.0.levenshtein),
        plan_exact: of(&curves, |x| x.0.exact),
        repetitive_plan_exact: of(&repetitive_curves, |x| x.0.exact),
        repetitive_essence: of(&repetitive_curves, |x| x.0.eq3),
        plan_length: curves.iter().map(|(b, c)| (b.clone(), c.iter().map(|x| (x.1, x.2)).collect())).collect(),
        essence_steps: final_essences(chained)?,
        robot_plans: BTreeMap::new(),
        pose_mae: BTreeMap::new(),
        traces: sets.iter().map(|(n, o)| (n.to_string(), summary_of(o))).collect(),
        k_accuracy: BTreeMap::new(),
        k_unknown: BTreeMap::new(),
    })
}

/// Writes every demo's trace CSV and figure (its moving target against the referent)
/// under `out/traces/<set>/`.
fn write_traces(out: &Path, set: &str, groups: &[ConceptGroup], outcomes: &[DemoOutcome]) -> Result<(), EvalError> {
    let dir = out.join("traces").join(set);
    std::fs::create_dir_all(&dir).map_err(EvalError::io(&dir))?;
    for o in outcomes {
        demo_trace::write_csv(&dir.join(format!("{}.csv", o.name)), groups, &o.rows)?;
        let main = o.truth.first().map(|k| k.target).or_else(|| o.rows.first().map(|r| r.target));
        let rows: Vec<TraceRow> = o.rows.iter().filter(|r| Some(r.target) == main).cloned().collect();
        let truth = describe(&o.truth).join(", ");
        let title = format!("{}: target {} | truth [{truth}]", o.name, main.unwrap_or(0));
        demo_trace::figure(&dir.join(format!("{}.png", o.name)), &title, groups, &rows)?;
    }
    Ok(())
}

/// What the rules alone give: the oracle's metrics on the BlocksWorld sets under `demos`.
pub fn oracle(demos: &Path) -> Result<Metrics, EvalError> {
    let open = |name: &str| DemoSet::open(&demos.join(name));
    let repetitive = explain_oracle(&open("repetitive")?)?;
    let chained = explain_oracle(&open("chained")?)?;
    explanation_metrics("oracle", &repetitive, &chained)
}

/// Runs the evaluation and writes `metrics.json`, `results.md`, the plots and the
/// traces to `out`.
pub fn run(artifact: &Path, robot: Option<&Path>, demos: &Path, out: &Path) -> Result<Metrics, EvalError> {
    std::fs::create_dir_all(out).map_err(EvalError::io(out))?;
    let bytes = std::fs::read(artifact).map_err(EvalError::io(artifact))?;
    let art = Artifact::decode(&bytes).map_err(|source| EvalError::Artifact { path: artifact.into(), source })?;
    let open = |name: &str| DemoSet::open(&demos.join(name));
    let repetitive = explain(&art, &open("repetitive")?, None)?;
    let chained = explain(&art, &open("chained")?, None)?;
    let groups: Vec<ConceptGroup> = art.vocabulary.groups.iter().copied().collect();
    write_traces(out, "repetitive", &groups, &repetitive)?;
    write_traces(out, "chained", &groups, &chained)?;
    let mut metrics = explanation_metrics(art.meta.ablation.name(), &repetitive, &chained)?;
    let q = &art.quality;
    for (g, group) in groups.iter().enumerate() {
        metrics.k_accuracy.extend(q.group_accuracy.get(g).map(|a| (group.word().to_string(), *a)));
        metrics.k_unknown.extend(q.group_unknown.get(g).map(|u| (group.word().to_string(), *u)));
    }
    if let Some(robot) = robot {
        let rb = std::fs::read(robot).map_err(EvalError::io(robot))?;
        let ra = Artifact::decode(&rb).map_err(|source| EvalError::Artifact { path: robot.into(), source })?;
        if ra.pose.is_none() {
            return Err(EvalError::NoPose(robot.into()));
        }
        let set = open("robot")?;
        let robot_outcomes = explain(&ra, &set, Some(Split::Test))?;
        let rgroups: Vec<ConceptGroup> = ra.vocabulary.groups.iter().copied().collect();
        write_traces(out, "robot", &rgroups, &robot_outcomes)?;
        metrics.robot_plans = plans_exact(&robot_outcomes);
        metrics.traces.insert("robot".into(), summary_of(&robot_outcomes));
        let mut model = crate::evaluation::runtime_model::load_runtime_model(&ra, None)?;
        let examples: Vec<_> = crate::training::pose::examples(model.as_mut(), &set, Split::Test)
            .into_iter()
            .filter(|e| e.before)
            .collect();
        metrics.pose_mae = crate::training::pose::mae(model.as_ref(), &examples);
    }
    let json = serde_json::to_string_pretty(&metrics).expect("json");
    let mp = out.join("metrics.json");
    std::fs::write(&mp, json).map_err(EvalError::io(&mp))?;
    write_plots(&metrics, out)?;
    let md = out.join("results.md");
    std::fs::write(&md, markdown(&metrics, &art, artifact)).map_err(EvalError::io(&md))?;
    Ok(metrics)
}

fn write_plots(m: &Metrics, out: &Path) -> Result<(), EvalError> {
    let series = |f: &dyn Fn(&str) -> Vec<(f64, f64)>| -> Vec<plot::Series> {
        m.essence.keys().map(|b| plot::Series { name: b.clone(), points: f(b) }).collect()
    };
    let ed = series(&|b| m.essence[b].iter().enumerate().map(|(i, v)| ((i + 1) as f64, f64::from(*v))).collect());
    plot::line_chart(
        &out.join("essence_edit_distance.png"),
        "task essence: eq. 3 over |Y|, figure-5 protocol (10 orders)",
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

/// The pose MAE per task and axis, as a table.
fn pose_table(s: &mut String, m: &Metrics) {
    let _ = writeln!(s, "\n## Pose MAE on the unseen robot demos (figure 6)\n");
    let _ = writeln!(s, "| task | x (m) | y (m) | z (m) | roll | pitch | yaw (rad) |\n|---|---|---|---|---|---|---|");
    for (t, v) in &m.pose_mae {
        let _ =
            writeln!(s, "| {t} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |", v[0], v[1], v[2], v[3], v[4], v[5]);
    }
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
    let _ = writeln!(s, "\n## Repetitive plans: `plan_exact` and eq. 3 after 1..N demonstrations\n");
    for (b, v) in &m.repetitive_plan_exact {
        let row = |v: &[f32]| v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(" ");
        let e = m.repetitive_essence.get(b).map_or(String::new(), |e| row(e));
        let _ = writeln!(s, "- {b}: plan_exact {} ; ed {e}", row(v));
    }
    if !m.pose_mae.is_empty() {
        pose_table(&mut s, m);
    }
    let _ = writeln!(
        s,
        "\nPlots: essence_edit_distance.png, plan_length.png{}.",
        if m.pose_mae.is_empty() { "" } else { ", pose_mae.png" }
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(s: &str) -> Vec<bool> {
        s.bytes().map(|b| b == b'1').collect()
    }

    #[test]
    fn errors_beside_a_change_of_s_are_edge_errors_and_others_are_not() {
        // The move is frames 3-6; the first segment starts a frame late and ends a frame
        // late (two edge errors), the second fires in a still stretch (two that are not).
        let truth = vec![frames("000111100000000")];
        let scored = vec![frames("000011110001100")];
        let mut out = DemoOutcome::default();
        score_segments(&mut out, &scored, &truth, &[true]);
        // The last frame is not scored.
        assert_eq!(out.total, 14);
        assert_eq!(out.total - out.correct, 4);
        assert_eq!(out.edge_errors, 2);
        let plain = accuracy(std::slice::from_ref(&out), false);
        assert!((plain[0].1 - 10.0 / 14.0).abs() < 1e-6);
        let m = within_a_frame(&[out]);
        assert!((m[0].1 - 12.0 / 14.0).abs() < 1e-6);
    }

    #[test]
    fn algorithm_1_is_the_papers_test_with_its_covariances() {
        // ln N(d | 0, 1) > ln N(d | 0, 0.1) per dimension summed: moving once
        // 4.5 sum(d^2) > 3 ln 10 for six dimensions (sum(d^2) > 1.535).
        let z = [0.0f32; 6];
        assert!(!alg1_moving(&z, &[0.1; 6]));
        assert!(alg1_moving(&z, &[1.0; 6]));
        assert!(!alg1_moving(&z, &[1.2, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert!(alg1_moving(&z, &[1.3, 0.0, 0.0, 0.0, 0.0, 0.0]));
        assert!(alg1_moving(&[0.5; 6], &[-0.5; 6]), "only the change counts");
    }

    #[test]
    fn a_target_that_does_not_move_is_not_scored() {
        let truth = vec![frames("0000"), frames("0110")];
        let scored = vec![frames("1111"), frames("0110")];
        let mut out = DemoOutcome::default();
        score_segments(&mut out, &scored, &truth, &[false, true]);
        assert_eq!((out.total, out.correct, out.edge_errors), (3, 3, 0));
    }
}
