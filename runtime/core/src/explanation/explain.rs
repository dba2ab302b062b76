//! Online explanation, per (target, referent) pair and per frame:
//!
//! 0. **A smoothed latent.** A pair's `c` is smoothed over frames before anything reads
//!    it: `c_t = w c_raw + (1 - w) c_{t-1}` ([`Rules::smoothing`] is `w`, and the
//!    pair's last state holds `c_{t-1}`), since a camera's masks differ from frame to
//!    frame by a pixel here and there and an encoder reads each as a change of the
//!    object. A steady move changes the smoothed `c` by as much per frame as the raw
//!    one once it is under way; a still object's jitter shrinks to
//!    sqrt(w / (2 - w)) of its raw size (0.5 at w = 0.4), and a move's first and
//!    last frames lag by a frame or two.
//! 1. **Moving segments with hysteresis.** The movement test (a likelihood ratio on the
//!    change of `c`) opens a segment when it fires. A weaker test keeps it open and
//!    reaches it back: a frame whose `c` changed by at least [`Rules::creep`] (a slow
//!    start or end of a move, which the likelihood ratio with the paper's S_stat and
//!    S_mov misses) is part of a segment next to it, never the start of one. The
//!    segment closes after [`Rules::close_after`] frames with neither, so a frame where
//!    the test misses mid-move stays inside it.
//! 2. **Committed symbols.** K decides a symbol per group and frame; a label is
//!    *committed* once K has decided it on [`Rules::dwell`] consecutive frames (a delay
//!    of `dwell - 1` frames). Unknown is never committed: the committed label stays
//!    through an unknown stretch, so a known -> unknown -> known dip is no change.
//! 3. **Plan steps.** A step is a change of committed label in a group that applies to
//!    the pair, made while a segment is open or within [`Rules::reach`] frames of one
//!    (before it opens or after it closes). A change with no movement near it (noise at
//!    a boundary, the first sight of a pair) is absorbed without a step. A step's frame
//!    is the first frame K decided the new label.
//! 4. **One move, one set of effects.** The steps one segment of a pair makes are the
//!    effects of one move, and the order in which they commit says nothing the
//!    demonstrator meant: it is where K's boundaries sit on each group's trace (a move
//!    onto a block crosses "close" and "on" within a frame or two, in either order).
//!    So a segment's steps stand in the plan in group order (the model's group order),
//!    whenever they commit; the ground truth orders a move's steps the same way.
//!
//! Fixed memory: capacities are const generics, exceeding one is a typed error, never
//! an allocation.

use shared::Relation;

use crate::Model;

/// A bounded capacity was exceeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CapacityError {
    /// More pairs than the explainer holds.
    Pairs(usize),
    /// More plan steps than the explainer holds.
    PlanSteps(usize),
    /// More capsules than the self-filter's body holds.
    Body(usize),
}

impl std::fmt::Display for CapacityError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CapacityError::Pairs(n) => write!(f, "more than {n} (target, referent) pairs"),
            CapacityError::PlanSteps(n) => write!(f, "plan longer than {n} steps"),
            CapacityError::Body(n) => write!(f, "a robot body of more than {n} capsules"),
        }
    }
}

impl std::error::Error for CapacityError {}

/// The explanation rule's parameters, in frames of the camera stream.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rules {
    /// Consecutive frames a label must be decided to be committed (>= 1).
    pub dwell: u8,
    /// Frames without a fire that close a moving segment (>= `dwell`, so a change
    /// decided on a move's last frame commits before its segment closes).
    pub close_after: u8,
    /// Frames before a segment opens and after it closes in which a committed change
    /// still belongs to it (and for segmentation, frames it reaches beyond its first
    /// and last movement).
    pub reach: u8,
    /// The change of `c` between two frames (Euclidean, over the groups) that extends
    /// a segment next to it: a move's slow start before the test fires, its slow end
    /// after. It never opens a segment, so it can sit close to the still frames' noise.
    pub creep: f32,
    /// The weight of a frame's own `c` in the smoothed one (1: no smoothing).
    pub smoothing: f32,
}

impl Rules {
    /// The defaults, chosen for 10 frames/s demonstrations (moves of about a second):
    /// a label commits after 3 frames (0.2 s delay), a segment closes after 3 still
    /// frames and reaches 1 frame either side (chosen on the seed-0 demo sets); a
    /// frame's own `c` weighs 0.4 in the smoothed one and a smoothed change of 1.5
    /// extends a segment (chosen on the seed-7 sets at camera noise 1, where masks
    /// differ by a pixel here and there between frames: a still frame's smoothed `c`
    /// changes by 0.38 at the median and 1.13 at the 90th percentile, against 1.04
    /// and 3.3 unsmoothed; `results/natural/smoothed/` has the figures on seeds
    /// nobody looked at).
    pub const DEFAULT: Rules = Rules { dwell: 3, close_after: 3, reach: 1, creep: 1.5, smoothing: 0.4 };

