//! The simulated robot around the world (crate `world`): the simulated arm and its
//! limit checker, the world and arm over iceoryx2 in lockstep and in real time, trials of
//! the robot tasks, the fault campaign, the soak, and the main job that puts them
//! together.
//!
//! | concept | where |
//! |---|---|
//! | the simulated arm and its limit checker | [`SimArm`], [`LimitChecker`] |
//! | the robot model the simulator runs; the arm placed by IK for demos | [`load_model`], [`MODEL_SIDE`]; [`IkArm`], [`arm_joints`] |
//! | a rendered image as the runtime's camera message | [`fill_frame`], [`copy_image`] |
//! | the fault campaign (`hil-sim faults`) | [`run_fault_campaign`], [`FaultOutcome`] |
//! | the soak (`hil-sim soak`) | [`run_soak`], [`SoakReport`] |
//! | the world over iceoryx2 in lockstep; trials of a task and their rates | [`Hil`], [`RuntimeThread`], [`trial_setup`], [`run_trials`], [`Trial`], [`RepeatSummary`] |
//! | the world over iceoryx2 in real time | [`run_realtime_world`] |
//! | the main job (`hil-sim demo`) | [`run_main_job`] |
//! | a segmenter scored against the truth of rendered demos (`hil-sim detect`) | [`score_set`], [`DetectionReport`] |
//! | why a tool stopped, with its cause | [`SimError`], [`ModelError`] |
//!
//! Modules are private; what a user of the simulator needs is re-exported here. The
//! world's own items are the `world` crate's, not re-exported.
#![forbid(unsafe_code)]
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

mod arm_sim;
mod camera_frame;
mod closed_loop;
mod detection;
mod error;
mod faults;
mod hil;
mod ik_arm;
mod main_job;
mod realtime_world;
mod robot_model;
mod soak;
mod trial;

pub use arm_sim::{LimitChecker, LimitKind, SimArm, Violation};
pub use camera_frame::{copy_image, fill_frame};
pub use closed_loop::{
    RuntimeThread, TrialSetup, lockstep_config, recorder, repeat_over_ipc, run_trials, runtime_mode, trial_setup,
};
pub use detection::{
    DetectionReport, DetectionScore, END_FRAMES, LiveDetection, MATCH_IOU, score_demos, score_set, truth_ids_of_tracks,
};
pub use error::SimError;
pub use faults::{Counted, FaultOutcome, run_fault_campaign};
pub use hil::{FrameFault, Hil, HilError, JointFault};
pub use ik_arm::{IkArm, Q_NOMINAL, arm_joints};
pub use main_job::{MainJobOptions, run_main_job, status_json};
pub use realtime_world::{RealTimeReport, realtime_setups, run_realtime_world};
pub use robot_model::{
    MODEL_GROUPS, MODEL_SIDE, ModelError, ModelFault, SHIPPED_ROBOT_MODEL, load_model, shipped_robot_model,
};
pub use soak::{Minute, SoakReport, run_soak};
pub use trial::{RepeatSummary, TaskRates, Trial};
