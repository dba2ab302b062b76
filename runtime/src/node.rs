//! The runtime's two halves, independent of transport and clock: [`PerceptionSide`]
//! (frames -> encoding -> live explanation; task requests -> goal pose) and
//! [`ControlSide`] (joint state + goal -> IK + Ruckig -> joint command, with the
//! watchdogs), joined by a [`Link`] that either one thread (lockstep) or two threads
//! (real time) share. Time is whatever the caller says `now_ns` is: the simulator's
//! stamps in lockstep, `CLOCK_MONOTONIC` in real time. Nothing here allocates after
//! construction.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use shared::Attributes;
use shared::Relation;
use shared::messages::{
    CameraFrame, Explanation, FaultCode, Gripper, JointCommand, JointState, MAX_PAIRS, MAX_PLAN_STEPS, Message,
    MessageError, ObjectTable, PairExplanation, PlanStep, RuntimeMode, RuntimeStatus, Stamp, TaskOutcome, TaskRequest,
};

use crate::attempt::{Action, Attempts, Budget};
use crate::control::{ControlStatus, Controller};
use crate::explain::CapacityError;
use crate::locate::CameraPose;
use crate::model::Model;
use crate::perception::{CycleError, Perception};

/// Objects a frame may hold for the runtime (4 objects: 12 ordered pairs).
pub const OBJECTS: usize = 4;
/// Plan steps kept per frame stream (the explanation message carries the last 32).
pub const PLAN_STEPS: usize = 256;
/// Joint speed (rad/s) under which the commanded arm counts as at rest at a goal.
const REST_SPEED: f64 = 1e-3;
/// How far (m) behind the seen surface an object's centre is taken to be for a regrasp:
/// half the robot cubes' side (the camera sees their top and near faces).
const SURFACE_TO_CENTRE: f64 = 0.0125;

/// The perception the runtime runs.
pub type RuntimePerception<const SIDE: usize, const G: usize> = Perception<SIDE, G, OBJECTS, MAX_PAIRS, PLAN_STEPS>;

/// What the two halves share. Perception writes goals and frame times; control reads
/// them; counters are atomics so either side can publish the status.
#[derive(Debug, Default)]
pub struct Link {
    goal: Mutex<Option<Isometry3<f64>>>,
    goal_sequence: AtomicU64,
    /// `now_ns` of the last accepted frame (0: none yet).
    last_frame_ns: AtomicU64,
    /// Stamp time of the last accepted frame, for frame-to-command latency.
    last_frame_stamp_ns: AtomicU64,
    frames_accepted: AtomicU64,
    perception_cycles: AtomicU64,
    perception_overruns: AtomicU64,
    rejected_frames: AtomicU64,
    rejected_tasks: AtomicU64,
    /// The most recent fault of either half.
    last_fault: AtomicU8,
    /// The [`Gripper`] code perception wants; control sends it with every command.
    gripper: AtomicU8,
    /// Sequence of the last goal the arm reached and rests at (control writes).
    reached_goal: AtomicU64,
    /// Sequence of the last goal a fault dropped (control writes).
    dropped_goal: AtomicU64,
    /// The last task's [`TaskOutcome`] code and attempts (perception writes).
    task_outcome: AtomicU8,
    task_attempts: AtomicU8,
}

impl Link {
    /// Hands `goal` to control; returns its sequence.
    fn set_goal(&self, goal: Isometry3<f64>) -> u64 {
        *self.goal.lock().unwrap_or_else(|e| e.into_inner()) = Some(goal);
        self.goal_sequence.fetch_add(1, Ordering::AcqRel) + 1
    }

    fn set_gripper(&self, g: Gripper) {
        self.gripper.store(g.code(), Ordering::Release);
    }

    fn fault(&self, f: FaultCode) {
        self.last_fault.store(f.code(), Ordering::Relaxed);
    }

    /// Counts a perception cycle that overran the camera period.
    pub fn note_perception_overrun(&self) {
        self.perception_overruns.fetch_add(1, Ordering::Relaxed);
    }