    /// A pair's smoothed `c` from its previous smoothed one (`None` on its first frame).
    pub fn smoothed<const G: usize>(&self, previous: Option<&[f32; G]>, c: [f32; G]) -> [f32; G] {
        let w = self.smoothing;
        previous.map_or(c, |p| core::array::from_fn(|g| w * c[g] + (1.0 - w) * p[g]))
    }
}

impl Default for Rules {
    fn default() -> Self {
        Rules::DEFAULT
    }
}

/// One plan step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    /// Frame (sequence) K first decided the new label.
    pub frame: u64,
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// The previously committed label (`None`: none was yet).
    pub from: Option<Relation>,
    /// The new committed label.
    pub to: Relation,
}

/// A moving segment: the first and the last frame the movement test fired in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// First fire.
    pub first: u64,
    /// Last fire so far.
    pub last: u64,
}

/// The state of one pair after a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairState<const G: usize> {
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// The relational latent.
    pub c: [f32; G],
    /// Whether a moving segment is open.
    pub moving: bool,
    /// The open segment, or the one that closed on this frame.
    pub segment: Option<Segment>,
    /// Whether a segment closed on this frame.
    pub closed: bool,
    /// K's symbol per group on this frame (`None` where unknown or not applicable).
    pub decided: [Option<Relation>; G],
    /// The committed symbol per group (`None` where none yet or not applicable).
    pub symbols: [Option<Relation>; G],
}

/// Per-group symbol state of a pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
struct Symbol {
    /// The label K decided on the last frames, and since which frame.
    candidate: Option<(Relation, u64)>,
    /// Frames in a row K decided `candidate`.
    run: u8,
    /// The committed label and the frame K first decided it.
    committed: Option<(Relation, u64)>,
    /// The label the plan knows (the `from` of the next step).
    anchor: Option<Relation>,
    /// Frame `committed` left `anchor` while no segment was near.
    pending: Option<u64>,
}

/// Where a pair's movement is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Motion {
    /// Still, with the last segment, if any.
    Still(Option<Segment>),
    /// In a segment, with this many frames since its last fire.
    Moving(Segment, u8),
}

/// What the rule keeps of a pair beside its [`PairState`] (same index in `pairs`).
#[derive(Clone, Copy, Debug)]
struct Track<const G: usize> {
    primed: bool,
    motion: Motion,
    /// Frames in a row, up to the last, whose `c` crept (while still).
    creeping: u8,
    groups: [Symbol; G],
}

/// Tracks up to `P` pairs and a plan of up to `S` steps.
pub struct Explainer<const P: usize, const S: usize, const G: usize> {
    rules: Rules,
    tracks: heapless::Vec<Track<G>, P>,
    pairs: heapless::Vec<PairState<G>, P>,
    plan: heapless::Vec<Step, S>,
    /// Per plan step (same index): the first frame of its segment and its group, which
    /// with the step's pair place a later step of the same move among it.
    moves: heapless::Vec<MoveKey, S>,
}

/// Which move of its pair a plan step belongs to (its segment's first frame), and its
/// group.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct MoveKey {
    segment: u64,
    group: usize,
}

impl<const P: usize, const S: usize, const G: usize> Default for Explainer<P, S, G> {
    fn default() -> Self {
        Explainer::new(Rules::DEFAULT)
    }
}

impl<const P: usize, const S: usize, const G: usize> Explainer<P, S, G> {
    /// An explainer with these rules (`dwell` and `close_after` are raised to their
    /// minimums: 1, and `dwell`).
    pub fn new(rules: Rules) -> Self {
        let dwell = rules.dwell.max(1);
        let rules = Rules { dwell, close_after: rules.close_after.max(dwell), ..rules };
        Explainer {
            rules,
            tracks: heapless::Vec::new(),
            pairs: heapless::Vec::new(),
            plan: heapless::Vec::new(),
            moves: heapless::Vec::new(),
        }
    }

    /// Forgets every pair and the plan (a new demonstration).
    pub fn reset(&mut self) {
        self.tracks.clear();
        self.pairs.clear();
        self.plan.clear();
        self.moves.clear();
    }

    /// The plan so far: committed steps only, a segment's steps in group order (a step
    /// that commits after another of its segment in a later group stands before it).
    pub fn plan(&self) -> &[Step] {
        &self.plan
    }

