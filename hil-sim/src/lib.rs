//! The simulated world and robot: everything the controller meets outside itself,
//! and the main job that puts them together.
//!
//! | concept | where |
//! |---|---|
//! | a scene's objects, their geometry and exact ray casting | [`scene`], [`shapes`], [`hull`] |
//! | the RGB-D and instance camera | [`camera`], [`renderer`], [`sensor_noise`] |
//! | BlocksWorld scene generation; seeded streams | [`placement`], [`random`] |
//! | the relation labeller and the sentences for its labels | [`labeller`], [`description`] |
//! | the BlocksWorld dataset; scripted demonstrations with their ground truth | [`dataset`], [`demos`], [`script`] |
//! | the simulated arm and its limit checker | [`arm_sim`] |
//! | the world over iceoryx2 in lockstep; trials of a task | [`hil`], [`closed_loop`], [`repeat`] |
//! | the world over iceoryx2 in real time | [`realtime_world`] |
//! | the main job (`hil-sim demo`) | [`main_job`] |
//! | looking at data: reports, PNG strips | [`inspect`], [`image_io`] |
//! | why a tool stopped, with its cause | [`error::SimError`] |
//!
//! The labeller says what holds between two objects:
//!
//! ```
//! use hil_sim::labeller::{LabelConfig, Labeller};
//! use hil_sim::scene::{Domain, placed};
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

pub mod arm_sim;
pub mod camera;
pub mod closed_loop;
pub mod dataset;
pub mod demos;
pub mod description;
pub mod error;
pub mod hil;
pub mod hull;
pub mod image_io;
pub mod inspect;
pub mod labeller;
pub mod main_job;
pub mod placement;
pub mod random;
pub mod realtime_world;
pub mod renderer;
pub mod repeat;
pub mod scene;
pub mod script;
pub mod sensor_noise;
pub mod shapes;
