//! Offline training of the disentangled relational model (docs/method.md sections 1, 2,
//! 5 and 6). It reads datasets only through `shared::dataset` and evaluates with the
//! robot's own perception code (`runtime_core`); burn appears only in the
//! modules `model`, `loss`, `latents`, `train` and `device`.
//!
//! | concept | where |
//! |---|---|
//! | a dataset or demo set as training items, inputs built from records | [`Dataset`], [`Batch`] |
//! | the Siamese beta-VAE: encoder, spatial-broadcast decoder, operators, heads | [`Net`], [`NetConfig`] |
//! | the loss (R, KL, Q_obj, Q_rel), its weights and measured shares | [`loss_terms`], [`Weights`] |
//! | the profiles (cpu, paper) and the four ablations | [`Profile`] |
//! | training: epochs, checkpoints, resume, curves; the device | [`train()`], [`TrainOptions`], [`Outcome`]; [`DeviceChoice`] |
//! | K: one normal per label and the unknown components | [`fit_k`] (refitted on a model: [`refit()`]) |
//! | the pose regressor, concat(z_tar, z_ref, c) to a 6-DoF pose | [`train_pose`] |
//! | the artifact written for the runtime; read back | [`export_artifact`]; [`artifact_report`] |
//! | the model in the runtime's kernels, for evaluation | [`load_runtime_model`] |
//! | explanation metrics the paper's way; traces and figures | [`eval`], [`plan_metrics`] |
//! | why evaluation, a refit or a device choice failed, with the cause | [`EvalError`], [`DeviceError`] |
//! | the models side by side; the burn reference forward pass | [`comparison_page`]; [`Reference`] |
//!
//! `eval` and `plan_metrics` are namespaces (their functions read with the module's
//! name); the other modules are private, their items re-exported here.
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
#![deny(unreachable_pub)]
#![deny(unnameable_types)]

mod error;
mod evaluation;
mod net;
mod training;

pub use error::EvalError;
pub use evaluation::compare::comparison_page;
pub use evaluation::demo_trace::TraceRow;
pub use evaluation::eval;
pub use evaluation::inspect::artifact_report;
pub use evaluation::plan_metrics;
pub use evaluation::precision::{PrecisionReport, compare_precision};
pub use evaluation::reference::Reference;
pub use evaluation::runtime_model::{RuntimeModel, load_runtime_model};
pub use net::device::{DeviceChoice, DeviceError};
pub use net::loss::{TermValues, Terms, Weights, loss_terms};
pub use net::model::{Forward, HeadInput, HeadKind, Net, NetConfig};
pub use net::profile::Profile;
pub use training::data::{Batch, BatchItem, Batching, DataError, Dataset, FrameEntry, ObjectEntry, PairEntry};
pub use training::export::export_artifact;
pub use training::k_fit::{MissingLabel, fit_k};
pub use training::pose::{PoseError, PoseReport, train_pose};
pub use training::refit::refit;
pub use training::train::{Outcome, TrainError, TrainOptions, TrainSummary, checkpoint_dir, train, with_suffix};
