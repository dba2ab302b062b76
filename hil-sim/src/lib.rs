//! The simulated world and robot: everything the controller meets outside itself,
//! and the main job that puts them together.
//!
//! | concept | where |
//! |---|---|
//! | a scene's objects, their geometry and exact ray casting | [`Scene`], [`SceneObject`], [`Geometry`], [`placed`], [`Prepared`] |
//! | the RGB-D and instance camera | [`Camera`], [`Renderer`], [`render_scene`], [`SensorNoise`] |
//! | BlocksWorld scene generation | [`Placement`] |
//! | the relation labeller | [`Labeller`], [`LabelConfig`] |
//! | the BlocksWorld dataset; demonstrations (natural, scripted or from a scripts file) with their ground truth | [`write_blocksworld`], [`write_set`], [`SetOptions`], [`Style`], [`natural_chained`], [`parse_scripts`], [`DemoSpec`] |
//! | the simulated arm and its limit checker | [`SimArm`], [`LimitChecker`] |
//! | the fault campaign (`hil-sim faults`) | [`run_fault_campaign`], [`FaultOutcome`] |
//! | the soak (`hil-sim soak`) | [`run_soak`], [`SoakReport`] |
//! | the world over iceoryx2 in lockstep; trials of a task | [`Hil`], [`RuntimeThread`], [`trial_setup`], [`run_trials`], [`RepeatSummary`] |
//! | the world over iceoryx2 in real time | [`run_realtime_world`] |
//! | the main job (`hil-sim demo`) | [`run_main_job`] |
//! | a segmenter scored against the truth of rendered demos (`hil-sim detect`) | [`score_set`], [`DetectionReport`] |
//! | looking at data: reports, PNG strips | [`inspect()`], [`render_demo`] |
//! | why a tool stopped, with its cause | [`SimError`] |
//!
//! Modules are private; what a user of the simulator needs is re-exported here.
//!
//! The labeller says what holds between two objects:
//!
//! ```
//! use hil_sim::{LabelConfig, Labeller};
//! use hil_sim::{Domain, placed};
//! use shared::{Colour, ConceptGroup, Material, Relation, Shape, Size};
//! let labeller = Labeller::new(&LabelConfig::default(), Domain::BlocksWorld);
//! let object = |id, shape, x, y| {
//!     placed(Domain::BlocksWorld, id, shape, Colour::Red, Size::Large, Material::Rubber, x, y)
//! };
//! let (cube, sphere) = (object(1, Shape::Cube, 0.0, 0.0), object(2, Shape::Sphere, 0.0, 3.5));
//! assert_eq!(labeller.group(ConceptGroup::FarClose, &sphere, &cube), Some(Relation::Far));
//! assert_eq!(labeller.group(ConceptGroup::OutIn, &sphere, &cube), None, "a cube is no container");
//! ```
#![forbid(unsafe_code)]
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

mod arm_sim;
mod camera;
mod closed_loop;
mod dataset;
mod demos;
mod description;
mod detection;
mod error;
mod faults;
mod hil;
mod hull;
mod image_io;
mod inspect;
mod labeller;
mod main_job;
mod natural;
mod natural_repetitive;
mod placement;
mod random;
mod realtime_world;
mod renderer;
mod repeat;
mod robot_body;
mod scene;
mod script;
mod script_file;
mod sensor_noise;
mod shapes;
mod soak;

pub use arm_sim::{LimitChecker, LimitKind, SimArm, Violation};
pub use camera::{Camera, V3};
pub use closed_loop::{
    RuntimeThread, TrialSetup, lockstep_config, recorder, repeat_over_ipc, run_trials, runtime_mode, trial_setup,
};
pub use dataset::{DatasetSummary, PAPER_UNKNOWN, write_blocksworld};
pub use demos::{DemosError, ROBOT_TRAIN, SetOptions, Style, natural_chained, write_set};
pub use detection::{
    DetectionReport, DetectionScore, END_FRAMES, LiveDetection, MATCH_IOU, score_demos, score_set, truth_ids_of_tracks,
};
pub use error::{ModelFault, SimError};
pub use faults::{Counted, FaultOutcome, run_fault_campaign};
pub use hil::{FrameFault, Hil, HilError, JointFault};
pub use inspect::{inspect, render_demo};
pub use labeller::{DEFAULT_LABEL_CONFIG, LabelConfig, Labeller, Thresholds};
pub use main_job::{MainJobOptions, SHIPPED_ROBOT_MODEL, run_main_job, status_json};
pub use placement::Placement;
pub use random::Rng;
pub use realtime_world::{RealTimeReport, realtime_setups, run_realtime_world};
pub use renderer::{Light, Renderer, render_scene};
pub use repeat::{MODEL_GROUPS, MODEL_SIDE, RepeatSummary, TaskRates, Trial, load_model};
pub use robot_body::{BodyPart, finger_gap, robot_parts};
pub use scene::{Dims, Domain, Geometry, Scene, SceneObject, placed};
pub use script_file::{
    DemoJson, DemoSpec, MAX_FRAMES, MAX_OBJECTS, MAX_SEGMENTS, ObjectJson, ScriptError, ScriptFile, SegmentJson,
    TimingJson, load as load_scripts, parse as parse_scripts, to_json as script_json,
};
pub use sensor_noise::SensorNoise;
pub use shapes::{Hit, Origin, Prepared};
pub use soak::{Minute, SoakReport, run_soak};
