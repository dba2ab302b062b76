//! The control half: joint state and the goal perception handed over, to one joint
//! command per cycle (QP IK step and Ruckig in [`Controller`]), under the
//! [`Watchdog`]. [`ControlHalf::process`] is the one cycle both schedules run: lockstep
//! at each joint state's stamp, real time at each tick. Nothing here allocates after
//! construction.

use std::sync::atomic::Ordering;

use nalgebra::Isometry3;
use shared::messages::{FaultCode, JointCommand, JointState, Message, MessageError, RuntimeMode, RuntimeStatus, Stamp};

use crate::config::ClockMode;
use crate::control::{ControlStatus, Controller};
use crate::handoff::Handoff;
use crate::ipc::{ControlPorts, IpcError, Received, send};
use crate::timings::Timings;
use crate::watchdog::Watchdog;

/// Joint speed (rad/s) under which the commanded arm counts as at rest at a goal.
const REST_SPEED: f64 = 1e-3;

/// Joint state and goals to joint commands, with the watchdog.
pub struct ControlHalf {
    controller: Controller,
    dt_ns: u64,
    frame_timeout_ns: u64,
    joint_timeout_ns: u64,
    status_every: u64,
    watchdog: Watchdog,
    last_joint: Option<Stamp>,
    last_joint_ns: u64,
    goal: Option<Isometry3<f64>>,
    goal_sequence: u64,
    frames_seen: u64,
    cycles: u64,
    status: RuntimeStatus,
    sequence: u64,
    last_status: ControlStatus,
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
        ControlHalf {
            controller,
            dt_ns,
            frame_timeout_ns,
            joint_timeout_ns,
            status_every: status_every.max(1),
            watchdog: Watchdog::Unsynced,
            last_joint: None,
            last_joint_ns: 0,
            goal: None,
            goal_sequence: 0,
            frames_seen: 0,
            cycles: 0,
            status: RuntimeStatus::default(),
            sequence: 0,
            last_status: ControlStatus::Holding,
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

    /// One control cycle at `now_ns`, the same under both schedules: `pending` (the
    /// joint state a lockstep schedule woke on) or, in real time, every joint state
    /// queued, then one
    /// step, the status every `status_every` cycles (before the command, so whoever has
    /// the command has that cycle's status too), and the command (none until the first
    /// joint state). Returns the cycles run so far.
    pub fn process(
        &mut self,
        handoff: &Handoff,
        ports: &mut ControlPorts,
        pending: Option<(Received<JointState>, bool)>,
        now_ns: u64,
        mode: ClockMode,
        timings: &mut Timings,
    ) -> Result<u64, IpcError> {
        if let Some((state, new)) = pending {
            // A rejected state is counted; the cycle still answers (holding, if stale).
            let _ = self.on_joint_state(handoff, &state, new, now_ns);
        }
        // Lockstep is one cycle per joint state (the one it woke on); real time takes
        // every state that arrived since the last tick.
        while mode == ClockMode::RealTime
            && let Some((state, new)) = ports.joints.receive()?
        {
            let _ = self.on_joint_state(handoff, &state, new, now_ns);
        }
        let cmd = self.cycle(handoff, now_ns);
        self.cycles += 1;
        if self.cycles.is_multiple_of(self.status_every) {
            send(&ports.status, &self.status(handoff, now_ns))?;
        }
        if let Some(cmd) = cmd {
            send(&ports.commands, &cmd)?;
            if let Some(stamp) = self.new_frame(handoff)
                && mode == ClockMode::RealTime
            {
                // Only in real time do the frame stamps share this clock.
                timings.frame_to_command.push(crate::clock::monotonic_ns().saturating_sub(stamp));
            }
        }
        Ok(self.cycles)
    }

    /// A joint state at `now_ns`. A new stream (another publisher: a restarted arm or
    /// simulator) re-synchronises the commanded state to the measured one, at rest,
    /// and drops the goal.
    pub fn on_joint_state(
        &mut self,
        handoff: &Handoff,
        state: &JointState,
        new_stream: bool,
        now_ns: u64,
    ) -> Result<(), MessageError> {
        let previous = if new_stream || self.watchdog == Watchdog::ArmSilent { None } else { self.last_joint };
        if let Err(e) = state.validate(previous) {
            self.status.faults.bad_joint_states += 1;
            handoff.fault(FaultCode::BadJointState);
            return Err(e);
        }
        if new_stream || !self.watchdog.synced() {
            self.controller.reset(state.position);
            self.drop_goal(handoff);
            self.watchdog = Watchdog::Live;
        } else if self.watchdog == Watchdog::ArmSilent {
            self.watchdog = Watchdog::Live;
        }
        self.last_joint = Some(state.stamp);
        self.last_joint_ns = now_ns;
        Ok(())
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

    /// One step at `now_ns`: `None` until a joint state has been seen.
    pub fn cycle(&mut self, handoff: &Handoff, now_ns: u64) -> Option<JointCommand> {
        if !self.watchdog.synced() {
            return None;
        }
        self.status.control_cycles += 1;
        self.watch_joints(handoff, now_ns);
        self.take_goal(handoff);
        let frames_fresh = self.watch_frames(handoff, now_ns);
        let cmd = self.controller.tick();
        self.on_status(handoff, cmd.status);
        if cmd.status == ControlStatus::Reached && cmd.velocity.iter().all(|v| v.abs() < REST_SPEED) {
            // At the goal and at rest: perception may open the gripper.
            handoff.reached_goal.store(self.goal_sequence, Ordering::Release);
        }
        self.status.mode = self.mode(cmd.status, frames_fresh).code();
        self.sequence += 1;
        // The command is for the end of this cycle.
        Some(JointCommand {
            stamp: Stamp::new(self.sequence, now_ns + self.dt_ns),
            position: cmd.position,
            velocity: cmd.velocity,
            acceleration: cmd.acceleration,
            gripper: handoff.gripper.load(Ordering::Acquire),
            reserved: [0; 7],
        })
    }

    /// The arm stopped reporting: hold where commanded.
    fn watch_joints(&mut self, handoff: &Handoff, now_ns: u64) {
        if self.watchdog != Watchdog::ArmSilent && now_ns.saturating_sub(self.last_joint_ns) > self.joint_timeout_ns {
            self.watchdog = Watchdog::ArmSilent;
            self.drop_goal(handoff);
            self.controller.stop();
            self.status.faults.bad_joint_states += 1;
            handoff.fault(FaultCode::BadJointState);
        }
    }

    /// A goal perception handed over since the last cycle.
    fn take_goal(&mut self, handoff: &Handoff) {
        let seq = handoff.goal_sequence.load(Ordering::Acquire);
        if seq == self.goal_sequence {
            return;
        }
        self.goal_sequence = seq;
        self.goal = handoff.goal();
        if let Some(g) = self.goal.filter(|_| self.watchdog != Watchdog::ArmSilent) {
            self.controller.set_goal(g);
            self.watchdog = Watchdog::Live;
        }
    }

    /// Blind: brings the arm to rest and holds until frames return. Returns whether
    /// frames are fresh.
    fn watch_frames(&mut self, handoff: &Handoff, now_ns: u64) -> bool {
        let last_frame = handoff.last_frame_ns.load(Ordering::Acquire);
        let fresh = last_frame != 0 && now_ns.saturating_sub(last_frame) <= self.frame_timeout_ns;
        if let Some(goal) = self.goal {
            if !fresh && self.watchdog == Watchdog::Live && self.controller.has_goal() {
                self.watchdog = Watchdog::Blind;
                self.controller.stop();
                self.status.faults.frame_timeouts += 1;
                handoff.fault(FaultCode::FrameTimeout);
            } else if fresh && self.watchdog == Watchdog::Blind {
                self.watchdog = Watchdog::Live;
                self.controller.set_goal(goal);
            }
        }
        fresh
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
                handoff.fault(FaultCode::Trajectory);
                self.drop_goal(handoff);
            }
            ControlStatus::Reached => self.goal = None,
            _ => {}
        }
        self.last_status = status;
    }

    fn mode(&self, status: ControlStatus, frames_fresh: bool) -> RuntimeMode {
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

    /// The status now, both halves' counters included.
    pub fn status(&mut self, handoff: &Handoff, now_ns: u64) -> RuntimeStatus {
        let mut s = self.status;
        s.stamp = Stamp::new(self.status.stamp.sequence + 1, now_ns.max(self.status.stamp.timestamp_ns + 1));
        self.status.stamp = s.stamp;
        s.perception_cycles = handoff.perception_cycles.load(Ordering::Relaxed);
        s.perception_overruns = handoff.perception_overruns.load(Ordering::Relaxed).min(s.perception_cycles);
        s.faults.rejected_frames = handoff.rejected_frames.load(Ordering::Relaxed);
        s.faults.rejected_tasks = handoff.rejected_tasks.load(Ordering::Relaxed);
        s.last_fault = handoff.last_fault.load(Ordering::Relaxed);
        s.task_outcome = handoff.task_outcome.load(Ordering::Relaxed);
        s.task_attempts = handoff.task_attempts.load(Ordering::Relaxed);
        s
    }
}
