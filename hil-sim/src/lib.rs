//! The simulated table-top world and robot.
//!
//! - [`scene`], [`shapes`], [`camera`], [`renderer`]: objects, exact ray casting, the
//!   RGB-D + instance renderer.
//! - [`placement`]: BlocksWorld scene generation; [`random`]: seeded streams;
//!   [`sensor_noise`]: the RGB-D camera's depth and colour noise.
//! - [`labeller`], [`description`]: relation labels and the sentences for them.
//! - [`dataset`]: the BlocksWorld dataset format; [`demos`]: scripted demonstrations.
//! - [`demo`]: the main job.

pub mod arm_sim;
pub mod camera;
pub mod closed_loop;
pub mod dataset;
pub mod demo;
pub mod demos;
pub mod description;
pub mod hil;
pub mod hull;
pub mod image_io;
pub mod inspect;
pub mod labeller;
pub mod placement;
pub mod random;
pub mod realtime;
pub mod renderer;
pub mod repeat;
pub mod scene;
pub mod script;
pub mod sensor_noise;
pub mod shapes;
