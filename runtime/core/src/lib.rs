//! The runtime's core: what the robot computes from a camera frame, without the process
//! around it (no IPC, no OS real-time calls, no clock, no configuration file), so the
//! trainer evaluates exactly the code the robot runs and builds wherever it builds.
//!
//! | concept | where |
//! |---|---|
//! | 3x3 stride-2 convolution + ReLU, dense layers (portable, AVX2, AVX-512; chosen at run time) | [`kernels`] |
//! | one object's masked input, straight from a camera frame | [`input`] |
//! | encoder `z`, operator `c`, movement test, pose regressor at compile-time shapes | [`model`] |
//! | K's decision: a label or unknown from `c` | `shared::artifact::GroupGaussians::decide` |
//! | moving segments, committed symbols, plan steps, online | [`explain`] |
//! | the steps all demonstrations share | [`essence`] |
//! | one perception cycle, frame to explanation and goal pose, without allocation | [`perception`] |
//! | where an object is, from depth | [`locate`] |
//!
//! A model loaded once from an artifact encodes an object, relates a pair and reads
//! the symbol K gives it:
//!
//! ```
//! use runtime_core::kernels::Isa;
//! use runtime_core::model::Model;
//! use shared::artifact::{Artifact, OwnedArtifact};
//! let bytes = OwnedArtifact::random(32, &shared::ROBOT_GROUPS, true, 3).view().encode_to_vec()?;
//! let mut model = Model::<32, 3>::load(&Artifact::decode(&bytes)?, Isa::detect())?;
//! let input = vec![0.5f32; Model::<32, 3>::INPUT_LEN];
//! let z = model.encode(&input);
//! let c = model.relate(&z, &z);
//! assert!(c.iter().all(|v| v.is_finite()));
//! let symbol = model.symbol(0, c[0]);
//! assert!(symbol.is_none_or(|r| r.group() == shared::ConceptGroup::OffOn));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod essence;
pub mod explain;
pub mod input;
pub mod kernels;
pub mod locate;
pub mod model;
pub mod perception;
