//! The contracts between trainer, runtime, kinematics and simulator. `no_std` and free
//! of heap allocation (the `std` feature adds only conveniences for the offline side).
//!
//! | concept | where |
//! |---|---|
//! | relational concept groups and their labels; "unknown" as no label | [`ConceptGroup`], [`Relation`], [`RelationSet`] |
//! | object attributes (colour, shape, size, material) | [`Attributes`] |
//! | the `[target relations referent]` sentence grammar | [`Instruction`] |
//! | the model's fixed shapes | [`spec`] |
//! | the model file, trainer to runtime: versioned, checksummed, borrowed in place; K's decision | [`artifact`] |
//! | frames files and demo-set indexes, world to trainer | [`dataset`] |
//! | the IPC messages, fixed-size and `#[repr(C)]` | [`messages`] |
//! | a run's recording: the raw channels a replay reads, their header, the metadata keys | [`recording`] |
//! | the source revision a tool was built from (`std`) | [`source_revision`] |
//! | a capsule of the robot's body (kinematics places it, the self-filter tests points against it) | [`Capsule`] |
//! | a seeded generator for what needs a repeatable stream | [`SplitMix64`] |
//!
//! An instruction parses into its parts and prints back:
//!
//! ```
//! use shared::{Instruction, Relation};
//! let i = Instruction::parse("put the red cube on the purple cup")?;
//! assert!(i.relations.iter().any(|r| r == Relation::On));
//! let text = i.to_string();
//! assert_eq!(Instruction::parse(&text).ok(), Some(i));
//! # Ok::<(), shared::ParseError>(())
//! ```
//!
//! An artifact round-trips through its bytes, checked on the way in:
//!
//! ```
//! use shared::artifact::{Artifact, OwnedArtifact};
//! let owned = OwnedArtifact::random(32, &shared::ROBOT_GROUPS, true, 1);
//! let bytes = owned.view().encode_to_vec()?;
//! let back = Artifact::decode(&bytes)?;
//! assert_eq!(back.vocabulary.groups.as_slice(), &shared::ROBOT_GROUPS[..]);
//! let mut corrupt = bytes.clone();
//! corrupt[20] ^= 1;
//! assert!(Artifact::decode(&corrupt).is_err());
//! # Ok::<(), shared::artifact::ArtifactError>(())
//! ```
#![no_std]
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

#[cfg(feature = "std")]
extern crate std;

pub mod artifact;
mod attribute;
mod capsule;
mod concept;
pub mod dataset;
mod instruction;
pub mod messages;
mod random;
pub mod recording;
#[cfg(feature = "std")]
mod revision;
pub mod spec;
mod vocab_enum;

pub use attribute::{Attribute, Attributes, Colour, Material, Shape, Size};
pub use capsule::Capsule;
pub use concept::{BLOCKSWORLD_GROUPS, ConceptGroup, GroupConflict, ROBOT_GROUPS, Relation, RelationSet};
pub use instruction::{Expected, Instruction, Mood, ParseError, ParseErrorKind, Verb};
pub use random::SplitMix64;
#[cfg(feature = "std")]
pub use revision::source_revision;
