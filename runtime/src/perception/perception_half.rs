//! The perception half: camera frames to encodings and the live explanation; task
//! requests to goal poses and their attempts (place, release, judge, regrasp).
//! [`PerceptionHalf::process`] is the one cycle both schedules run: lockstep on every
//! queued frame at its stamp, real time on the newest frame at the clock's time.
//! Nothing here allocates after construction.

use std::sync::atomic::Ordering;

use nalgebra::{Isometry3, Translation3};
use shared::Attributes;
use shared::Relation;
use shared::messages::{
    CameraFrame, Explanation, FaultCode, Gripper, MAX_PAIRS, MAX_PLAN_STEPS, Message, MessageError, PairExplanation,
    PlanStep, Refusal, Stamp, TaskOutcome, TaskRequest,
};

use crate::bus::link::{Arrival, IpcError, Origin, PerceptionLink};
use crate::perception::attempt::{Action, Attempts, Budget};
use crate::perception::body_model::BodyModel;
use crate::schedule::clock::monotonic_ns;
use crate::schedule::handoff::Handoff;
use crate::schedule::timings::Timings;
use runtime_core::CameraPose;
use runtime_core::CapacityError;
use runtime_core::Model;
use runtime_core::{CycleError, Perception};
use runtime_core::{GroundError, Named, Source, ground};

/// Objects a frame may hold for the runtime (4 objects: 12 ordered pairs).
pub const OBJECTS: usize = 4;
/// Plan steps kept per frame stream (the explanation message carries the last 32).
pub const PLAN_STEPS: usize = 256;
/// How far (m) behind the seen surface an object's centre is taken to be for a regrasp:
/// half the robot cubes' side (the camera sees their top and near faces).
const SURFACE_TO_CENTRE: f64 = 0.0125;

/// How far (ns) a frame's capture stamp may lie ahead of the reader's clock (the
/// camera's and the runtime's reading of one monotonic clock, taken on other cores).
pub const FUTURE_SKEW_NS: u64 = 1_000_000;

/// The perception the runtime runs.
pub type RuntimePerception<const SIDE: usize, const G: usize> = Perception<SIDE, G, OBJECTS, MAX_PAIRS, PLAN_STEPS>;

/// Why a task request was refused (counted; the arm keeps what it was doing).
// `Ungrounded` names its candidates with their heads' distributions by value (a few
// kilobytes): the robot side does not allocate, and a refusal is once per request.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum TaskError {
    /// The message failed validation (stamp, length, UTF-8 or grammar).
    Message(MessageError),
    /// No frame accepted yet: nothing to resolve the objects against.
    NoFrame,
    /// No object in view matches the description, or several do.
    Ungrounded {
        /// "target" or "referent".
        role: &'static str,
        /// Which objects were candidates, as named.
        error: GroundError,
    },
    /// The instruction names no relation of the model's groups.
    NoRelation,
    /// The pose regressor could not give a goal (no regressor, or a non-finite pose).
    NoGoal,
    /// A statement ("the red cube is on the cup"), not a command: nothing to do.
    NotACommand,
    /// The target and the referent are the same object.
    SameObject(u8),
}

impl std::fmt::Display for TaskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TaskError::Message(e) => write!(f, "task request rejected: {e}"),
            TaskError::NoFrame => write!(f, "task request before any frame was accepted"),
            TaskError::Ungrounded { role, error } => write!(f, "the {role}: {error}"),
            TaskError::NoRelation => write!(f, "the instruction names no relation this model knows"),
            TaskError::NoGoal => write!(f, "the pose regressor gave no finite goal"),
            TaskError::NotACommand => write!(f, "the instruction is a statement, not a command"),
            TaskError::SameObject(id) => write!(f, "the target and the referent are both object {id}"),
        }
    }
}

impl std::error::Error for TaskError {}

/// The object of `objects` that the description of `role` means.
// A refusal names its candidates by value (no allocation on the robot side); it is
// once per request, so its size costs nothing.
#[allow(clippy::result_large_err)]
fn resolve(objects: &[Named], d: &Attributes, role: &'static str) -> Result<u8, TaskError> {
    ground(d, objects).map_err(|error| TaskError::Ungrounded { role, error })
}

/// [`kinematics::pose_of`] for a regressed pose, `None` when any of it is not finite.
fn finite_pose(p: &[f32; 6]) -> Option<Isometry3<f64>> {
    p.iter().all(|v| v.is_finite()).then(|| kinematics::pose_of(p))
}