    /// The pairs' latest states.
    pub fn pairs(&self) -> &[PairState<G>] {
        &self.pairs
    }

    /// Feeds one pair's `c` for frame `frame` (as the operator gave it: it is smoothed
    /// here, [`Rules::smoothing`]), with the groups that apply to the pair; the movement
    /// test and K come from `model` and read the smoothed `c`. Returns the pair's new
    /// state.
    pub fn update<const SIDE: usize>(
        &mut self,
        model: &Model<SIDE, G>,
        frame: u64,
        (target, referent): (u8, u8),
        applies: [bool; G],
        c: [f32; G],
    ) -> Result<PairState<G>, CapacityError> {
        let i = self.track(target, referent, c)?;
        let c = self.rules.smoothed(self.tracks[i].primed.then_some(&self.pairs[i].c), c);
        let fired = self.tracks[i].primed && model.moving(&self.pairs[i].c, &c);
        let decided = core::array::from_fn(|g| if applies[g] { model.symbol(g, c[g]) } else { None });
        self.observe_at(i, frame, applies, c, fired, decided)
    }

    /// Feeds one pair's frame with `c` already smoothed ([`Rules::smoothed`]) and the
    /// movement test and K's symbols already decided on it (by a model, or by an oracle
    /// in tests). `fired` on a pair's first frame is
    /// ignored: the test needs a previous frame.
    pub fn observe(
        &mut self,
        frame: u64,
        (target, referent): (u8, u8),
        applies: [bool; G],
        c: [f32; G],
        fired: bool,
        decided: [Option<Relation>; G],
    ) -> Result<PairState<G>, CapacityError> {
        let i = self.track(target, referent, c)?;
        self.observe_at(i, frame, applies, c, fired, decided)
    }

    /// The index of a pair's track, made on its first frame.
    fn track(&mut self, target: u8, referent: u8, c: [f32; G]) -> Result<usize, CapacityError> {
        if let Some(i) = self.pairs.iter().position(|p| p.target == target && p.referent == referent) {
            return Ok(i);
        }
        let state = PairState {
            target,
            referent,
            c,
            moving: false,
            segment: None,
            closed: false,
            decided: [None; G],
            symbols: [None; G],
        };
        let track = Track { primed: false, motion: Motion::Still(None), creeping: 0, groups: [Symbol::default(); G] };
        self.tracks.push(track).map_err(|_| CapacityError::Pairs(P))?;
        self.pairs.push(state).map_err(|_| CapacityError::Pairs(P))?;
        Ok(self.tracks.len() - 1)
    }

    fn observe_at(
        &mut self,
        i: usize,
        frame: u64,
        applies: [bool; G],
        c: [f32; G],
        fired: bool,
        decided: [Option<Relation>; G],
    ) -> Result<PairState<G>, CapacityError> {
        let rules = self.rules;
        let t = &mut self.tracks[i];
        let crept = distance(&self.pairs[i].c, &c) >= rules.creep;
        let (motion, closed) = t.step_motion(frame, fired, crept, rules);
        let near = near_segment(motion, frame, rules);
        let (target, referent) = (self.pairs[i].target, self.pairs[i].referent);
        for g in 0..G {
            let s = &mut t.groups[g];
            if !applies[g] {
                *s = Symbol::default();
                continue;
            }
            commit(s, decided[g], frame, rules.dwell);
            if let Some((step, segment)) = step_of(s, frame, near, rules.reach, target, referent) {
                place(&mut self.plan, &mut self.moves, step, MoveKey { segment, group: g })?;
            }
        }
        let groups = &self.tracks[i].groups;
        let segment = match motion {
            Motion::Moving(seg, _) => Some(seg),
            Motion::Still(_) => closed,
        };
        self.pairs[i] = PairState {
            target,
            referent,
            c,
            moving: matches!(motion, Motion::Moving(..)),
            segment,
            closed: closed.is_some(),
            decided: core::array::from_fn(|g| if applies[g] { decided[g] } else { None }),
            symbols: core::array::from_fn(|g| groups[g].committed.map(|(r, _)| r)),
        };
        Ok(self.pairs[i])
    }
}

impl<const G: usize> Track<G> {
    /// Moves the pair's movement state on by one frame; returns it with the segment that
    /// closed on this frame, if any. The test needs a previous frame, so a pair's first
    /// frame neither fires nor creeps.
    fn step_motion(&mut self, frame: u64, fired: bool, crept: bool, rules: Rules) -> (Motion, Option<Segment>) {
        let (fired, crept) = (fired && self.primed, crept && self.primed);
        let (motion, closed) = advance(self.motion, frame, (fired, crept), self.creeping, rules.close_after);
        self.creeping = match motion {
            Motion::Still(_) if crept => self.creeping.saturating_add(1),
            _ => 0,
        };
        self.motion = motion;
        self.primed = true;
        (motion, closed)
    }
}

