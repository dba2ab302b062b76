//! What the kinematics tests share: the reference data path (with the skip rule for a
//! user's clone), a seeded generator and random in-limit joint vectors.

#![allow(dead_code)]

use std::path::PathBuf;

use kinematics::{Arm, JointVector};

/// `../shared/reference/pr2` beside the repository, or `None` (with a message) in a
/// user's clone that lacks it. CI sets `XNR_REQUIRE_REFERENCE`, which turns the skip
/// into a failure.
pub fn reference_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/reference/pr2");
    if dir.join("pr2.urdf").is_file() {
        return Some(dir);
    }
    if std::env::var_os("XNR_REQUIRE_REFERENCE").is_some() {
        panic!("reference data missing at {} and XNR_REQUIRE_REFERENCE is set", dir.display());
    }
    eprintln!("skipping: no reference data at {} (a user's clone has no ../shared)", dir.display());
    None
}

/// SplitMix64.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Uniform in the hard limits shrunk by `margin`; continuous joints in [-pi, pi].
pub fn random_q<const N: usize>(arm: &Arm<N>, rng: &mut Rng, margin: f64) -> JointVector<N> {
    JointVector::<N>::from_fn(|i, _| match arm.joints()[i].limits.position {
        Some((lo, hi)) => rng.uniform(lo + margin, hi - margin),
        None => rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
    })
}
