//! The control half: joint state and the goal perception handed over, to one joint
//! command per cycle (QP IK step and Ruckig in [`Controller`]), under the
//! [`Watchdog`]. [`ControlHalf::process`] is the one cycle both schedules run: lockstep
//! at each joint state's stamp, real time at each tick. Nothing here allocates after
//! construction.

use crate::schedule::events::RtEvent;
use std::sync::atomic::Ordering;

use nalgebra::Isometry3;
use shared::messages::{
    FaultCode, JOINTS, JointCommand, JointState, Message, MessageError, RuntimeMode, RuntimeStatus, Stamp,
};

use crate::arm::control::{ControlStatus, Controller};
use crate::arm::envelope::{Breach, Envelope};
use crate::arm::watchdog::Watchdog;
use crate::bus::link::{Arrival, ControlLink, IpcError, Origin};
use crate::schedule::handoff::Handoff;
use crate::schedule::timings::Timings;

/// Joint speed (rad/s) under which the commanded arm counts as at rest at a goal.
const REST_SPEED: f64 = 1e-3;

/// Joint speed (rad/s) under which the measured arm counts as at rest (the safe-stop
/// definition, `docs/closed-loop.md`).
pub const MEASURED_REST_SPEED: f64 = 1e-4;

/// How far (rad or m) a measured joint may read outside its URDF range (encoder and
/// calibration error) before the state is refused.
const RANGE_MARGIN: f64 = 0.01;

/// A measured position within this distance (rad or m) of the held set point is taken
/// as the arm being there: a re-synchronisation keeps the set point (no jump).
const RESYNC_TOLERANCE: f64 = 1e-3;

/// Joint state and goals to joint commands, with the watchdog and the command envelope.
pub struct ControlHalf {
    controller: Controller,
    envelope: Envelope<JOINTS>,
    dt_ns: u64,
    frame_timeout_ns: u64,
    joint_timeout_ns: u64,
    status_every: u64,
    watchdog: Watchdog,
    last_joint: Option<Stamp>,
    last_joint_ns: u64,
    /// The last accepted joint positions, until the next cycle checks the following error.
    measured: Option<[f64; JOINTS]>,
    measured_at_rest: bool,
    goal: Option<Isometry3<f64>>,
    goal_sequence: u64,
    frames_seen: u64,
    cycles: u64,
    status: RuntimeStatus,
    sequence: u64,
    last_status: ControlStatus,
    trips_seen: u64,
    lost: Option<IpcError>,
    /// The latch the log last heard of.
    logged: Option<Breach>,
    pool_calls_seen: u64,
    /// The allocator health this cycle read (from the link).
    pool: Option<(u64, u64)>,
}

/// What became of a joint state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointUse {
    /// Taken as the arm's state.
    Accepted,
    /// From a publisher that does not own the service while the owner is live:
    /// counted, not used, and (lockstep) no cycle runs on it.
    Ignored,
    /// From another publisher while the owner is quiet, refused as the arm's state
    /// (the arm moves, or the brake runs): counted, but its stamp paces the cycle, so
    /// the brake can run when the owner has gone.
    Paced,
    /// From a new owner: the caller makes it the owner ([`crate::bus::ipc::Inbox::take_over`]).
    TakenOver,
}

impl ControlHalf {
    /// A control half publishing status every `status_every` cycles; it commands
    /// nothing until the first joint state.
    pub fn new(
        controller: Controller,
        dt_ns: u64,
        frame_timeout_ns: u64,
        joint_timeout_ns: u64,
        status_every: u64,
    ) -> ControlHalf {
        let envelope = Envelope::new(controller.config().envelope(controller.arm()));
        ControlHalf {
            controller,
            envelope,
            dt_ns,
            frame_timeout_ns,
            joint_timeout_ns,
            status_every: status_every.max(1),
            watchdog: Watchdog::Unsynced,
            last_joint: None,
            last_joint_ns: 0,
            measured: None,
            measured_at_rest: false,
            goal: None,
            goal_sequence: 0,
            frames_seen: 0,
            cycles: 0,
            status: RuntimeStatus::default(),
            sequence: 0,
            last_status: ControlStatus::Holding,
            trips_seen: 0,
            lost: None,
            logged: None,
            pool_calls_seen: 0,
            pool: None,
        }
    }

