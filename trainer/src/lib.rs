//! Offline training of the disentangled relational model (docs/method.md sections 1, 2,
//! 5 and 6). It reads datasets only through `shared::dataset` and evaluates with the
//! robot's own perception code (`runtime_core`); burn appears only in [`model`],
//! [`loss`], [`latents`], [`train`] and [`device`].
//!
//! | concept | where |
//! |---|---|
//! | a dataset or demo set as training items, inputs built from records | [`data`] |
//! | the Siamese beta-VAE: encoder, spatial-broadcast decoder, operators, heads | [`model`] |
//! | the loss (R, KL, Q_obj, Q_rel), its weights and measured shares | [`loss`] |
//! | the profiles (cpu, paper) and the four ablations | [`profile`] |
//! | training: epochs, checkpoints, resume, curves | [`train`]; the device: [`device`] |
//! | K: one normal per label and the unknown components | [`k_fit`] (refitted on a model: [`refit`]) |
//! | the pose regressor, concat(z_tar, z_ref, c) to a 6-DoF pose | [`pose`] |
//! | the artifact written for the runtime | [`export`]; read back: [`inspect`] |
//! | the model in the runtime's kernels, for evaluation | [`runtime_model`] |
//! | explanation metrics the paper's way; traces and figures | [`eval`], [`plan_metrics`], [`demo_trace`], [`plot`] |
//! | why evaluation, a refit or a device choice failed, with the cause | [`error`] |
//! | the models side by side | [`compare`]; the burn reference forward pass: [`reference`](mod@reference) |
//!
//! The paper's edit distance (eq. 3) counts the positions where two plans differ,
//! over the ground truth's length:
//!
//! ```
//! use runtime_core::StepKey;
//! use shared::Relation;
//! let step = |to| StepKey { target: 2, referent: 1, to };
//! let truth = [step(Relation::Behind), step(Relation::Right), step(Relation::Front)];
//! let explained = [step(Relation::Behind), step(Relation::Left), step(Relation::Front)];
//! assert!((trainer::plan_metrics::eq3(&truth, &explained) - 1.0 / 3.0).abs() < 1e-6);
//! assert_eq!(trainer::plan_metrics::eq3(&truth, &truth), 0.0);
//! ```
#![forbid(unsafe_code)]

pub mod compare;
pub mod data;
pub mod demo_trace;
pub mod device;
pub mod error;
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
