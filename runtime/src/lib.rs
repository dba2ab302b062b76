//! The robot-PC process around the perception core ([`runtime_core`]: its items are
//! imported from there, not re-exported): configuration, iceoryx2 services, the two
//! halves and the two schedules that run them, the control cycle, real-time setup and the allocator pool. Nothing on the
//! cycles allocates after start-up.
//!
//! | concept | where |
//! |---|---|
//! | kernels, model forward, input, explanation, essence, perception cycle, locate | `runtime_core` |
//! | the perception half: frames to explanations, tasks to goals and attempts | [`PerceptionHalf`], [`Attempts`] |
//! | the robot's body for the self-filter: URDF capsules at the measured joints, the fingers or the closed jaw | [`BodyModel`] |
//! | the control half: joint state and goal to a command (QP IK + Ruckig), under the watchdog | [`ControlHalf`], [`Controller`], [`Watchdog`] |
//! | the last gate before the command port, and the solver-free brake it falls back on | [`Envelope`], [`Breach`], [`Brake`], [`worst_stop_time`] |
//! | what the halves hand each other (lock-free) | [`Handoff`] |
//! | faults a campaign injects into a running runtime | [`FaultInjection`] |
//! | the two schedules (lockstep, real time) over iceoryx2 | [`driver`], [`ipc`] |
//! | what a half takes in and sends out, apart from how (the bus, a recording, a replay) | [`PerceptionLink`], [`ControlLink`], [`Arrival`] |
//! | recording (MCAP) and the live view (Foxglove WebSocket) off the cycles | [`Recorder`], [`Recorded`], [`RecordRing`] |
//! | a lockstep recording replayed bit for bit | [`replay`] |
//! | absolute deadlines; what a run measured | [`Ticker`], [`Timings`] |
//! | configuration (TOML) | [`config`] |
//! | real-time hygiene (SCHED_FIFO, affinity, locked memory); the monotonic clock | [`lock_memory`], [`monotonic_ns`] |
//! | the global allocator that makes the steady state allocation-free | [`PoolAllocator`] |
//!
//! Four modules are namespaces (`config`: the TOML's sections; `driver`: the
//! schedules; `ipc`: the services; `replay`: reading a recording back); the rest are private, their items re-exported here.
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

mod arm;
mod bus;
pub mod config;
mod config_doc;
mod perception;
mod record;
mod schedule;

pub use arm::brake::{Brake, JointBrake, worst_stop_time};
pub use arm::control::{Command, ControlConfig, ControlStatus, Controller, position_limits};
pub use arm::control_half::{ControlHalf, JointIntake, JointUse, MEASURED_REST_SPEED, STEADY_AFTER};
pub use arm::envelope::{Breach, Envelope, EnvelopeLimits};
pub use arm::watchdog::Watchdog;
pub use bus::ipc;
pub use bus::link::{Arrival, ControlLink, INJECT_JOINT_PORT, INJECT_TRAJECTORY, IpcError, Origin, PerceptionLink};
pub use perception::attempt::{Action, Attempts, Budget, Next, Phase, Task};
pub use perception::body_model::{BODY_PARTS, BodyModel, OPEN_GAP};
pub use perception::perception_half::{
    FUTURE_SKEW_NS, FrameIntake, OBJECTS, PLAN_STEPS, PerceptionHalf, RuntimePerception, TaskError,
};
pub use record::record_ring::RecordRing;
pub use record::record_tap::RecordTap;
pub use record::recorded::Recorded;
#[cfg(feature = "record")]
pub use record::recorder::{
    CYCLE_SLOTS, FRAME_SLOTS, RecordError, RecordOptions, RecordReport, Recorder, replay_metadata,
};
#[cfg(feature = "record")]
pub use record::replay;
pub use schedule::clock::{monotonic_ns, sleep_until};
pub use schedule::driver;
pub use schedule::events::{EVENTS, EventRing, RtEvent};
pub use schedule::handoff::Handoff;
pub use schedule::injection::FaultInjection;
pub use schedule::pool::{PoolAllocator, PoolHealth, off_cycle, pool_reading, report_pool};
pub use schedule::realtime_setup::{Applied, lock_memory, pin, set_fifo};
pub use schedule::ticker::{Tick, Ticker};
pub use schedule::timings::{DIGITS, LONGEST_NS, Series, Summary, Timings};
