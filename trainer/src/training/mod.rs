//! Training: datasets as batches, the epochs with checkpoints, the latents, K, the pose
//! regressor, the exported artifact, a refit of K.

pub(crate) mod data;
pub(crate) mod export;
pub(crate) mod k_fit;
pub(crate) mod latents;
pub(crate) mod pose;
pub(crate) mod refit;
pub(crate) mod train;
