//! The simulated world the controller meets outside itself: scenes and their objects,
//! the RGB-D and instance camera with its noise, the relation labeller (the one
//! definition of every relation, for training labels and ground truth alike), the
//! BlocksWorld dataset, and demonstrations (natural, scripted or from a scripts file)
//! with their ground truth. No IPC, no control loop: those are `hil-sim`'s.
//!
//! | concept | where |
//! |---|---|
//! | a scene's objects, their geometry and exact ray casting | [`Scene`], [`SceneObject`], [`Geometry`], [`placed`], [`Prepared`] |
//! | the RGB-D and instance camera | [`Camera`], [`Renderer`], [`render_scene`], [`SensorNoise`] |
//! | the arm in view: its parts, and the poser that places it for a demo | [`BodyPart`], [`robot_parts`], [`ArmPoser`] |
//! | an object in the gripper: holding pose, carried, dropped on release | [`holding_pose`], [`carry`], [`settle`] |
//! | BlocksWorld scene generation | [`Placement`] |
//! | the relation labeller | [`Labeller`], [`LabelConfig`] |
//! | the BlocksWorld dataset | [`write_blocksworld`], [`DatasetSummary`] |
//! | demonstrations (natural, scripted or from a scripts file) with their ground truth | [`write_set`], [`SetOptions`], [`Style`], [`natural_chained`], [`parse_scripts`], [`DemoSpec`] |
//! | looking at data: reports, PNG strips | [`inspect()`], [`render_demo`] |
//! | why making or reading data stopped | [`WorldError`], [`DemosError`], [`ScriptError`] |
//!
//! Modules are private; their items are re-exported here.
//!
//! The labeller says what holds between two objects:
//!
//! ```
//! use world::{Domain, LabelConfig, Labeller, placed};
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

mod demonstration;
mod error;
mod geometry;
mod labels;
mod sensing;

pub use demonstration::demos::{
    DemosError, ROBOT_TRAIN, SetOptions, Style, demo_count, natural_chained, record_one, robot_instruction,
    robot_trial_scene, write_set,
};
pub use demonstration::script_file::{
    DemoJson, DemoSpec, MAX_FRAMES, MAX_OBJECTS, MAX_SEGMENTS, ObjectJson, ScriptError, ScriptFile, SegmentJson,
    TimingJson, load as load_scripts, parse as parse_scripts, to_json as script_json,
};
pub use error::WorldError;
pub use geometry::grip::{carry, holding_pose, settle};
pub use geometry::placement::Placement;
pub use geometry::random::Rng;
pub use geometry::scene::{Dims, Domain, Geometry, Scene, SceneObject, placed};
pub use geometry::shapes::{Hit, Origin, Prepared};
pub use labels::dataset::{DatasetSummary, PAPER_UNKNOWN, write_blocksworld};
pub use labels::inspect::{inspect, render_demo};
pub use labels::labeller::{DEFAULT_LABEL_CONFIG, LabelConfig, Labeller, Thresholds};
pub use sensing::arm_in_view::{ArmPoser, ArmSource};
pub use sensing::camera::{Camera, V3};
pub use sensing::renderer::{Light, Renderer, render_scene};
pub use sensing::robot_body::{BodyPart, finger_gap, robot_parts};
pub use sensing::sensor_noise::SensorNoise;