    /// Frames accepted so far.
    pub fn frames_accepted(&self) -> u64 {
        self.frames_accepted.load(Ordering::Acquire)
    }

    /// Stamp time of the last accepted frame.
    pub fn last_frame_stamp_ns(&self) -> u64 {
        self.last_frame_stamp_ns.load(Ordering::Acquire)
    }
}

/// Why a task request was refused (counted; the arm keeps what it was doing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TaskError {
    /// The message failed validation (stamp, length, UTF-8 or grammar).
    Message(MessageError),
    /// No frame accepted yet: nothing to resolve the objects against.
    NoFrame,
    /// No object in view matches the description, or several do.
    Ambiguous {
        /// "target" or "referent".
        role: &'static str,
        /// How many objects matched.
        matches: usize,
    },
    /// The instruction names no relation of the model's groups.
    NoRelation,
    /// The pose regressor could not give a goal (no regressor, or a non-finite pose).
    NoGoal,
}

impl std::fmt::Display for TaskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TaskError::Message(e) => write!(f, "task request rejected: {e}"),
            TaskError::NoFrame => write!(f, "task request before any frame was accepted"),
            TaskError::Ambiguous { role, matches } => {
                write!(f, "the {role} matches {matches} objects in view, not one")
            }
            TaskError::NoRelation => write!(f, "the instruction names no relation this model knows"),
            TaskError::NoGoal => write!(f, "the pose regressor gave no finite goal"),
        }
    }
}

impl std::error::Error for TaskError {}

/// Whether `a` has every attribute the description `d` names.
fn matches(d: &Attributes, a: &Attributes) -> bool {
    (d.colour.is_none() || d.colour == a.colour)
        && (d.shape.is_none() || d.shape == a.shape)
        && (d.size.is_none() || d.size == a.size)
        && (d.material.is_none() || d.material == a.material)
}

fn resolve(table: &ObjectTable, d: &Attributes, role: &'static str) -> Result<u8, TaskError> {
    let mut found = None;
    let mut n = 0;
    for e in table.as_slice() {
        if e.attributes().is_some_and(|a| matches(d, &a)) {
            found = Some(e.id);
            n += 1;
        }
    }
    match (found, n) {
        (Some(id), 1) => Ok(id),
        _ => Err(TaskError::Ambiguous { role, matches: n }),
    }
}

/// x, y, z, roll, pitch, yaw as an isometry (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn pose_of(p: &[f32; 6]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])),
        UnitQuaternion::from_euler_angles(f64::from(p[3]), f64::from(p[4]), f64::from(p[5])),
    )
}

/// [`pose_of`] for a regressed pose, `None` when any of it is not finite.
fn finite_pose(p: &[f32; 6]) -> Option<Isometry3<f64>> {
    p.iter().all(|v| v.is_finite()).then(|| pose_of(p))
}

/// Frames to explanations, task requests to goals and their attempts.
pub struct PerceptionSide<const SIDE: usize, const G: usize> {
    attempts: Attempts,
    /// The last placing goal: where the gripper opened, so what it released keeps
    /// this orientation.
    placed_at: Isometry3<f64>,
    /// The head camera, to locate the task's target from depth.
    camera: CameraPose,
    /// Where the task's target was seen last (the centroid of its depth).
    target_at: Option<[f64; 3]>,
    perception: RuntimePerception<SIDE, G>,
    objects: Option<ObjectTable>,
    pairs: heapless::Vec<(u8, u8), MAX_PAIRS>,
    last_ok_ns: Option<u64>,
    last_task: Option<Stamp>,
    frame_timeout_ns: u64,
    explanation: Explanation,
    sequence: u64,
}

