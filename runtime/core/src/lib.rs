//! The runtime's core: what the robot computes from a camera frame, without the process
//! around it (no IPC, no OS real-time calls, no clock, no configuration file), so the
//! trainer evaluates exactly the code the robot runs and builds wherever it builds.
//!
//! | concept | where |
//! |---|---|
//! | 3x3 stride-2 convolution + ReLU, dense layers (portable, AVX2, AVX-512; chosen at run time) | [`Isa`], [`conv3x3_s2_relu`] |
//! | one object's masked input, straight from a camera frame; the input rule itself, HWC or CHW (the trainer's) | [`fill_input`], [`max_depth`]; [`masked_planes`] |
//! | the clean-up of a mask before it is encoded (holes, specks, notches) | [`clean_mask`], [`object_mask`] |
//! | encoder `z`, operator `c`, movement test, pose regressor at compile-time shapes | [`LoadError`], [`Model`] |
//! | the model shapes built in (sides 32, 64, 128; 3 or 6 groups), listed once | [`with_model_shape!`] |
//! | K's decision: a label or unknown from `c` | `shared::artifact::GroupGaussians::decide` |
//! | moving segments, committed symbols, plan steps, online | [`CapacityError`], [`Explainer`] |
//! | the task essence: a consensus of the demonstrations' plans | [`StepKey`], [`essence()`] |
//! | one perception cycle, frame to explanation and goal pose, without allocation | [`CycleError`], [`GoalError`] |
//! | where an object is, from depth | [`CameraPose`] |
//! | object masks from raw RGB-D (support plane, regions above it) or from an external segmenter | [`Segmenter`], [`DepthSegmenter`], [`GivenMasks`], [`SupportPlane`] |
//! | objects named by the model's heads; a description resolved among them | [`Named`], [`ground`], [`GroundError`] |
//! | the robot's own body taken out of the image (its capsules at the measured joints) | [`SelfFilter`] |
//! | where the cycle's objects come from: the robot's own segmenter and tracker, or given masks (`perception.source`) | [`Source`], [`ObjectFinder`] |
//! | stable object ids across frames (overlap, 3-D centroid, kept through occlusion) | [`Tracker`], [`TrackerConfig`] |
//!
//! A model loaded once from an artifact encodes an object, relates a pair and reads
//! the symbol K gives it:
//!
//! ```
//! use runtime_core::{Isa, Model};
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

#![deny(unreachable_pub)]
#![deny(unnameable_types)]

mod explanation;
mod inference;
mod objects;
mod perception;

pub use explanation::essence::{StepKey, essence};
pub use explanation::explain::{CapacityError, Explainer, PairState, Rules, Segment, Step};
pub use inference::input::{Planes, fill_input, fill_input_from, masked_planes, max_depth};
pub use inference::kernels::{DENSE_BATCH, Isa, conv_out_side, conv3x3_s2_relu, dense, dense_batch};
/// The bf16 convolution and its packing ([`Isa::Avx512Bf16`]).
pub mod bf16 {
    pub use crate::inference::kernels::{
        bf16_available, bf16_bits, bf16_value, conv3x3_s2_relu_bf16, pack_activations, pack_weights, pairs,
    };
}
pub use inference::model::{LoadError, Model};
pub use inference::naming::{GroundError, MAX_LABELS, Named, SURE, ground};
pub use objects::locate::CameraPose;
pub use objects::mask_cleanup::{clean_mask, object_mask};
pub use objects::segmenter::{DepthSegmenter, GivenMasks, Masks, SegmentFault, Segmenter, SegmenterConfig};
pub use objects::self_filter::{BODY_CAPACITY, Jaw, RobotPixels, SelfFilter};
pub use objects::source::{ObjectFinder, Source};
pub use objects::support_plane::{NoPlane, PlaneFit, SupportPlane};
pub use objects::tracker::{LONE_REACH, MAX_TRACKS, Tracker, TrackerConfig};
pub use perception::{CycleError, GoalError, Perception};
