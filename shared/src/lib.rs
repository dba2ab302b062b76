//! The contracts between trainer, runtime, kinematics and simulator. `no_std` and free
//! of heap allocation (the `std` feature adds only conveniences for the offline side).
//!
//! - [`concept`] and [`attribute`]: the vocabulary of relations and object attributes.
//! - [`instruction`]: the `[target relations referent]` sentence grammar.
//! - [`spec`]: the model's fixed shapes.
//! - [`artifact`]: the versioned, checksummed model file (trainer -> runtime).
//! - [`dataset`]: frames files and demo-set indexes (world -> trainer).
//! - [`messages`]: the IPC messages, fixed-size and `#[repr(C)]`.
#![no_std]

#[cfg(feature = "std")]
extern crate std;

pub mod artifact;
pub mod attribute;
pub mod concept;
pub mod dataset;
pub mod instruction;
pub mod messages;
mod random;
pub mod spec;
mod vocab_enum;

pub use attribute::{Attribute, Attributes, Colour, Material, Shape, Size};
pub use concept::{BLOCKSWORLD_GROUPS, ConceptGroup, ROBOT_GROUPS, Relation, RelationSet};
pub use instruction::{Instruction, Mood, ParseError, ParseErrorKind, Verb};
pub use random::SplitMix64;
