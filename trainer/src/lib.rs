//! Offline training of the disentangled relational model (issue "Trainer"): data
//! loading, model, losses, ablations, fitting K, the pose regressor, evaluation and
//! export. Not built yet; this crate only reserves its place in the workspace.