impl<const SIDE: usize, const G: usize> PerceptionSide<SIDE, G> {
    /// Start-up: every buffer is allocated here.
    pub fn new(
        model: Model<SIDE, G>,
        frame_timeout_ns: u64,
        rules: crate::explain::Rules,
        budget: Budget,
        camera: CameraPose,
    ) -> Self {
        PerceptionSide {
            attempts: Attempts::new(budget),
            placed_at: Isometry3::identity(),
            camera,
            target_at: None,
            perception: Perception::with_rules(model, rules),
            objects: None,
            pairs: heapless::Vec::new(),
            last_ok_ns: None,
            last_task: None,
            frame_timeout_ns,
            explanation: Explanation::default(),
            sequence: 0,
        }
    }

    /// One perception cycle on `frame` at `now_ns`. `new_stream` says the frame comes
    /// from another publisher than the last one (a restarted camera or simulator). A
    /// rejected frame is counted and never encoded.
    pub fn on_frame(
        &mut self,
        link: &Link,
        frame: &CameraFrame<SIDE, SIDE>,
        new_stream: bool,
        now_ns: u64,
    ) -> Result<&Explanation, CycleError> {
        link.perception_cycles.fetch_add(1, Ordering::Relaxed);
        let stale = self.last_ok_ns.is_none_or(|t| now_ns.saturating_sub(t) > self.frame_timeout_ns);
        if new_stream || stale {
            // A new stream numbers its frames afresh and is a new demonstration.
            self.perception.restart();
        }
        self.pairs.clear();
        let objects = frame.objects.as_slice();
        for t in objects {
            for r in objects {
                if t.id != r.id {
                    // More than OBJECTS objects is refused by the cycle below.
                    let _ = self.pairs.push((t.id, r.id));
                }
            }
        }
        let result = match self.perception.cycle(frame, &self.pairs) {
            Err(CycleError::Capacity(CapacityError::PlanSteps(_))) => {
                // The stream's plan is full: start a fresh one (the last 32 steps were
                // published); the frame itself was good.
                self.perception.reset();
                Ok(())
            }
            r => r,
        };
        if let Err(e) = result {
            link.rejected_frames.fetch_add(1, Ordering::Relaxed);
            link.fault(FaultCode::BadFrame);
            return Err(e);
        }
        self.objects = Some(frame.objects);
        self.last_ok_ns = Some(now_ns);
        link.last_frame_ns.store(now_ns.max(1), Ordering::Release);
        link.last_frame_stamp_ns.store(frame.stamp.timestamp_ns, Ordering::Release);
        link.frames_accepted.fetch_add(1, Ordering::AcqRel);
        self.fill_explanation(frame.stamp.sequence, now_ns);
        if let Some(t) = self.attempts.task() {
            self.target_at = self.camera.centroid(frame, t.target).or(self.target_at);
        }
        self.supervise(link);
        Ok(&self.explanation)
    }

