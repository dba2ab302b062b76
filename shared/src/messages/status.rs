//! The runtime's status: what it is doing, how many cycles ran and overran, and the
//! faults it has counted.

use super::{Message, MessageError, Stamp};
use crate::vocab_enum::vocab_enum;

vocab_enum! {
    /// What the runtime is doing.
    pub enum RuntimeMode {
        /// Loaded, waiting for frames.
        Idle = "idle",
        /// Explaining what the camera sees.
        Explaining = "explaining",
        /// Repeating a task on the arm.
        Repeating = "repeating",
        /// Holding the arm at rest (after a fault or at a goal).
        Holding = "holding",
        /// Stopped on a fault that needs a restart.
        Fault = "fault",
    }
}

vocab_enum! {
    /// The last fault seen.
    pub enum FaultCode {
        /// None since start.
        None = "none",
        /// No valid frame within the timeout.
        FrameTimeout = "frame-timeout",
        /// A frame failed validation.
        BadFrame = "bad-frame",
        /// Joint state stale or invalid.
        BadJointState = "bad-joint-state",
        /// The goal pose cannot be reached.
        Unreachable = "unreachable",
        /// The trajectory generator refused the target.
        Trajectory = "trajectory",
        /// A task request did not parse or names objects not in view.
        BadTask = "bad-task",
        /// A command the controller made left the command envelope (a limit or a jump).
        Envelope = "envelope",
        /// The measured arm strayed too far from its command.
        FollowingError = "following-error",
        /// The process was asked to stop (SIGINT, SIGTERM): braked to rest.
        Stop = "stop",
        /// An inbound port failed: braked to rest.
        PortLost = "port-lost",
        /// The system allocator was called in steady state (the pool could not serve a
        /// request): the cycle's timing is no longer guaranteed.
        Allocation = "allocation",
    }
}

vocab_enum! {
    /// How the last task request has ended, as the runtime judges it from what it sees.
    pub enum TaskOutcome {
        /// No task requested since start.
        None = "none",
        /// Attempting it (moving, releasing, looking, regrasping).
        Running = "running",
        /// After a release the runtime sees the requested relation hold.
        Holds = "holds",
        /// The attempts are spent and the relation does not hold.
        Failed = "failed",
        /// Stopped by a fault (unreachable goal, trajectory error, lost frames or joints).
        Aborted = "aborted",
    }
}

/// Fault counters since start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C)]
pub struct FaultCounters {
    /// Frame timeouts.
    pub frame_timeouts: u64,
    /// Frames rejected by validation.
    pub rejected_frames: u64,
    /// Joint states rejected or missed.
    pub bad_joint_states: u64,
    /// Goals found unreachable.
    pub unreachable_goals: u64,
    /// Trajectory errors.
    pub trajectory_errors: u64,
    /// Task requests refused.
    pub rejected_tasks: u64,
    /// Times the command envelope braked (any cause).
    pub brakes: u64,
    /// Samples ignored because they came from a publisher that does not own the
    /// service (or a re-synchronisation refused while the arm moved).
    pub ignored_samples: u64,
}

/// Published by the runtime at a fixed rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C)]
pub struct RuntimeStatus {
    /// Sequence and publish time.
    pub stamp: Stamp,
    /// A `RuntimeMode` code.
    pub mode: u8,
    /// A `FaultCode` code.
    pub last_fault: u8,
    /// A [`TaskOutcome`] code for the last task request.
    pub task_outcome: u8,
    /// Attempts made at the last task request (1 + regrasps).
    pub task_attempts: u8,
    /// The `FaultCode` the command envelope has latched (`none`: passing commands).
    pub latched: u8,
    _reserved: [u8; 3],
    /// Perception cycles run.
    pub perception_cycles: u64,
    /// Perception cycles that overran their period.
    pub perception_overruns: u64,
    /// Control cycles run.
    pub control_cycles: u64,
    /// Control cycles that overran their period.
    pub control_overruns: u64,
    /// Fault counters.
    pub faults: FaultCounters,
    /// The process's allocator pool: system-allocator calls since it was armed (reset
    /// at steady state; 0 is healthy), and bytes carved into blocks.
    pub pool_system_calls: u64,
    /// Pool bytes carved into blocks.
    pub pool_carved: u64,
    /// Fingerprint of the configuration the runtime runs (FNV-1a of its TOML; 0:
    /// unknown), so a client can tell whether a file is what the robot runs.
    pub config_fingerprint: u64,
}

impl Default for RuntimeStatus {
    fn default() -> Self {
        RuntimeStatus {
            stamp: Stamp::default(),
            mode: RuntimeMode::Idle.code(),
            last_fault: FaultCode::None.code(),
            task_outcome: TaskOutcome::None.code(),
            task_attempts: 0,
            latched: FaultCode::None.code(),
            _reserved: [0; 3],
            perception_cycles: 0,
            perception_overruns: 0,
            control_cycles: 0,
            control_overruns: 0,
            faults: FaultCounters::default(),
            pool_system_calls: 0,
            pool_carved: 0,
            config_fingerprint: 0,
        }
    }
}

impl RuntimeStatus {
    /// The mode, if the code is valid.
    pub fn mode(&self) -> Option<RuntimeMode> {
        RuntimeMode::from_code(self.mode)
    }

    /// The last fault, if the code is valid.
    pub fn last_fault(&self) -> Option<FaultCode> {
        FaultCode::from_code(self.last_fault)
    }

    /// The fault the command envelope has latched, if the code is valid.
    pub fn latched(&self) -> Option<FaultCode> {
        FaultCode::from_code(self.latched)
    }

    /// The last task's outcome, if the code is valid.
    pub fn task_outcome(&self) -> Option<TaskOutcome> {
        TaskOutcome::from_code(self.task_outcome)
    }
}

impl Message for RuntimeStatus {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        if self.mode().is_none() {
            return Err(MessageError::OutOfRange { field: "mode", index: 0 });
        }
        if self.last_fault().is_none() {
            return Err(MessageError::OutOfRange { field: "last_fault", index: 0 });
        }
        if self.latched().is_none() {
            return Err(MessageError::OutOfRange { field: "latched", index: 0 });
        }
        if self.task_outcome().is_none() {
            return Err(MessageError::OutOfRange { field: "task_outcome", index: 0 });
        }
        if self.perception_overruns > self.perception_cycles {
            return Err(MessageError::Inconsistent { field: "perception_overruns", index: 0 });
        }
        if self.control_overruns > self.control_cycles {
            return Err(MessageError::Inconsistent { field: "control_overruns", index: 0 });
        }
        Ok(())
    }
}