/// Frames to explanations, task requests to goals and their attempts.
pub struct PerceptionHalf<const SIDE: usize, const G: usize> {
    attempts: Attempts,
    /// The last placing goal: where the gripper opened, so what it released keeps
    /// this orientation.
    placed_at: Isometry3<f64>,
    /// The head camera, to locate the task's target from depth.
    camera: CameraPose,
    /// Where the task's target was seen last (the centroid of its depth).
    target_at: Option<[f64; 3]>,
    perception: RuntimePerception<SIDE, G>,
    last_ok_ns: Option<u64>,
    last_task: Option<Stamp>,
    frame_timeout_ns: u64,
    camera_period_ns: u64,
    explanation: Explanation,
    sequence: u64,
    /// Where each frame is copied out of shared memory before it is checked (a peer
    /// cannot change it between the check and the use); `None` only while in use.
    inbox: Option<Box<CameraFrame<SIDE, SIDE>>>,
    /// Where real time reads a backlog's next frame while `inbox` holds the newest.
    scratch: Option<Box<CameraFrame<SIDE, SIDE>>>,
    /// The robot's body for the self-filter (`None`: frames are taken to show no robot).
    body: Option<BodyModel>,
    /// Where the open gripper goes to leave the camera's view before a judgement.
    clear_view: Isometry3<f64>,
}

impl<const SIDE: usize, const G: usize> PerceptionHalf<SIDE, G> {
    /// Start-up: every buffer is allocated here.
    pub fn new(
        model: Model<SIDE, G>,
        frame_timeout_ns: u64,
        camera_period_ns: u64,
        rules: runtime_core::Rules,
        source: Source,
        budget: Budget,
        camera: CameraPose,
    ) -> Self {
        PerceptionHalf {
            attempts: Attempts::new(budget),
            placed_at: Isometry3::identity(),
            camera,
            target_at: None,
            perception: Perception::with_source(model, rules, source),
            inbox: Some(Box::new(CameraFrame::zeroed())),
            scratch: Some(Box::new(CameraFrame::zeroed())),
            last_ok_ns: None,
            last_task: None,
            frame_timeout_ns,
            camera_period_ns,
            explanation: Explanation::default(),
            sequence: 0,
            body: None,
            clear_view: crate::config::Repeat::default().clear_view_isometry(),
        }
    }

    /// The half with another clear-view pose (`repeat.clear_view_pose`).
    pub fn with_clear_view(mut self, pose: Isometry3<f64>) -> Self {
        self.clear_view = pose;
        self
    }

    /// The half with the robot's body, which the segmenter's self-filter takes out of
    /// every frame at the arm's last measured joints.
    pub fn with_body(mut self, body: BodyModel) -> Self {
        self.body = Some(body);
        self
    }

    /// One perception cycle on `frame` at `now_ns`. `new_stream` says the frame comes
    /// from another publisher than the last one (a restarted camera or simulator). A
    /// rejected frame is counted and never encoded.
    pub fn on_frame(
        &mut self,
        handoff: &Handoff,
        frame: &CameraFrame<SIDE, SIDE>,
        new_stream: bool,
        now_ns: u64,
    ) -> Result<&Explanation, CycleError> {
        handoff.perception_cycles.fetch_add(1, Ordering::Relaxed);
        if let Err(e) = self.check_age(frame.stamp.timestamp_ns, now_ns) {
            handoff.rejected_frames.fetch_add(1, Ordering::Relaxed);
            handoff.fault(FaultCode::BadFrame);
            return Err(e);
        }
        let stale = self.last_ok_ns.is_none_or(|t| now_ns.saturating_sub(t) > self.frame_timeout_ns);
        if new_stream || stale {
            // A new stream numbers its frames afresh and is a new demonstration.
            self.perception.restart();
        }
        self.see_robot(handoff);
        let result = match self.perception.cycle_all(frame) {
            Err(CycleError::Capacity(CapacityError::PlanSteps(_))) => {
                // The stream's plan is full: start a fresh one (the last 32 steps were
                // published); the frame itself was good.
                self.perception.reset();
                Ok(())
            }
            r => r,
        };
        if let Err(e) = result {
            handoff.rejected_frames.fetch_add(1, Ordering::Relaxed);
            handoff.fault(FaultCode::BadFrame);
            return Err(e);
        }
        self.last_ok_ns = Some(now_ns);
        // The watchdog counts from the capture, not from when the frame was read.
        handoff.accept_frame(frame.stamp.timestamp_ns);
        self.fill_explanation(frame.stamp.sequence, now_ns);
        if let Some(t) = self.attempts.task() {
            self.target_at =
                self.camera.centroid_in(frame, self.perception.instance(frame), t.target).or(self.target_at);
        }
        self.supervise(handoff);
        Ok(&self.explanation)
    }