    /// The task's next step after this frame (see [`crate::attempt`]).
    fn supervise(&mut self, link: &Link) {
        let Some(t) = self.attempts.task().copied() else { return };
        let holds = self.perception.holds(t.target, t.referent, t.relation);
        let reached = link.reached_goal.load(Ordering::Acquire);
        let dropped = link.dropped_goal.load(Ordering::Acquire);
        match self.attempts.on_frame(reached, dropped, holds) {
            Action::Wait | Action::Done(_) => {}
            Action::Release => link.set_gripper(Gripper::Open),
            Action::Grasp => link.set_gripper(Gripper::Closed),
            Action::Regrasp => {
                // Where it lies from the depth the camera measured; how it is turned from
                // how it was let go (a drop or a bump moves it, seldom turns it).
                let at = self.target_at.map(|p| self.camera.behind(p, SURFACE_TO_CENTRE)).and_then(|p| {
                    p.iter()
                        .all(|v| v.is_finite())
                        .then(|| Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), self.placed_at.rotation))
                });
                self.send(link, at);
            }
            Action::Place => {
                let goal =
                    self.perception.goal_pose(t.target, t.referent, t.relation).ok().and_then(|p| finite_pose(&p));
                if let Some(g) = goal {
                    self.placed_at = g;
                }
                self.send(link, goal);
            }
        }
        self.publish_task(link);
    }

    /// Sends the goal the task asked for, or ends it as failed when there is none.
    fn send(&mut self, link: &Link, goal: Option<Isometry3<f64>>) {
        match goal {
            Some(g) => self.attempts.moving(link.set_goal(g)),
            None => {
                self.attempts.end(TaskOutcome::Failed);
            }
        }
    }

    fn publish_task(&self, link: &Link) {
        link.task_outcome.store(self.attempts.outcome().code(), Ordering::Relaxed);
        link.task_attempts.store(self.attempts.attempts(), Ordering::Relaxed);
    }

    fn fill_explanation(&mut self, frame_sequence: u64, now_ns: u64) {
        self.sequence += 1;
        let e = &mut self.explanation;
        e.stamp = Stamp::new(self.sequence, now_ns.max(e.stamp.timestamp_ns + 1));
        e.frame_sequence = frame_sequence;
        let pairs = self.perception.pairs();
        e.pair_count = pairs.len().min(MAX_PAIRS) as u8;
        for (slot, p) in e.pairs.iter_mut().zip(pairs) {
            *slot = PairExplanation::new(p.target, p.referent, p.moving, &p.symbols);
        }
        let plan = self.perception.explainer().plan();
        let from = plan.len().saturating_sub(MAX_PLAN_STEPS);
        e.plan_len = (plan.len() - from) as u8;
        for (slot, s) in e.plan.iter_mut().zip(&plan[from..]) {
            *slot = PlanStep::new(s.frame, s.target, s.referent, s.from, s.to);
        }
    }

    /// A task request: the instruction's objects resolved against the last frame's
    /// table, the goal pose regressed for its relation (c of the pair, the relation's
    /// dimension set to K's mean), and handed to the control side. A task starts with
    /// the target in the closed gripper (the paper's robot holds what it moves).
    pub fn on_task(&mut self, link: &Link, request: &TaskRequest) -> Result<Isometry3<f64>, TaskError> {
        match self.task(request) {
            Ok((goal, target, referent, relation)) => {
                link.set_gripper(Gripper::Closed);
                self.placed_at = goal;
                self.target_at = None;
                self.attempts.start(target, referent, relation, link.set_goal(goal));
                self.publish_task(link);
                Ok(goal)
            }
            Err(e) => {
                link.rejected_tasks.fetch_add(1, Ordering::Relaxed);
                link.fault(FaultCode::BadTask);
                Err(e)
            }
        }
    }

    fn task(&mut self, request: &TaskRequest) -> Result<(Isometry3<f64>, u8, u8, Relation), TaskError> {
        request.validate(self.last_task).map_err(TaskError::Message)?;
        self.last_task = Some(request.stamp);
        let instruction = request.instruction().map_err(TaskError::Message)?;
        let table = self.objects.as_ref().ok_or(TaskError::NoFrame)?;
        let target = resolve(table, &instruction.target, "target")?;
        let referent = resolve(table, &instruction.referent, "referent")?;
        let groups = self.perception.model().groups();
        let relation =
            instruction.relations.iter().find(|r| groups.contains(&r.group())).ok_or(TaskError::NoRelation)?;
        let p = self.perception.goal_pose(target, referent, relation).map_err(|_| TaskError::NoGoal)?;
        Ok((finite_pose(&p).ok_or(TaskError::NoGoal)?, target, referent, relation))
    }
}

/// Joint state and goals to joint commands, with the watchdogs.
pub struct ControlSide {
    controller: Controller,
    dt_ns: u64,
    frame_timeout_ns: u64,
    joint_timeout_ns: u64,
    synced: bool,
    last_joint: Option<Stamp>,
    last_joint_ns: u64,
    joint_stale: bool,
    goal: Option<Isometry3<f64>>,
    goal_sequence: u64,
    paused: bool,
    frames_seen: u64,
    status: RuntimeStatus,
    sequence: u64,
    last_status: ControlStatus,
}

