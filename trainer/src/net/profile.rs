//! Training profiles: `paper` (the paper's settings), `cpu` (one model in under 20
//! minutes on a 2-core machine) and `smoke` (seconds, for CI). What `cpu` changes and
//! why is written in `docs/trainer.md`.

use crate::net::loss::Weights;
use crate::training::data::Batching;

/// One profile's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Name ("paper", "cpu", "smoke").
    pub name: &'static str,
    /// Input image side the data must have.
    pub side: usize,
    /// Side the decoder reconstructs at (the input box-averaged to it).
    pub decoder_side: usize,
    /// Channels of the decoder's hidden layers.
    pub decoder_width: usize,
    /// How batches are formed.
    pub batching: Batching,
    /// Epochs.
    pub epochs: u32,
    /// Adam learning rate.
    pub lr: f64,
    /// Halve the learning rate at mid-training (the authors' code did).
    pub halve_lr: bool,
    /// Train on at most this many frames (the smoke profile's tiny run).
    pub max_frames: Option<usize>,
    /// The loss weights of the full model (an ablation zeroes some).
    pub weights: Weights,
}

impl Profile {
    /// The paper: 128 x 128, the full decoder, 32 random pairs per batch, 50 epochs,
    /// Adam lr 1e-3.
    pub const PAPER: Profile = Profile {
        name: "paper",
        side: 128,
        decoder_side: 128,
        decoder_width: 64,
        batching: Batching::Pairs(32),
        epochs: 50,
        lr: 1e-3,
        halve_lr: false,
        max_frames: None,
        weights: Weights::PAPER,
    };

    /// This machine: 64 x 64 input, a 16-wide decoder reconstructing at the input's
    /// 64 x 64 (at 32 x 32, a quarter of the input, R had nothing to say about objects
    /// a few pixels wide; 16 wide costs what 32 wide did at 32 x 32), batches of 8
    /// scenes (32 objects, 96 pairs), 16 epochs with the lr halved at 8, and weights
    /// balanced by the paper's rule ([`Weights::CPU`]).
    pub const CPU: Profile = Profile {
        name: "cpu",
        side: 64,
        decoder_side: 64,
        decoder_width: 16,
        batching: Batching::Scenes(8),
        epochs: 16,
        lr: 1e-3,
        halve_lr: true,
        max_frames: None,
        weights: Weights::CPU,
    };

    /// CI: 32 x 32, a tiny decoder, 160 frames (evenly spaced), 3 epochs.
    pub const SMOKE: Profile = Profile {
        name: "smoke",
        side: 32,
        decoder_side: 16,
        decoder_width: 16,
        batching: Batching::Scenes(4),
        epochs: 3,
        lr: 1e-3,
        halve_lr: false,
        max_frames: Some(160),
        weights: Weights::CPU,
    };

    /// Every profile.
    pub const ALL: [Profile; 3] = [Profile::PAPER, Profile::CPU, Profile::SMOKE];

    /// The profile with this name.
    pub fn from_name(name: &str) -> Option<Profile> {
        Profile::ALL.into_iter().find(|p| p.name == name)
    }

    /// The learning rate in `epoch`.
    pub fn lr_at(&self, epoch: u32) -> f64 {
        if self.halve_lr && epoch >= self.epochs / 2 { self.lr * 0.5 } else { self.lr }
    }
}
