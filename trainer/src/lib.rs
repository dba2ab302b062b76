//! Offline training of the disentangled relational model (docs/method.md sections 1, 2, 5
//! and 6): data loading from hil-sim's files, the burn model and its losses, the four
//! ablations, fitting K, the pose regressor, evaluation with the runtime's own code,
//! plots, and export to `shared`'s artifact format.
//!
//! burn appears only in [`model`], [`loss`], [`latents`] and [`train`]; everything else
//! works on host values and artifacts.

pub mod compare;
pub mod data;
pub mod demo_trace;
pub mod device;
pub mod eval;
pub mod export;
pub mod inspect;
pub mod k_fit;
pub mod latents;
pub mod loss;
pub mod model;
pub mod plan_metrics;
pub mod plot;
pub mod pose;
pub mod profile;
pub mod reference;
pub mod refit;
pub mod runtime_model;
pub mod train;