impl ControlSide {
    /// A control side; it commands nothing until the first joint state.
    pub fn new(controller: Controller, dt_ns: u64, frame_timeout_ns: u64, joint_timeout_ns: u64) -> ControlSide {
        ControlSide {
            controller,
            dt_ns,
            frame_timeout_ns,
            joint_timeout_ns,
            synced: false,
            last_joint: None,
            last_joint_ns: 0,
            joint_stale: false,
            goal: None,
            goal_sequence: 0,
            paused: false,
            frames_seen: 0,
            status: RuntimeStatus::default(),
            sequence: 0,
            last_status: ControlStatus::Holding,
        }
    }

    /// The cycle period (ns).
    pub fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    /// A joint state at `now_ns`. A new stream (another publisher: a restarted arm or
    /// simulator) re-synchronises the commanded state to the measured one, at rest,
    /// and drops the goal.
    pub fn on_joint_state(
        &mut self,
        link: &Link,
        state: &JointState,
        new_stream: bool,
        now_ns: u64,
    ) -> Result<(), MessageError> {
        let previous = if new_stream || self.joint_stale { None } else { self.last_joint };
        if let Err(e) = state.validate(previous) {
            self.status.faults.bad_joint_states += 1;
            link.fault(FaultCode::BadJointState);
            return Err(e);
        }
        if new_stream || !self.synced {
            self.controller.reset(state.position);
            self.drop_goal(link);
            self.paused = false;
            self.synced = true;
        }
        self.last_joint = Some(state.stamp);
        self.last_joint_ns = now_ns;
        self.joint_stale = false;
        Ok(())
    }

    /// Counts a control cycle that overran its period.
    pub fn note_overrun(&mut self) {
        self.status.control_overruns += 1;
    }

    /// Whether a frame was accepted since the previous cycle; its stamp time if so.
    pub fn new_frame(&mut self, link: &Link) -> Option<u64> {
        let n = link.frames_accepted();
        (n != self.frames_seen).then(|| {
            self.frames_seen = n;
            link.last_frame_stamp_ns()
        })
    }

    /// One control cycle at `now_ns`: `None` until a joint state has been seen.
    pub fn cycle(&mut self, link: &Link, now_ns: u64) -> Option<JointCommand> {
        if !self.synced {
            return None;
        }
        self.status.control_cycles += 1;
        if !self.joint_stale && now_ns.saturating_sub(self.last_joint_ns) > self.joint_timeout_ns {
            // The arm stopped reporting: hold where commanded.
            self.joint_stale = true;
            self.drop_goal(link);
            self.controller.stop();
            self.status.faults.bad_joint_states += 1;
            link.fault(FaultCode::BadJointState);
        }
        let seq = link.goal_sequence.load(Ordering::Acquire);
        if seq != self.goal_sequence {
            self.goal_sequence = seq;
            self.goal = *link.goal.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(g) = self.goal.filter(|_| !self.joint_stale) {
                self.controller.set_goal(g);
                self.paused = false;
            }
        }
        let last_frame = link.last_frame_ns.load(Ordering::Acquire);
        let frames_fresh = last_frame != 0 && now_ns.saturating_sub(last_frame) <= self.frame_timeout_ns;
        if let Some(goal) = self.goal {
            if !frames_fresh && !self.paused && self.controller.has_goal() {
                // Blind: bring the arm to rest and hold until frames return.
                self.paused = true;
                self.controller.stop();
                self.status.faults.frame_timeouts += 1;
                link.fault(FaultCode::FrameTimeout);
            } else if frames_fresh && self.paused {
                self.paused = false;
                self.controller.set_goal(goal);
            }
        }
        let cmd = self.controller.tick();
        if cmd.status != self.last_status {
            match cmd.status {
                ControlStatus::Unreachable | ControlStatus::IkFailed => {
                    self.status.faults.unreachable_goals += 1;
                    link.fault(FaultCode::Unreachable);
                    self.drop_goal(link);
                }
                ControlStatus::TrajectoryFailed => {
                    self.status.faults.trajectory_errors += 1;
                    link.fault(FaultCode::Trajectory);
                    self.drop_goal(link);
                }
                ControlStatus::Reached => self.goal = None,
                _ => {}
            }
            self.last_status = cmd.status;
        }
        if cmd.status == ControlStatus::Reached && cmd.velocity.iter().all(|v| v.abs() < REST_SPEED) {
            // At the goal and at rest: perception may open the gripper.
            link.reached_goal.store(self.goal_sequence, Ordering::Release);
        }
        self.status.mode = if self.goal.is_some() && !self.paused && cmd.status == ControlStatus::Tracking {
            RuntimeMode::Repeating
        } else if self.paused || self.joint_stale || cmd.status != ControlStatus::Holding {
            RuntimeMode::Holding
        } else if frames_fresh {
            RuntimeMode::Explaining
        } else {
            RuntimeMode::Idle
        }
        .code();
        self.sequence += 1;
        // The command is for the end of this cycle.
        let t = now_ns + self.dt_ns;
        Some(JointCommand {
            stamp: Stamp::new(self.sequence, t),
            position: cmd.position,
            velocity: cmd.velocity,
            acceleration: cmd.acceleration,
            gripper: link.gripper.load(Ordering::Acquire),
            reserved: [0; 7],
        })
    }