/// The first frame of the segment a change on `frame` belongs to: the open one, or one
/// that closed at most `reach` frames ago.
fn near_segment(motion: Motion, frame: u64, rules: Rules) -> Option<u64> {
    match motion {
        Motion::Moving(seg, _) => Some(seg.first),
        Motion::Still(end) => {
            end.filter(|e| frame <= e.last + u64::from(rules.close_after + rules.reach)).map(|e| e.first)
        }
    }
}

/// The movement state after a frame (`fired`: the movement test; `crept`: the weaker
/// one; `creeping`: the frames in a row before this one that crept while still), and
/// the segment that closed on it, if any. A segment opens on a fire and starts at the
/// creeping frames before it.
fn advance(
    motion: Motion,
    frame: u64,
    (fired, crept): (bool, bool),
    creeping: u8,
    close_after: u8,
) -> (Motion, Option<Segment>) {
    match (motion, fired, fired || crept) {
        (Motion::Still(_), true, _) => {
            let first = frame.saturating_sub(u64::from(creeping));
            (Motion::Moving(Segment { first, last: frame }, 0), None)
        }
        (Motion::Still(end), false, _) => (Motion::Still(end), None),
        (Motion::Moving(seg, _), _, true) => (Motion::Moving(Segment { last: frame, ..seg }, 0), None),
        (Motion::Moving(seg, quiet), _, false) if quiet + 1 >= close_after => (Motion::Still(Some(seg)), Some(seg)),
        (Motion::Moving(seg, quiet), _, false) => (Motion::Moving(seg, quiet + 1), None),
    }
}

/// Euclidean distance between two latents.
fn distance<const G: usize>(a: &[f32; G], b: &[f32; G]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f32>().sqrt()
}

/// Updates a group's candidate and committed label with this frame's decision.
fn commit(s: &mut Symbol, decided: Option<Relation>, frame: u64, dwell: u8) {
    match (decided, s.candidate) {
        (Some(r), Some((c, _))) if c == r => s.run = s.run.saturating_add(1),
        (Some(r), _) => {
            s.candidate = Some((r, frame));
            s.run = 1;
        }
        (None, _) => {
            s.candidate = None;
            s.run = 0;
        }
    }
    if let Some((r, since)) = s.candidate
        && s.run >= dwell
        && s.committed.map(|(c, _)| c) != Some(r)
    {
        s.committed = Some((r, since));
    }
}

/// Puts `step` in the plan: before the first step of the same move in a later group,
/// else at the end.
fn place<const S: usize>(
    plan: &mut heapless::Vec<Step, S>,
    moves: &mut heapless::Vec<MoveKey, S>,
    step: Step,
    key: MoveKey,
) -> Result<(), CapacityError> {
    let same_pair = |p: &Step| p.target == step.target && p.referent == step.referent;
    let later = |(p, m): (&Step, &MoveKey)| same_pair(p) && m.segment == key.segment && m.group > key.group;
    let at = plan.iter().zip(moves.iter()).position(later).unwrap_or(moves.len());
    plan.insert(at, step).map_err(|_| CapacityError::PlanSteps(S))?;
    // Both vectors hold the same number of steps, so this one has room too.
    moves.insert(at, key).map_err(|_| CapacityError::PlanSteps(S))
}

/// The step a group's committed change makes on this frame, if any, with the first
/// fire of its segment. `near` is the first fire of the segment open on this frame or
/// closed at most `reach` frames ago. A change far from movement waits `reach` frames
/// for a segment, then is absorbed.
fn step_of(s: &mut Symbol, frame: u64, near: Option<u64>, reach: u8, target: u8, referent: u8) -> Option<(Step, u64)> {
    let (to, since) = s.committed?;
    if s.anchor == Some(to) {
        s.pending = None;
        return None;
    }
    if let Some(first) = near {
        // A label K settled on well before the movement began was the pair's state
        // before it (the first sight of a pair just before it moves), not a step.
        let step = (since + u64::from(reach) >= first)
            .then_some((Step { frame: since, target, referent, from: s.anchor, to }, first));
        s.anchor = Some(to);
        s.pending = None;
        return step;
    }
    let pending = *s.pending.get_or_insert(frame);
    if frame > pending + u64::from(reach) {
        s.anchor = Some(to);
        s.pending = None;
    }
    None
}
