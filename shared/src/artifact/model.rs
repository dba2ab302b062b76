//! What an artifact holds: shapes, vocabulary, training metadata, the weights of the
//! encoder, operators, heads and pose regressor, the Gaussians K and the movement
//! covariances. Weight layouts follow PyTorch/Chainer: a dense weight is
//! `[outputs][inputs]`, a convolution weight `[out][in][ky][kx]`, all row-major.

use heapless::Vec;
use serde::{Deserialize, Serialize};

use super::F32s;
use crate::attribute::Attribute;
use crate::concept::ConceptGroup;
use crate::spec::{ENCODER_CONVS, MAX_GROUPS, MAX_OBJECT_HEADS, POSE_OUT, ShapeSpec};

/// Most "unknown" components per group in K (between and around the two labels).
pub const MAX_UNKNOWN: usize = 4;

/// Which loss terms the model was trained with (paper's four ablations).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ablation {
    /// With reconstruction R and with object-label loss Q_obj.
    Full,
    /// alpha = 0: no reconstruction.
    NoR,
    /// gamma_obj = 0: no object-label loss.
    NoQObj,
    /// Neither.
    NoRNoQObj,
}

impl Ablation {
    /// Every ablation.
    pub const ALL: [Ablation; 4] = [Ablation::Full, Ablation::NoR, Ablation::NoQObj, Ablation::NoRNoQObj];

    /// The CLI name ("full", "no-r", "no-qobj", "no-r-no-qobj").
    pub const fn name(self) -> &'static str {
        match self {
            Ablation::Full => "full",
            Ablation::NoR => "no-r",
            Ablation::NoQObj => "no-qobj",
            Ablation::NoRNoQObj => "no-r-no-qobj",
        }
    }

    /// The ablation with this CLI name.
    pub fn from_name(name: &str) -> Option<Ablation> {
        Ablation::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// The concepts the model was trained with: its `c` dimensions in order, and which
/// attribute each object head on `z` predicts.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Vocabulary {
    /// Group of each `c` dimension.
    pub groups: Vec<ConceptGroup, MAX_GROUPS>,
    /// Attribute of each object head, reading `z[attribute_dim(attribute)]`.
    pub object_heads: Vec<Attribute, MAX_OBJECT_HEADS>,
}

/// The loss weights a model was trained with (after the ablation and any overrides).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LossWeights {
    /// Reconstruction.
    pub alpha: f32,
    /// KL of z and of c.
    pub beta: f32,
    /// Object labels.
    pub gamma_obj: f32,
    /// Relation labels.
    pub gamma_rel: f32,
}

/// How and from what the model was trained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metadata<'a> {
    /// Identifier of the dataset (name and content hash, as the trainer chooses).
    pub dataset_id: &'a str,
    /// The training seed.
    pub seed: u64,
    /// Which loss terms were on.
    pub ablation: Ablation,
    /// Epochs trained.
    pub epochs: u32,
    /// Training profile name ("paper", "cpu", "smoke").
    pub profile: &'a str,
    /// Source revision of the trainer (git commit, "+dirty" if modified).
    pub source_revision: &'a str,
    /// The loss weights (format 4 on; `None` in an artifact upgraded from an older
    /// format, which did not record them).
    pub loss_weights: Option<LossWeights>,
}

/// A fully connected layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dense<'a> {
    /// Input width.
    pub inputs: u32,
    /// Output width.
    pub outputs: u32,
    /// `[outputs][inputs]`.
    #[serde(borrow)]
    pub weight: F32s<'a>,
    /// `[outputs]`.
    #[serde(borrow)]
    pub bias: F32s<'a>,
}

/// A 3x3 convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Conv<'a> {
    /// Input channels.
    pub in_channels: u32,
    /// Output channels.
    pub out_channels: u32,
    /// `[out][in][3][3]`.
    #[serde(borrow)]
    pub weight: F32s<'a>,
    /// `[out]`.
    #[serde(borrow)]
    pub bias: F32s<'a>,
}

/// The encoder q_theta: five stride-2 convolutions, FC, then mu and ln_var of `z`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Encoder<'a> {
    /// The convolutions, input first.
    #[serde(borrow)]
    pub convs: [Conv<'a>; ENCODER_CONVS],
    /// Flattened features (channel-major, then row, then column) to the hidden layer.
    #[serde(borrow)]
    pub fc: Dense<'a>,
    /// Hidden layer to the mean of `z`.
    #[serde(borrow)]
    pub mu: Dense<'a>,
    /// Hidden layer to the log-variance of `z`.
    #[serde(borrow)]
    pub ln_var: Dense<'a>,
}