    /// The cycle period (ns).
    pub fn dt_ns(&self) -> u64 {
        self.dt_ns
    }

    /// The watchdog's state.
    pub fn watchdog(&self) -> Watchdog {
        self.watchdog
    }

    /// The command envelope.
    pub fn envelope(&self) -> &Envelope<JOINTS> {
        &self.envelope
    }

    /// The controller (fault injection: [`Controller::inject_trajectory_fault`]).
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// Brakes to rest (SIGINT, SIGTERM): the schedule keeps cycling until
    /// [`ControlHalf::braking`] is false.
    pub fn request_stop(&mut self) {
        if self.watchdog.synced() && !self.envelope.at_rest() {
            self.envelope.trip(Breach::Stop);
        }
    }

    /// Whether the envelope's brake is still bringing the arm to rest.
    pub fn braking(&self) -> bool {
        self.envelope.braking()
    }

    /// An inbound port failed: the envelope brakes from the last good command, and
    /// [`ControlHalf::process`] returns `e` once the arm's command is at rest. Only the
    /// first failure counts.
    pub fn port_lost(&mut self, e: IpcError) {
        if self.lost.is_none() {
            self.envelope.trip(Breach::PortLost);
            self.lost = Some(e);
        }
    }

    /// The inbound port failure being braked for, if any.
    pub fn port_error(&self) -> Option<&IpcError> {
        self.lost.as_ref()
    }
}

/// Control cycles after which the run is in steady state (connections made, warm-up
/// allocations freed).
pub const STEADY_AFTER: u64 = 1000;

/// Which joint states a control cycle takes in: the schedule's choice, so the half
/// never asks which schedule it runs under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointIntake {
    /// Only the state the cycle woke on (lockstep: one cycle per joint state; stamps
    /// are the simulated clock's, so no latency is measured against the monotonic one).
    Woken,
    /// Every state queued since the last tick (real time: frame stamps share the
    /// monotonic clock, so frame-to-command latency is measured).
    Queued,
}

