//! One perception cycle: validate the frame, find its objects (the runtime's own
//! segmenter and tracker, or the masks an external segmenter sent: [`Source`]), build
//! every object's masked input in its preallocated buffer, encode each object once, name
//! it, relate the pairs asked for, and update the explanation; and the pose for a
//! requested relation. Everything is sized at start-up; a cycle allocates nothing.

use heapless::Vec as HVec;
use shared::messages::{CameraFrame, Message, MessageError, Stamp};
use shared::spec::{POSE_OUT, Z_DIM};
use shared::{Attributes, Relation, spec::group_dim};

use crate::inference::naming::Named;
use crate::objects::segmenter::SegmentFault;
use crate::objects::source::{ObjectFinder, Source};
use crate::{CapacityError, Explainer, PairState, Rules};
use crate::{LoadError, Model};
use crate::{fill_input_from, max_depth};

/// Why a cycle did not run (the frame is dropped and counted, never encoded).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CycleError {
    /// The frame failed validation.
    BadFrame(MessageError),
    /// More objects than the cycle has buffers for.
    TooManyObjects(usize),
    /// A pair names an object not in the frame.
    UnknownObject(u8),
    /// The segmenter found no objects it could trust in the frame (the caller holds).
    Segment(SegmentFault),
    /// A bounded capacity was exceeded.
    Capacity(CapacityError),
    /// Captured longer ago than the frame timeout (ns).
    Stale {
        /// How long ago.
        age_ns: u64,
    },
    /// Stamped after the clock's now: a wrong clock, not a frame to trust.
    Future {
        /// By how much.
        ahead_ns: u64,
    },
}

impl std::fmt::Display for CycleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CycleError::BadFrame(e) => write!(f, "frame rejected: {e}"),
            CycleError::TooManyObjects(n) => write!(f, "frame lists more than {n} objects"),
            CycleError::UnknownObject(id) => write!(f, "object {id} is not in the frame"),
            CycleError::Segment(e) => write!(f, "segmentation: {e}"),
            CycleError::Capacity(e) => write!(f, "{e}"),
            CycleError::Stale { age_ns } => write!(f, "frame captured {} ms ago, past the timeout", age_ns / 1_000_000),
            CycleError::Future { ahead_ns } => write!(f, "frame stamped {ahead_ns} ns after now"),
        }
    }
}

impl std::error::Error for CycleError {}

/// The perception side of the runtime for `OBJ` objects, `P` pairs and `S` plan steps.
pub struct Perception<const SIDE: usize, const G: usize, const OBJ: usize, const P: usize, const S: usize> {
    model: Model<SIDE, G>,
    finder: ObjectFinder<SIDE>,
    inputs: Vec<Box<[f32]>>,
    /// The last accepted frame's objects (their ids are the `z` rows' ids).
    named: [Named; OBJ],
    z: [[f32; Z_DIM]; OBJ],
    count: usize,
    explainer: Explainer<P, S, G>,
    last: Option<Stamp>,
    rejected: u64,
}

