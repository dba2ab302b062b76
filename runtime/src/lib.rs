//! The robot-PC process around the perception core ([`runtime_core`], re-exported
//! here): configuration, iceoryx2 services, the two halves and the two schedules that
//! run them, the control cycle, real-time setup and the allocator pool. Nothing on the
//! cycles allocates after start-up.
//!
//! | concept | where |
//! |---|---|
//! | kernels, model forward, input, explanation, essence, perception cycle, locate | [`Isa`], [`Model`], [`fill_input`], [`Explainer`], [`essence()`], [`Perception`], [`CameraPose`] (from `runtime_core`) |
//! | the perception half: frames to explanations, tasks to goals and attempts | [`perception_half`], [`attempt`] |
//! | the control half: joint state and goal to a command (QP IK + Ruckig), under the watchdog | [`control_half`], [`control`], [`watchdog`] |
//! | what the halves hand each other (lock-free) | [`handoff`] |
//! | the two schedules (lockstep, real time) over iceoryx2 | [`driver`], [`ipc`] |
//! | absolute deadlines; what a run measured | [`ticker`], [`timings`] |
//! | configuration (TOML) | [`config`] |
//! | real-time hygiene (SCHED_FIFO, affinity, locked memory); the monotonic clock | [`realtime_setup`], [`clock`] |
//! | the global allocator that makes the steady state allocation-free | [`pool`] |

pub mod attempt;
pub mod clock;
pub mod config;
pub mod control;
pub mod control_half;
pub mod driver;
pub mod handoff;
pub mod ipc;
pub mod perception_half;
pub mod pool;
pub mod realtime_setup;
pub mod ticker;
pub mod timings;
pub mod watchdog;

pub use runtime_core::{
    CameraPose, CapacityError, CycleError, Explainer, GoalError, Isa, LoadError, Model, PairState, Perception, Rules,
    Segment, Step, StepKey, conv_out_side, conv3x3_s2_relu, dense, edit_fraction, essence, fill_input, max_depth,
};