/// One relational operator q_psi: concat(z_tar, z_ref) -> hidden -> mu, ln_var of one
/// `c` dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Operator<'a> {
    /// Input (16) to hidden.
    #[serde(borrow)]
    pub hidden: Dense<'a>,
    /// Hidden to the mean of `c[g]`.
    #[serde(borrow)]
    pub mu: Dense<'a>,
    /// Hidden to the log-variance of `c[g]`.
    #[serde(borrow)]
    pub ln_var: Dense<'a>,
}

/// The pose regressor: concat(z_tar, z_ref, c) -> 256 -> 64 -> 6, ReLU between, then
/// de-standardised by `out_mean + out_std * y`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseRegressor<'a> {
    /// The three layers, input first.
    #[serde(borrow)]
    pub layers: [Dense<'a>; 3],
    /// Mean of each output over the training demos.
    pub out_mean: [f32; POSE_OUT],
    /// Standard deviation of each output over the training demos (> 0).
    pub out_std: [f32; POSE_OUT],
}

/// One weighted 1-D normal component of K.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normal {
    /// Mean.
    pub mean: f32,
    /// Standard deviation (> 0).
    pub std: f32,
    /// Mixture weight (> 0): the component's prior, the frequency of its label among
    /// the pairs K was fitted on.
    pub weight: f32,
}

/// K for one group: a normal per label (in `ConceptGroup::labels` order) and the
/// "unknown" components that lie between the labels (format 3; format 2 also had
/// components beyond each label, see `upgrade_v2`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupGaussians {
    /// Per label.
    pub labels: [Normal; 2],
    /// Unknown components.
    pub unknown: Vec<Normal, MAX_UNKNOWN>,
}

/// Diagonal covariances of the movement test, one entry per `c` dimension.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MovementCovariances {
    /// S_stat, the covariance of `c` between frames for a still object (default 0.1).
    pub stationary: Vec<f32, MAX_GROUPS>,
    /// S_mov, the covariance for a moving object (default 1).
    pub moving: Vec<f32, MAX_GROUPS>,
}

/// How well the trained latents separate the labels on held-out data, as the trainer
/// measured it (for `trainer inspect`; the runtime does not use it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quality {
    /// Per group: fraction of the held-out labelled pairs whose label K decides right
    /// (NaN where the held-out data had none), in `vocabulary.groups` order.
    pub group_accuracy: Vec<f32, MAX_GROUPS>,
    /// Per group: fraction of the same pairs K reads as unknown (format 3).
    pub group_unknown: Vec<f32, MAX_GROUPS>,
    /// Per object head: fraction of held-out objects its head labels right.
    pub object_accuracy: Vec<f32, MAX_OBJECT_HEADS>,
    /// Held-out labelled pairs the accuracies were measured on.
    pub pairs: u32,
}

/// Everything the runtime loads, borrowed from the encoded bytes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Artifact<'a> {
    /// Shapes it was trained with.
    pub shape: ShapeSpec,
    /// Concepts it was trained with.
    pub vocabulary: Vocabulary,
    /// Training metadata.
    #[serde(borrow)]
    pub meta: Metadata<'a>,
    /// The encoder.
    #[serde(borrow)]
    pub encoder: Encoder<'a>,
    /// One operator per group, in `vocabulary.groups` order.
    #[serde(borrow)]
    pub operators: Vec<Operator<'a>, MAX_GROUPS>,
    /// One `Linear(1, 2)` head per group.
    #[serde(borrow)]
    pub group_heads: Vec<Dense<'a>, MAX_GROUPS>,
    /// One head per object attribute, in `vocabulary.object_heads` order: `Linear(1, n)`
    /// on its dimension of z (the paper's), or `Linear(2, n)` on that dimension and its
    /// square (a quadratic head, [`crate::spec::head_features`]).
    #[serde(borrow)]
    pub object_heads: Vec<Dense<'a>, MAX_OBJECT_HEADS>,
    /// The pose regressor, once `train-pose` has run.
    #[serde(borrow)]
    pub pose: Option<PoseRegressor<'a>>,
    /// K, one entry per group.
    pub gaussians: Vec<GroupGaussians, MAX_GROUPS>,
    /// Movement covariances.
    pub movement: MovementCovariances,
    /// Held-out accuracy measured at export (empty for untrained artifacts).
    pub quality: Quality,
}