    /// A fault ends the goal: perception's task learns it by the goal's sequence.
    fn drop_goal(&mut self, link: &Link) {
        self.goal = None;
        link.dropped_goal.store(self.goal_sequence, Ordering::Release);
    }

    /// The status now, both halves' counters included.
    pub fn status(&mut self, link: &Link, now_ns: u64) -> RuntimeStatus {
        let mut s = self.status;
        s.stamp = Stamp::new(self.status.stamp.sequence + 1, now_ns.max(self.status.stamp.timestamp_ns + 1));
        self.status.stamp = s.stamp;
        s.perception_cycles = link.perception_cycles.load(Ordering::Relaxed);
        s.perception_overruns = link.perception_overruns.load(Ordering::Relaxed).min(s.perception_cycles);
        s.faults.rejected_frames = link.rejected_frames.load(Ordering::Relaxed);
        s.faults.rejected_tasks = link.rejected_tasks.load(Ordering::Relaxed);
        s.last_fault = link.last_fault.load(Ordering::Relaxed);
        s.task_outcome = link.task_outcome.load(Ordering::Relaxed);
        s.task_attempts = link.task_attempts.load(Ordering::Relaxed);
        s
    }
}

#[cfg(test)]
mod tests {
    use shared::messages::ObjectEntry;
    use shared::{Colour, Shape};

    use super::*;

    fn table(objects: &[(u8, Colour, Shape)]) -> ObjectTable {
        let mut t = ObjectTable::default();
        for &(id, colour, shape) in objects {
            let a = Attributes { colour: Some(colour), shape: Some(shape), ..Attributes::default() };
            t.push(ObjectEntry::new(id, &a)).unwrap();
        }
        t
    }

    #[test]
    fn a_description_resolves_to_exactly_one_object_in_view() {
        let t = table(&[(1, Colour::Red, Shape::Cube), (2, Colour::Purple, Shape::Cup), (3, Colour::Red, Shape::Cup)]);
        let d = |colour, shape| Attributes { colour, shape, ..Attributes::default() };
        assert_eq!(resolve(&t, &d(Some(Colour::Red), Some(Shape::Cube)), "target"), Ok(1));
        assert_eq!(resolve(&t, &d(Some(Colour::Purple), None), "referent"), Ok(2));
        // Two red objects: ambiguous, refused.
        assert_eq!(
            resolve(&t, &d(Some(Colour::Red), None), "target"),
            Err(TaskError::Ambiguous { role: "target", matches: 2 })
        );
        assert_eq!(
            resolve(&t, &d(Some(Colour::Green), None), "referent"),
            Err(TaskError::Ambiguous { role: "referent", matches: 0 })
        );
    }
}