    /// The body where the arm was last measured, for this frame's self-filter. Before
    /// any joint reading there is no body to filter: the arm, if in view, makes the
    /// segmenter refuse the frame, and the arm holds.
    fn see_robot(&mut self, handoff: &Handoff) {
        match (self.body.as_mut(), handoff.measured()) {
            (Some(body), Some(q)) => {
                // BODY_PARTS is within the filter's capacity (a test), so this holds.
                let (capsules, jaw) = body.place(&q, handoff.gripper());
                let _ = self.perception.set_robot(&self.camera, capsules, jaw);
            }
            _ => self.perception.clear_robot(),
        }
    }

    /// A frame captured more than the frame timeout before `now_ns`, or stamped after it
    /// (beyond [`FUTURE_SKEW_NS`]), is refused: neither may keep the watchdog fresh.
    fn check_age(&self, stamp_ns: u64, now_ns: u64) -> Result<(), CycleError> {
        if stamp_ns > now_ns.saturating_add(FUTURE_SKEW_NS) {
            return Err(CycleError::Future { ahead_ns: stamp_ns - now_ns });
        }
        let age_ns = now_ns.saturating_sub(stamp_ns);
        if age_ns > self.frame_timeout_ns {
            return Err(CycleError::Stale { age_ns });
        }
        Ok(())
    }

    /// The task's next step after this frame (see [`crate::perception::attempt`]).
    fn supervise(&mut self, handoff: &Handoff) {
        let Some(t) = self.attempts.task().copied() else { return };
        let holds = self.perception.holds(t.target, t.referent, t.relation);
        let reached = handoff.reached_goal.load(Ordering::Acquire);
        let dropped = handoff.dropped_goal.load(Ordering::Acquire);
        match self.attempts.on_frame(reached, dropped, holds) {
            Action::Wait | Action::Done(_) => {}
            Action::Release => handoff.set_gripper(Gripper::Open),
            Action::Clear => {
                let pose = self.clear_view;
                self.send(handoff, Some(pose));
            }
            Action::Grasp => handoff.set_gripper(Gripper::Closed),
            Action::Regrasp => {
                // Where it lies from the depth the camera measured; how it is turned from
                // how it was let go (a drop or a bump moves it, seldom turns it).
                let at = self.target_at.map(|p| self.camera.behind(p, SURFACE_TO_CENTRE)).and_then(|p| {
                    p.iter()
                        .all(|v| v.is_finite())
                        .then(|| Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), self.placed_at.rotation))
                });
                self.send(handoff, at);
            }
            Action::Place => {
                let goal =
                    self.perception.goal_pose(t.target, t.referent, t.relation).ok().and_then(|p| finite_pose(&p));
                if let Some(g) = goal {
                    self.placed_at = g;
                }
                self.send(handoff, goal);
            }
        }
        self.publish_task(handoff);
    }

    /// Sends the goal the task asked for, or ends it as failed when there is none.
    fn send(&mut self, handoff: &Handoff, goal: Option<Isometry3<f64>>) {
        match goal {
            Some(g) => self.attempts.moving(handoff.set_goal(g)),
            None => {
                self.attempts.end(TaskOutcome::Failed);
            }
        }
    }

    fn publish_task(&self, handoff: &Handoff) {
        handoff.task_outcome.store(self.attempts.outcome().code(), Ordering::Relaxed);
        handoff.task_attempts.store(self.attempts.attempts(), Ordering::Relaxed);
    }

    fn fill_explanation(&mut self, frame_sequence: u64, now_ns: u64) {
        self.sequence += 1;
        let e = &mut self.explanation;
        e.stamp = Stamp::new(self.sequence, now_ns.max(e.stamp.timestamp_ns.saturating_add(1)));
        e.frame_sequence = frame_sequence;
        let pairs = self.perception.pairs();
        e.pair_count = pairs.len().min(MAX_PAIRS) as u8;
        for (slot, p) in e.pairs.iter_mut().zip(pairs) {
            *slot = PairExplanation::new(p.target, p.referent, p.moving, &p.symbols).with_c(&p.c);
        }
        let plan = self.perception.explainer().plan();
        let from = plan.len().saturating_sub(MAX_PLAN_STEPS);
        e.plan_len = (plan.len() - from) as u8;
        for (slot, s) in e.plan.iter_mut().zip(&plan[from..]) {
            *slot = PlanStep::new(s.frame, s.target, s.referent, s.from, s.to);
        }
    }

    /// A task request: the instruction's objects resolved among the last accepted frame's
    /// objects as the perception named them ([`ground`]), the goal pose regressed for its
    /// relation (c of the pair, the relation's dimension set to K's mean), and handed to
    /// the control side. A task starts with the target in the closed gripper (the
    /// paper's robot holds what it moves).
    #[allow(clippy::result_large_err)] // as `resolve`
    pub fn on_task(&mut self, handoff: &Handoff, request: &TaskRequest) -> Result<Isometry3<f64>, TaskError> {
        match self.task(request) {
            Ok((goal, target, referent, relation)) => {
                handoff.set_gripper(Gripper::Closed);
                self.placed_at = goal;
                self.target_at = None;
                self.attempts.start(target, referent, relation, handoff.set_goal(goal));
                self.publish_task(handoff);
                Ok(goal)
            }
            Err(e) => {
                handoff.rejected_tasks.fetch_add(1, Ordering::Relaxed);
                handoff.fault(FaultCode::BadTask);
                // The reason goes out with the next explanation (written in place, no
                // allocation): the operator sees which objects were candidates.
                self.explanation.last_refusal = Refusal::new(request.stamp, &e);
                Err(e)
            }
        }
    }

    #[allow(clippy::result_large_err)] // as `resolve`
    fn task(&mut self, request: &TaskRequest) -> Result<(Isometry3<f64>, u8, u8, Relation), TaskError> {
        request.validate(self.last_task).map_err(TaskError::Message)?;
        self.last_task = Some(request.stamp);
        let instruction = request.instruction().map_err(TaskError::Message)?;
        if !matches!(instruction.mood, shared::Mood::Command(_)) {
            return Err(TaskError::NotACommand);
        }
        if self.last_ok_ns.is_none() {
            return Err(TaskError::NoFrame);
        }
        let objects = self.perception.objects();
        let target = resolve(objects, &instruction.target, "target")?;
        let referent = resolve(objects, &instruction.referent, "referent")?;
        if target == referent {
            return Err(TaskError::SameObject(target));
        }
        let groups = self.perception.model().groups();
        let relation =
            instruction.relations.iter().find(|r| groups.contains(&r.group())).ok_or(TaskError::NoRelation)?;
        let p = self.perception.goal_pose(target, referent, relation).map_err(|_| TaskError::NoGoal)?;
        Ok((finite_pose(&p).ok_or(TaskError::NoGoal)?, target, referent, relation))
    }
}