impl ControlHalf {
    /// One control cycle at `now_ns`, the same under both schedules: `pending` (the
    /// joint state a lockstep schedule woke on) or, in real time, every joint state
    /// queued, then one step, the status every `status_every` cycles (before the
    /// command, so whoever has the command has that cycle's status too), and the
    /// command (none until the first joint state). A failed inbound port brakes; its
    /// error is returned once the arm is at rest. Returns the cycles run so far.
    pub fn process<L: ControlLink>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        pending: Option<(JointState, Arrival)>,
        now_ns: u64,
        intake: JointIntake,
        timings: &mut Timings,
    ) -> Result<u64, IpcError> {
        if let Some((state, arrival)) = pending
            && self.take_joint_state(handoff, link, &state, arrival, now_ns) == Some(JointUse::Ignored)
        {
            // A stray publisher beside a live owner does not get a cycle of its own: the
            // owner's states pace the lockstep schedule.
            return Ok(self.cycles);
        }
        while intake == JointIntake::Queued && self.lost.is_none() {
            match link.joint_state(now_ns) {
                Ok(Some((state, arrival))) => {
                    self.take_joint_state(handoff, link, &state, arrival, now_ns);
                }
                Ok(None) => break,
                Err(e) => self.port_lost(e),
            }
        }
        self.set_pool_health(link.pool_health(now_ns));
        let cmd = self.step(handoff, now_ns);
        if self.cycles.is_multiple_of(self.status_every) {
            let status = self.status(handoff, now_ns);
            link.status(now_ns, &status)?;
        }
        if let Some(cmd) = cmd {
            link.command(now_ns, &cmd)?;
            if let Some(stamp) = self.new_frame(handoff)
                && intake == JointIntake::Queued
            {
                timings.frame_to_command.push(crate::schedule::clock::monotonic_ns().saturating_sub(stamp));
            }
        }
        match &self.lost {
            Some(e) if !self.envelope.braking() => Err(e.clone()),
            _ => Ok(self.cycles),
        }
    }

    /// Tells the log (through the handoff's event ring: no allocation, no waiting) when
    /// the envelope latches or clears.
    fn report_latch(&mut self, handoff: &Handoff, at_ns: u64) {
        let latched = self.envelope.latched();
        if latched.map(|b| b.code()) != self.logged.map(|b| b.code()) {
            // The brake runs from the last good command: moving unless that was at rest.
            let moving = self.envelope.braking();
            handoff.events.push(match latched {
                Some(b) => RtEvent::Latched { cause: b.code(), at_ns, moving },
                None => RtEvent::Cleared { at_ns },
            });
        }
        self.logged = latched;
    }

    fn take_joint_state<L: ControlLink>(
        &mut self,
        handoff: &Handoff,
        link: &mut L,
        state: &JointState,
        arrival: Arrival,
        now_ns: u64,
    ) -> Option<JointUse> {
        // A rejected state is counted; the cycle still answers (holding, if stale).
        let used = self.on_joint_state(handoff, state, arrival.origin, now_ns, arrival.owner_present).ok();
        if used == Some(JointUse::TakenOver) {
            link.take_over_joints();
        }
        used
    }

    /// A joint state at `now_ns` from `origin`. The owner's states are checked (stamp
    /// order, finite, within the URDF range) and taken; a stranger's are ignored and
    /// counted, unless the owner has gone quiet (past the timeout, or its publisher is
    /// gone: `owner_present`) and the arm is at rest, when the stranger takes over. A
    /// new owner re-synchronises the commanded state to the measured one.
    pub fn on_joint_state(
        &mut self,
        handoff: &Handoff,
        state: &JointState,
        origin: Origin,
        now_ns: u64,
        owner_present: bool,
    ) -> Result<JointUse, MessageError> {
        let owner_quiet = self.watchdog == Watchdog::ArmSilent || !owner_present;
        let taking_over = origin == Origin::Stranger && owner_quiet && !self.envelope.braking();
        if origin == Origin::Stranger && !taking_over {
            self.status.faults.ignored_samples += 1;
            return Ok(if owner_quiet { JointUse::Paced } else { JointUse::Ignored });
        }
        let fresh_stream = origin != Origin::Owner;
        let previous = if fresh_stream || self.watchdog == Watchdog::ArmSilent { None } else { self.last_joint };
        if let Err(e) = state.validate(previous).and_then(|()| self.in_range(state)) {
            self.status.faults.bad_joint_states += 1;
            handoff.fault(FaultCode::BadJointState);
            return Err(e);
        }
        let at_rest = state.velocity.iter().all(|v| v.abs() < MEASURED_REST_SPEED);
        if (fresh_stream || !self.watchdog.synced()) && !self.resync(handoff, &state.position, at_rest) {
            // Refused: a stranger stays a stranger; a first publisher waits for rest.
            self.status.faults.ignored_samples += 1;
            return Ok(JointUse::Paced);
        }
        if self.watchdog == Watchdog::ArmSilent {
            self.watchdog = Watchdog::Live;
        }
        self.measured = Some(state.position);
        handoff.set_measured(&state.position);
        self.measured_at_rest = at_rest;
        self.last_joint = Some(state.stamp);
        self.last_joint_ns = now_ns;
        Ok(if taking_over { JointUse::TakenOver } else { JointUse::Accepted })
    }

    /// Joint positions outside the URDF range (with a margin for calibration) are
    /// refused: no re-synchronisation may move the set point there.
    fn in_range(&self, state: &JointState) -> Result<(), MessageError> {
        let l = self.envelope.limits();
        match (0..JOINTS)
            .find(|&d| state.position[d] < l.lower[d] - RANGE_MARGIN || state.position[d] > l.upper[d] + RANGE_MARGIN)
        {
            Some(index) => Err(MessageError::OutOfRange { field: "position", index }),
            None => Ok(()),
        }
    }

    /// Re-synchronises the commanded state to the measured `q`; refused while either
    /// moves or while the brake runs. Where the arm rests within [`RESYNC_TOLERANCE`]
    /// of the set point the set point stays, so the command stream has no jump.
    fn resync(&mut self, handoff: &Handoff, q: &[f64; JOINTS], measured_at_rest: bool) -> bool {
        if !measured_at_rest || self.envelope.braking() || !self.envelope.at_rest() {
            return false;
        }
        let here = self.envelope.last().map(|[p, _, _]| *p);
        let close = here.is_some_and(|p| (0..JOINTS).all(|d| (p[d] - q[d]).abs() <= RESYNC_TOLERANCE));
        let set_point = if close { here.unwrap_or(*q) } else { *q };
        // A latch whose brake has ended is cleared by the new stream: it re-bases.
        let _ = self.envelope.clear();
        if !self.envelope.rebase(&set_point) {
            return false;
        }
        self.controller.reset(set_point);
        self.drop_goal(handoff);
        self.watchdog = Watchdog::Live;
        true
    }

    /// One counted cycle without the ports: [`ControlHalf::cycle`], then the cycle
    /// count and, in steady state, the allocator pool's health.
    pub fn step(&mut self, handoff: &Handoff, now_ns: u64) -> Option<JointCommand> {
        let cmd = self.cycle(handoff, now_ns);
        self.cycles += 1;
        self.watch_pool(handoff);
        self.report_latch(handoff, now_ns);
        cmd
    }

    /// In steady state any system-allocator call is a fault (reported, not braked on:
    /// the arm is still commanded within its limits, but the cycle's timing is not
    /// guaranteed any more).
    fn watch_pool(&mut self, handoff: &Handoff) {
        if self.cycles <= STEADY_AFTER {
            return;
        }
        if let Some((calls, _)) = self.pool
            && calls > self.pool_calls_seen
        {
            self.pool_calls_seen = calls;
            handoff.fault(FaultCode::Allocation);
        }
    }

    /// The allocator health the next [`ControlHalf::step`] judges and reports
    /// ([`ControlHalf::process`] takes it from its link; a caller driving `step` itself
    /// gives it here, e.g. [`crate::pool_reading`]).
    pub fn set_pool_health(&mut self, health: Option<(u64, u64)>) {
        self.pool = health;
    }

    /// Counts a control cycle that overran its period.
    pub fn note_overrun(&mut self) {
        self.status.control_overruns += 1;
    }

    /// Whether a frame was accepted since the previous call; its stamp time if so.
    pub fn new_frame(&mut self, handoff: &Handoff) -> Option<u64> {
        let n = handoff.frames_accepted();
        (n != self.frames_seen).then(|| {
            self.frames_seen = n;
            handoff.last_frame_stamp_ns()
        })
    }

    /// One step at `now_ns`: `None` until a joint state has been seen (or when a fault
    /// latched before any command: nothing to brake from).
    pub fn cycle(&mut self, handoff: &Handoff, now_ns: u64) -> Option<JointCommand> {
        if !self.watchdog.synced() {
            return None;
        }
        self.status.control_cycles += 1;
        self.watch_joints(now_ns);
        if self.watchdog == Watchdog::Live && self.envelope.latched() == Some(Breach::ArmSilent) {
            self.resume_if_clear();
        }
        self.take_goal(handoff);
        let frames_fresh = self.watch_frames(handoff, now_ns);
        if let Some(m) = self.measured.take() {
            self.envelope.follow(&m);
        }
        let cmd = if self.envelope.latched().is_none() { Some(self.controller.tick()) } else { None };
        if let Some(c) = &cmd {
            self.on_status(handoff, c.status);
        }
        let [p, v, a] = match &cmd {
            Some(c) => [c.position, c.velocity, c.acceleration],
            None => *self.envelope.last()?,
        };
        let out = self.envelope.pass(&p, &v, &a);
        self.on_trips(handoff);
        let [p, v, a] = out?;
        if let Some(c) = cmd.filter(|c| c.status == ControlStatus::Reached && self.envelope.latched().is_none())
            && c.velocity.iter().all(|v| v.abs() < REST_SPEED)
        {
            // At the goal and at rest: perception may open the gripper.
            handoff.reached_goal.store(self.goal_sequence, Ordering::Release);
        }
        self.status.mode = self.mode(cmd.map(|c| c.status), frames_fresh).code();
        self.status.latched = self.envelope.latched().map_or(FaultCode::None, |b| b.code()).code();
        self.sequence += 1;
        // The command is for the end of this cycle.
        Some(JointCommand {
            stamp: Stamp::new(self.sequence, now_ns.saturating_add(self.dt_ns)),
            position: p,
            velocity: v,
            acceleration: a,
            gripper: handoff.gripper.load(Ordering::Acquire),
            reserved: [0; 7],
        })
    }

    /// A new trip of the envelope: counted, reported, the goal dropped.
    fn on_trips(&mut self, handoff: &Handoff) {
        let trips = self.envelope.trips();
        if trips == self.trips_seen {
            return;
        }
        self.trips_seen = trips;
        if let Some(b) = self.envelope.latched() {
            self.status.faults.brakes += 1;
            handoff.fault(b.code());
            // Frames that return resume the goal (Blind); every other cause ends it.
            if b != Breach::FrameTimeout {
                self.drop_goal(handoff);
            }
        }
    }

    /// The arm stopped reporting: brake and hold where commanded.
    fn watch_joints(&mut self, now_ns: u64) {
        if self.watchdog != Watchdog::ArmSilent && now_ns.saturating_sub(self.last_joint_ns) > self.joint_timeout_ns {
            self.watchdog = Watchdog::ArmSilent;
            self.envelope.trip(Breach::ArmSilent);
            self.status.faults.bad_joint_states += 1;
        }
    }

    /// A goal perception handed over since the last cycle. A latched fault is cleared
    /// by a new goal once the brake has ended; during the brake the goal is refused.
    fn take_goal(&mut self, handoff: &Handoff) {
        let seq = handoff.goal_sequence.load(Ordering::Acquire);
        if seq == self.goal_sequence {
            return;
        }
        self.goal_sequence = seq;
        self.goal = handoff.goal();
        if self.envelope.latched().is_some() {
            match self.envelope.clear() {
                Some(rest) if self.watchdog == Watchdog::Live => self.controller.reset(rest),
                _ => {
                    self.drop_goal(handoff);
                    return;
                }
            }
        }
        if let Some(g) = self.goal.filter(|_| self.watchdog != Watchdog::ArmSilent) {
            self.controller.set_goal(g);
            self.watchdog = Watchdog::Live;
        }
    }

    /// Blind: brakes the arm to rest and holds until frames return; then the goal
    /// resumes from where the brake ended. Returns whether frames are fresh: the last
    /// valid frame was captured within the timeout of `now_ns`.
    fn watch_frames(&mut self, handoff: &Handoff, now_ns: u64) -> bool {
        let captured = handoff.last_frame_ns.load(Ordering::Acquire);
        let fresh = captured != 0 && now_ns.saturating_sub(captured) <= self.frame_timeout_ns;
        if let Some(goal) = self.goal {
            if !fresh && self.watchdog == Watchdog::Live && self.controller.has_goal() {
                self.watchdog = Watchdog::Blind;
                self.envelope.trip(Breach::FrameTimeout);
                self.status.faults.frame_timeouts += 1;
            } else if fresh && self.watchdog == Watchdog::Blind && self.resume_if_clear() {
                self.watchdog = Watchdog::Live;
                self.controller.set_goal(goal);
            }
        }
        fresh
    }

    /// After a watchdog's brake: once the brake has ended, the measured arm is at rest
    /// (a safe stop, not only a commanded one) and the cause clears itself, the latch
    /// clears and the controller restarts from where the arm rests. Returns whether
    /// nothing is latched now.
    fn resume_if_clear(&mut self) -> bool {
        match self.envelope.latched() {
            None => true,
            Some(b) if b.clears_itself() && !self.envelope.braking() && self.measured_at_rest => {
                if let Some(rest) = self.envelope.clear() {
                    self.controller.reset(rest);
                }
                true
            }
            Some(_) => false,
        }
    }

    /// Counts a change of the controller's status; a failed goal is dropped.
    fn on_status(&mut self, handoff: &Handoff, status: ControlStatus) {
        if status == self.last_status {
            return;
        }
        match status {
            ControlStatus::Unreachable | ControlStatus::IkFailed => {
                self.status.faults.unreachable_goals += 1;
                handoff.fault(FaultCode::Unreachable);
                self.drop_goal(handoff);
            }
            ControlStatus::TrajectoryFailed => {
                self.status.faults.trajectory_errors += 1;
                self.envelope.trip(Breach::Trajectory);
            }
            ControlStatus::Reached => self.goal = None,
            _ => {}
        }
        self.last_status = status;
    }

    fn mode(&self, status: Option<ControlStatus>, frames_fresh: bool) -> RuntimeMode {
        let Some(status) = status.filter(|_| self.envelope.latched().is_none()) else { return RuntimeMode::Holding };
        if self.goal.is_some() && self.watchdog == Watchdog::Live && status == ControlStatus::Tracking {
            RuntimeMode::Repeating
        } else if self.watchdog.holding() || status != ControlStatus::Holding {
            RuntimeMode::Holding
        } else if frames_fresh {
            RuntimeMode::Explaining
        } else {
            RuntimeMode::Idle
        }
    }

    /// A fault ends the goal: perception's task learns it by the goal's sequence.
    fn drop_goal(&mut self, handoff: &Handoff) {
        self.goal = None;
        handoff.dropped_goal.store(self.goal_sequence, Ordering::Release);
    }

    /// Every status from now on carries `fingerprint` ([`crate::config::Config::fingerprint`]).
    pub fn set_config_fingerprint(&mut self, fingerprint: u64) {
        self.status.config_fingerprint = fingerprint;
    }

    /// The status now, both halves' counters included.
    pub fn status(&mut self, handoff: &Handoff, now_ns: u64) -> RuntimeStatus {
        let mut s = self.status;
        s.stamp = Stamp::new(
            self.status.stamp.sequence.saturating_add(1),
            now_ns.max(self.status.stamp.timestamp_ns.saturating_add(1)),
        );
        self.status.stamp = s.stamp;
        s.perception_cycles = handoff.perception_cycles.load(Ordering::Relaxed);
        s.perception_overruns = handoff.perception_overruns.load(Ordering::Relaxed).min(s.perception_cycles);
        s.faults.rejected_frames = handoff.rejected_frames.load(Ordering::Relaxed);
        s.faults.rejected_tasks = handoff.rejected_tasks.load(Ordering::Relaxed);
        s.faults.ignored_samples += handoff.ignored_samples.load(Ordering::Relaxed);
        s.last_fault = handoff.last_fault.load(Ordering::Relaxed);
        s.task_outcome = handoff.task_outcome.load(Ordering::Relaxed);
        s.task_attempts = handoff.task_attempts.load(Ordering::Relaxed);
        if let Some((calls, carved)) = self.pool {
            s.pool_system_calls = calls;
            s.pool_carved = carved;
        }
        s
    }
}
