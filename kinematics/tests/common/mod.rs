//! What the kinematics tests share: the reference data path (with the skip rule for a
//! user's clone), a seeded generator and random in-limit joint vectors.

#![allow(dead_code)]

use std::path::PathBuf;

use kinematics::{Arm, JointVector};

/// `../shared/reference/pr2` beside the repository, or `None` (with a message) in a
/// user's clone that lacks it (the testkit's rule).
pub fn reference_dir() -> Option<PathBuf> {
    testkit::reference_dir("pr2", "pr2.urdf")
}

pub use shared::SplitMix64 as Rng;

/// Uniform in the hard limits shrunk by `margin`; continuous joints in [-pi, pi].
pub fn random_q<const N: usize>(arm: &Arm<N>, rng: &mut Rng, margin: f64) -> JointVector<N> {
    kinematics::restart_position(arm, margin, rng)
}