impl<const SIDE: usize, const G: usize, const OBJ: usize, const P: usize, const S: usize>
    Perception<SIDE, G, OBJ, P, S>
{
    /// Start-up with the default explanation rule and the frame's given masks.
    pub fn new(model: Model<SIDE, G>) -> Self {
        Self::with_rules(model, Rules::DEFAULT)
    }

    /// Start-up with the frame's given masks and labels.
    pub fn with_rules(model: Model<SIDE, G>, rules: Rules) -> Self {
        Self::with_source(model, rules, Source::Given)
    }

    /// Start-up: every buffer is allocated here.
    pub fn with_source(model: Model<SIDE, G>, rules: Rules, source: Source) -> Self {
        let nobody = Named::given(0, Attributes::default());
        Perception {
            model,
            finder: ObjectFinder::new(source),
            inputs: (0..OBJ).map(|_| vec![0.0f32; Model::<SIDE, G>::INPUT_LEN].into_boxed_slice()).collect(),
            named: [nobody; OBJ],
            z: [[0.0; Z_DIM]; OBJ],
            count: 0,
            explainer: Explainer::new(rules),
            last: None,
            rejected: 0,
        }
    }

    /// The model.
    pub fn model(&self) -> &Model<SIDE, G> {
        &self.model
    }

    /// The explanation so far.
    pub fn explainer(&self) -> &Explainer<P, S, G> {
        &self.explainer
    }

    /// Starts a new demonstration.
    pub fn reset(&mut self) {
        self.explainer.reset();
    }

    /// A new frame stream (a restarted camera or simulator, or frames back after a
    /// timeout): its sequence numbers start afresh and so does the explanation.
    pub fn restart(&mut self) {
        self.last = None;
        self.explainer.reset();
        self.finder.restart();
        self.count = 0;
    }

    /// The robot's body at the arm's measured joints, in view of the head `camera`, for
    /// the next frames (see [`ObjectFinder::set_robot`]).
    pub fn set_robot(
        &mut self,
        camera: &crate::CameraPose,
        body: &[shared::Capsule],
        jaw: Option<crate::Jaw>,
    ) -> Result<(), CapacityError> {
        self.finder.set_robot(camera, body, jaw)
    }

    /// No robot in the next frames.
    pub fn clear_robot(&mut self) {
        self.finder.clear_robot();
    }

    /// The objects of the last accepted frame, as named (by the model's heads, or by the
    /// given source's labels).
    pub fn objects(&self) -> &[Named] {
        &self.named[..self.count]
    }

    /// The objects of `frame`, the last accepted one, as an instance image of their ids.
    pub fn instance<'a>(&'a self, frame: &'a CameraFrame<SIDE, SIDE>) -> &'a [[u8; SIDE]; SIDE] {
        self.finder.instance(frame)
    }

    /// Frames rejected so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// `z` of an object in the last frame.
    pub fn z(&self, id: u8) -> Option<&[f32; Z_DIM]> {
        self.objects().iter().position(|o| o.id == id).map(|k| &self.z[k])
    }

    /// One cycle on `frame` for the ordered `pairs` (ids of the source's objects).
    pub fn cycle(&mut self, frame: &CameraFrame<SIDE, SIDE>, pairs: &[(u8, u8)]) -> Result<(), CycleError> {
        self.see(frame)?;
        self.relate(frame, pairs)
    }

    /// One cycle on `frame` for every ordered pair of the objects found in it.
    pub fn cycle_all(&mut self, frame: &CameraFrame<SIDE, SIDE>) -> Result<(), CycleError> {
        self.see(frame)?;
        // On the stack: 2 P bytes.
        let mut pairs: HVec<(u8, u8), P> = HVec::new();
        for t in self.objects() {
            for r in self.objects().iter().filter(|r| r.id != t.id) {
                pairs.push((t.id, r.id)).map_err(|_| CycleError::Capacity(CapacityError::Pairs(P)))?;
            }
        }
        self.relate(frame, &pairs)
    }

    /// Validates the frame, finds its objects, encodes and names each. A refused frame
    /// leaves the objects of the last accepted one, as they were.
    fn see(&mut self, frame: &CameraFrame<SIDE, SIDE>) -> Result<(), CycleError> {
        if let Err(e) = frame.validate(self.last) {
            self.rejected += 1;
            return Err(CycleError::BadFrame(e));
        }
        if let Err(e) = self.finder.find(frame) {
            self.rejected += 1;
            // The stream goes on: the next frame is read after this one.
            self.last = Some(frame.stamp);
            return Err(CycleError::Segment(e));
        }
        let found = self.finder.ids().len();
        if found > OBJ {
            self.rejected += 1;
            return Err(CycleError::TooManyObjects(OBJ));
        }
        self.last = Some(frame.stamp);
        let md = max_depth(frame);
        for (k, &id) in self.finder.ids().iter().enumerate() {
            fill_input_from(frame, self.finder.instance(frame), id, md, &mut self.inputs[k]);
        }
        self.model.encode_many(&self.inputs[..found], &mut self.z);
        for (k, &id) in self.finder.ids().iter().enumerate() {
            // A given source's labels as sent; the segmenter's objects as the heads read them.
            self.named[k] = match self.finder.labels(k) {
                Some(a) => Named::given(id, a),
                None => Named::read(&self.model, id, &self.z[k]),
            };
        }
        self.count = found;
        Ok(())
    }

    fn relate(&mut self, frame: &CameraFrame<SIDE, SIDE>, pairs: &[(u8, u8)]) -> Result<(), CycleError> {
        for &(t, r) in pairs {
            let zt = *self.z(t).ok_or(CycleError::UnknownObject(t))?;
            let zr = *self.z(r).ok_or(CycleError::UnknownObject(r))?;
            let c = self.model.relate(&zt, &zr);
            let applies = self.applies(t, r);
            self.explainer
                .update(&self.model, frame.stamp.sequence, (t, r), applies, c)
                .map_err(CycleError::Capacity)?;
        }
        Ok(())
    }

    /// Which of the model's groups apply to (target, referent) in the last frame, by
    /// their shapes as named; a group applies when a shape is not known.
    fn applies(&self, target: u8, referent: u8) -> [bool; G] {
        let shape = |id: u8| self.objects().iter().find(|o| o.id == id).and_then(|o| o.attributes.shape);
        let (ts, rs) = (shape(target), shape(referent));
        core::array::from_fn(|g| self.model.groups()[g].applies_to(ts, rs))
    }

    /// The end-effector pose that puts `target` in relation `y` to `referent`: `c` of the
    /// pair now, with `y`'s group set to K's mean for `y` (paper: c drawn from K).
    pub fn goal_pose(&self, target: u8, referent: u8, y: Relation) -> Result<[f32; POSE_OUT], GoalError> {
        let zt = self.z(target).ok_or(GoalError::UnknownObject(target))?;
        let zr = self.z(referent).ok_or(GoalError::UnknownObject(referent))?;
        let g = group_dim(self.model.groups(), y.group()).ok_or(GoalError::NotInModel(y))?;
        let mut c = self.model.relate(zt, zr);
        c[g] = self.model.label_mean(g, y);
        self.model.pose(zt, zr, &c).map_err(GoalError::Model)
    }

    /// Whether K decides `y` for (target, referent) in the last frame (not the
    /// committed symbol: that keeps its label through frames decided unknown). A pair
    /// not in the last frame does not hold: its state is of the last frame that had
    /// both, and a cube dropped out of sight behind a cup (the segmenter then gives what
    /// shows of it a new id) was still "on" the cup it had been held above.
    pub fn holds(&self, target: u8, referent: u8, y: Relation) -> bool {
        let in_view = |id: u8| self.objects().iter().any(|o| o.id == id);
        if !(in_view(target) && in_view(referent)) {
            return false;
        }
        let Some(g) = group_dim(self.model.groups(), y.group()) else { return false };
        self.explainer.pairs().iter().any(|p| p.target == target && p.referent == referent && p.decided[g] == Some(y))
    }

    /// The last state of each pair.
    pub fn pairs(&self) -> &[PairState<G>] {
        self.explainer.pairs()
    }
}

/// Why no goal pose could be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum GoalError {
    /// The object is not in the last frame.
    UnknownObject(u8),
    /// The model has no group for this relation.
    NotInModel(Relation),
    /// The model has no pose regressor.
    Model(LoadError),
}

impl std::fmt::Display for GoalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GoalError::UnknownObject(id) => write!(f, "object {id} is not in the last frame"),
            GoalError::NotInModel(r) => write!(f, "the model has no concept group for \"{r}\""),
            GoalError::Model(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for GoalError {}