/// Which frames a perception cycle takes in: the schedule's choice, so the half never
/// asks which schedule it runs under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameIntake {
    /// Every frame queued, each at its own stamp (lockstep: the simulated clock).
    EveryFrame,
    /// The newest frame at the clock's time, older ones dropped (real time).
    Newest,
}

impl<const SIDE: usize, const G: usize> PerceptionHalf<SIDE, G> {
    /// One perception cycle, the same under both schedules: the frames queued (every one
    /// at its stamp in lockstep; the newest at the clock's time in real time, where a new
    /// publisher anywhere in the backlog still restarts the stream), each explanation
    /// published, then every task request queued. Returns whether there was work.
    pub fn process<L: PerceptionLink<SIDE>>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        intake: FrameIntake,
        now_ns: u64,
        timings: &mut Timings,
    ) -> Result<bool, IpcError> {
        let (Some(mut frame), Some(mut scratch)) = (self.inbox.take(), self.scratch.take()) else { return Ok(false) };
        let r = match intake {
            FrameIntake::EveryFrame => self.every_frame(handoff, link, now_ns, timings, &mut frame),
            FrameIntake::Newest => self.newest_frame(handoff, link, now_ns, timings, &mut frame, &mut scratch),
        };
        (self.inbox, self.scratch) = (Some(frame), Some(scratch));
        let mut worked = r?;
        while let Some((task, arrival)) = link.task(now_ns)? {
            // One owner: another publisher's requests are ignored and counted while the
            // owner's publisher is on the service (tasks are sporadic, so silence says
            // nothing); once it has left, the next publisher (a restarted console or
            // simulator) takes over and numbers its requests afresh.
            match arrival.origin {
                Origin::Owner => {}
                Origin::New => self.last_task = None,
                Origin::Stranger if !arrival.owner_present => {
                    link.take_over_tasks();
                    self.last_task = None;
                }
                Origin::Stranger => {
                    handoff.ignored_samples.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
            }
            let _ = self.on_task(handoff, &task);
            worked = true;
        }
        Ok(worked)
    }

    /// Lockstep: every frame queued, each at the cycle's time, copied into `frame` (the
    /// buffer allocated at start-up) before anything reads it.
    fn every_frame<L: PerceptionLink<SIDE>>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        now_ns: u64,
        timings: &mut Timings,
        frame: &mut CameraFrame<SIDE, SIDE>,
    ) -> Result<bool, IpcError> {
        let mut worked = false;
        while let Some(arrival) = link.frame(now_ns, frame)? {
            let Some(new) = self.admit(handoff, link, arrival, now_ns) else { continue };
            let t0 = monotonic_ns();
            self.publish(handoff, link, frame, new, now_ns)?;
            timings.perception.push(monotonic_ns() - t0);
            worked = true;
        }
        Ok(worked)
    }

    /// Real time: the backlog read into `scratch`, each admitted frame swapped into
    /// `frame` (the boxes, not the pixels), then the newest one run.
    fn newest_frame<L: PerceptionLink<SIDE>>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        now_ns: u64,
        timings: &mut Timings,
        frame: &mut Box<CameraFrame<SIDE, SIDE>>,
        scratch: &mut Box<CameraFrame<SIDE, SIDE>>,
    ) -> Result<bool, IpcError> {
        let (mut newest, mut restarted) = (false, false);
        while let Some(arrival) = link.frame(now_ns, scratch)? {
            let Some(new) = self.admit(handoff, link, arrival, now_ns) else { continue };
            restarted |= new;
            newest = true;
            std::mem::swap(frame, scratch);
        }
        if !newest {
            return Ok(false);
        }
        let t0 = monotonic_ns();
        self.publish(handoff, link, frame, restarted, now_ns.max(t0))?;
        let d = monotonic_ns() - t0;
        timings.perception.push(d);
        if d > self.camera_period_ns {
            handoff.note_perception_overrun();
            timings.perception_overruns += 1;
        }
        Ok(true)
    }

    /// Whether a frame that arrived as `arrival` is taken, and whether it starts a new
    /// stream. The camera service has one owner: another publisher's frames are ignored
    /// and counted while the owner is live, and it takes over once the owner has left the
    /// service or sent nothing valid for the frame timeout.
    fn admit<L: PerceptionLink<SIDE>>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        arrival: Arrival,
        now_ns: u64,
    ) -> Option<bool> {
        match arrival.origin {
            Origin::Owner => Some(false),
            Origin::New => Some(true),
            Origin::Stranger => {
                let quiet = self.last_ok_ns.is_none_or(|t| now_ns.saturating_sub(t) > self.frame_timeout_ns);
                if quiet || !arrival.owner_present {
                    link.take_over_frames();
                    Some(true)
                } else {
                    handoff.ignored_samples.fetch_add(1, Ordering::Relaxed);
                    None
                }
            }
        }
    }

    /// Runs the cycle on `frame` (already copied out of shared memory) and publishes its
    /// explanation; a rejected frame is counted in the status and dropped.
    fn publish<L: PerceptionLink<SIDE>>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        frame: &CameraFrame<SIDE, SIDE>,
        new_stream: bool,
        now_ns: u64,
    ) -> Result<(), IpcError> {
        match self.on_frame(handoff, frame, new_stream, now_ns) {
            Ok(e) => link.explanation(now_ns, e),
            Err(_) => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use shared::{Colour, Shape};

    use super::*;

    fn objects(list: &[(u8, Colour, Shape)]) -> Vec<Named> {
        let a = |colour, shape| Attributes { colour: Some(colour), shape: Some(shape), ..Attributes::default() };
        list.iter().map(|&(id, colour, shape)| Named::given(id, a(colour, shape))).collect()
    }

    #[test]
    fn a_description_resolves_to_exactly_one_object_in_view() {
        let t =
            objects(&[(1, Colour::Red, Shape::Cube), (2, Colour::Purple, Shape::Cup), (3, Colour::Red, Shape::Cup)]);
        let d = |colour, shape| Attributes { colour, shape, ..Attributes::default() };
        assert_eq!(resolve(&t, &d(Some(Colour::Red), Some(Shape::Cube)), "target"), Ok(1));
        assert_eq!(resolve(&t, &d(Some(Colour::Purple), None), "referent"), Ok(2));
        // Two red objects: ambiguous, refused with both named.
        let e = resolve(&t, &d(Some(Colour::Red), None), "target").unwrap_err();
        assert!(
            matches!(&e, TaskError::Ungrounded { role: "target", error: GroundError::Ambiguous { candidates } }
                if candidates.len() == 2),
            "{e}"
        );
        assert!(e.to_string().contains("object 1 (red 1.00, cube 1.00)"), "{e}");
        let e = resolve(&t, &d(Some(Colour::Green), None), "referent").unwrap_err();
        assert!(matches!(&e, TaskError::Ungrounded { role: "referent", error: GroundError::Unmatched { .. } }), "{e}");
    }
}
