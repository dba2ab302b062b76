//! An owned artifact for the offline side: the trainer fills it from its tensors and
//! borrows an [`Artifact`] view of it to encode; tests fill it with seeded random
//! weights of the right shapes.

use std::string::String;
use std::vec::Vec;

use super::model::*;
use super::{F32s, to_le_bytes};
use crate::SplitMix64;
use crate::concept::ConceptGroup;
use crate::spec::{
    CHANNELS, ENCODER_CHANNELS, ENCODER_CONVS, ENCODER_FC, KERNEL, OPERATOR_HIDDEN, OPERATOR_IN, POSE_HIDDEN, POSE_OUT,
    ShapeSpec, Z_DIM, encoder_flat,
};

/// An owned layer: shapes plus little-endian weight and bias bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedLayer {
    /// Input width (channels for a convolution).
    pub inputs: u32,
    /// Output width (channels for a convolution).
    pub outputs: u32,
    /// Little-endian weights.
    pub weight: Vec<u8>,
    /// Little-endian biases.
    pub bias: Vec<u8>,
}

impl OwnedLayer {
    /// A layer from `f32` weights and biases.
    pub fn new(inputs: usize, outputs: usize, weight: &[f32], bias: &[f32]) -> OwnedLayer {
        OwnedLayer {
            inputs: inputs as u32,
            outputs: outputs as u32,
            weight: to_le_bytes(weight),
            bias: to_le_bytes(bias),
        }
    }

    /// A layer with `weight_len` He-uniform weights (+-sqrt(6 / fan_in), which keeps
    /// activations alive through ReLU stacks) and small biases.
    fn random(rng: &mut SplitMix64, inputs: usize, outputs: usize, weight_len: usize, fan_in: usize) -> OwnedLayer {
        let bound = (6.0 / fan_in as f32).sqrt();
        let w: Vec<f32> = (0..weight_len).map(|_| rng.uniform_f32(-bound, bound)).collect();
        let b: Vec<f32> = (0..outputs).map(|_| rng.uniform_f32(-0.01, 0.01)).collect();
        OwnedLayer::new(inputs, outputs, &w, &b)
    }

    fn dense(&self) -> Dense<'_> {
        Dense {
            inputs: self.inputs,
            outputs: self.outputs,
            weight: F32s::from_le_bytes(&self.weight),
            bias: F32s::from_le_bytes(&self.bias),
        }
    }

    fn conv(&self) -> Conv<'_> {
        Conv {
            in_channels: self.inputs,
            out_channels: self.outputs,
            weight: F32s::from_le_bytes(&self.weight),
            bias: F32s::from_le_bytes(&self.bias),
        }
    }
}

/// Owned metadata strings.
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedMetadata {
    /// See [`Metadata::dataset_id`].
    pub dataset_id: String,
    /// See [`Metadata::seed`].
    pub seed: u64,
    /// See [`Metadata::ablation`].
    pub ablation: Ablation,
    /// See [`Metadata::epochs`].
    pub epochs: u32,
    /// See [`Metadata::profile`].
    pub profile: String,
    /// See [`Metadata::source_revision`].
    pub source_revision: String,
    /// See [`Metadata::loss_weights`].
    pub loss_weights: Option<LossWeights>,
}

/// The pose regressor, owned.
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedPose {
    /// The three layers.
    pub layers: [OwnedLayer; 3],
    /// See [`PoseRegressor::out_mean`].
    pub out_mean: [f32; POSE_OUT],
    /// See [`PoseRegressor::out_std`].
    pub out_std: [f32; POSE_OUT],
}

/// Everything in an artifact, owned.
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedArtifact {
    /// See [`Artifact::shape`].
    pub shape: ShapeSpec,
    /// See [`Artifact::vocabulary`].
    pub vocabulary: Vocabulary,
    /// See [`Artifact::meta`].
    pub meta: OwnedMetadata,
    /// Encoder convolutions.
    pub convs: [OwnedLayer; ENCODER_CONVS],
    /// Encoder fc, mu, ln_var.
    pub encoder_dense: [OwnedLayer; 3],
    /// Per group: hidden, mu, ln_var.
    pub operators: Vec<[OwnedLayer; 3]>,
    /// Per group.
    pub group_heads: Vec<OwnedLayer>,
    /// Per object attribute.
    pub object_heads: Vec<OwnedLayer>,
    /// The pose regressor, if trained.
    pub pose: Option<OwnedPose>,
    /// K.
    pub gaussians: heapless::Vec<GroupGaussians, { crate::spec::MAX_GROUPS }>,
    /// Movement covariances.
    pub movement: MovementCovariances,
    /// See [`Artifact::quality`].
    pub quality: Quality,
}

impl OwnedLayer {
    fn from_dense(d: &Dense<'_>) -> OwnedLayer {
        let (w, b): (Vec<f32>, Vec<f32>) = (d.weight.iter().collect(), d.bias.iter().collect());
        OwnedLayer::new(d.inputs as usize, d.outputs as usize, &w, &b)
    }

    fn from_conv(c: &Conv<'_>) -> OwnedLayer {
        let (w, b): (Vec<f32>, Vec<f32>) = (c.weight.iter().collect(), c.bias.iter().collect());
        OwnedLayer::new(c.in_channels as usize, c.out_channels as usize, &w, &b)
    }
}

impl OwnedArtifact {
    /// An owned copy of a decoded artifact (to change it, e.g. add the pose regressor,
    /// and encode it again).
    pub fn from_view(a: &Artifact<'_>) -> OwnedArtifact {
        let m = &a.meta;
        let e = &a.encoder;
        OwnedArtifact {
            shape: a.shape,
            vocabulary: a.vocabulary.clone(),
            meta: OwnedMetadata {
                dataset_id: String::from(m.dataset_id),
                seed: m.seed,
                ablation: m.ablation,
                epochs: m.epochs,
                profile: String::from(m.profile),
                source_revision: String::from(m.source_revision),
                loss_weights: m.loss_weights,
            },
            convs: core::array::from_fn(|i| OwnedLayer::from_conv(&e.convs[i])),
            encoder_dense: [
                OwnedLayer::from_dense(&e.fc),
                OwnedLayer::from_dense(&e.mu),
                OwnedLayer::from_dense(&e.ln_var),
            ],
            operators: a
                .operators
                .iter()
                .map(|o| {
                    [
                        OwnedLayer::from_dense(&o.hidden),
                        OwnedLayer::from_dense(&o.mu),
                        OwnedLayer::from_dense(&o.ln_var),
                    ]
                })
                .collect(),
            group_heads: a.group_heads.iter().map(OwnedLayer::from_dense).collect(),
            object_heads: a.object_heads.iter().map(OwnedLayer::from_dense).collect(),
            pose: a.pose.as_ref().map(|p| OwnedPose {
                layers: core::array::from_fn(|i| OwnedLayer::from_dense(&p.layers[i])),
                out_mean: p.out_mean,
                out_std: p.out_std,
            }),
            gaussians: a.gaussians.clone(),
            movement: a.movement.clone(),
            quality: a.quality.clone(),
        }
    }

    /// A borrowed view, ready to encode.
    pub fn view(&self) -> Artifact<'_> {
        let m = &self.meta;
        let e = &self.encoder_dense;
        Artifact {
            shape: self.shape,
            vocabulary: self.vocabulary.clone(),
            meta: Metadata {
                dataset_id: &m.dataset_id,
                seed: m.seed,
                ablation: m.ablation,
                epochs: m.epochs,
                profile: &m.profile,
                source_revision: &m.source_revision,
                loss_weights: m.loss_weights,
            },
            encoder: Encoder {
                convs: core::array::from_fn(|i| self.convs[i].conv()),
                fc: e[0].dense(),
                mu: e[1].dense(),
                ln_var: e[2].dense(),
            },
            operators: self
                .operators
                .iter()
                .map(|o| Operator { hidden: o[0].dense(), mu: o[1].dense(), ln_var: o[2].dense() })
                .collect(),
            group_heads: self.group_heads.iter().map(OwnedLayer::dense).collect(),
            object_heads: self.object_heads.iter().map(OwnedLayer::dense).collect(),
            pose: self.pose.as_ref().map(|p| PoseRegressor {
                layers: core::array::from_fn(|i| p.layers[i].dense()),
                out_mean: p.out_mean,
                out_std: p.out_std,
            }),
            gaussians: self.gaussians.clone(),
            movement: self.movement.clone(),
            quality: self.quality.clone(),
        }
    }

    /// An artifact of the right shapes with seeded random weights (fan-in scaled, so a
    /// forward pass stays in a sane range), K with unit-spaced labels, and the default
    /// movement covariances. For tests and benchmarks; never a trained model.
    pub fn random(side: usize, groups: &[ConceptGroup], with_pose: bool, seed: u64) -> OwnedArtifact {
        let mut rng = SplitMix64::new(seed);
        let g = groups.len();
        let convs = core::array::from_fn(|i| {
            let (ci, co) = (ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]);
            OwnedLayer::random(&mut rng, ci, co, ci * co * KERNEL * KERNEL, ci * KERNEL * KERNEL)
        });
        let flat = encoder_flat(side);
        let encoder_dense = [
            OwnedLayer::random(&mut rng, flat, ENCODER_FC, flat * ENCODER_FC, flat),
            OwnedLayer::random(&mut rng, ENCODER_FC, Z_DIM, ENCODER_FC * Z_DIM, ENCODER_FC),
            OwnedLayer::random(&mut rng, ENCODER_FC, Z_DIM, ENCODER_FC * Z_DIM, ENCODER_FC),
        ];
        let operators = (0..g).map(|_| random_operator(&mut rng)).collect();
        let group_heads = (0..g).map(|_| OwnedLayer::random(&mut rng, 1, 2, 2, 1)).collect();
        let attrs = [crate::Attribute::Colour, crate::Attribute::Shape, crate::Attribute::Size];
        let object_heads =
            attrs.iter().map(|a| OwnedLayer::random(&mut rng, 1, a.label_count(), a.label_count(), 1)).collect();
        let pose = with_pose.then(|| {
            let w = [2 * Z_DIM + g, POSE_HIDDEN[0], POSE_HIDDEN[1], POSE_OUT];
            OwnedPose {
                layers: core::array::from_fn(|i| OwnedLayer::random(&mut rng, w[i], w[i + 1], w[i] * w[i + 1], w[i])),
                out_mean: [0.5, -0.2, 0.8, 0.0, 0.0, 0.0],
                out_std: [0.1, 0.1, 0.1, 0.3, 0.3, 0.3],
            }
        });
        OwnedArtifact {
            shape: ShapeSpec { side: side as u16, channels: CHANNELS as u8, z_dim: Z_DIM as u8, groups: g as u8 },
            vocabulary: Vocabulary {
                groups: groups.iter().copied().collect(),
                object_heads: attrs.into_iter().collect(),
            },
            meta: OwnedMetadata::random(seed),
            convs,
            encoder_dense,
            operators,
            group_heads,
            object_heads,
            pose,
            gaussians: (0..g).map(|_| GroupGaussians::unit_spaced()).collect(),
            movement: MovementCovariances {
                stationary: (0..g).map(|_| 0.1).collect(),
                moving: (0..g).map(|_| 1.0).collect(),
            },
            quality: Quality {
                group_accuracy: heapless::Vec::new(),
                group_unknown: heapless::Vec::new(),
                object_accuracy: heapless::Vec::new(),
                pairs: 0,
            },
        }
    }
}

/// One group's operator, its layers drawn in the artifact's order (hidden, mu, logvar).
fn random_operator(rng: &mut SplitMix64) -> [OwnedLayer; 3] {
    [
        OwnedLayer::random(rng, OPERATOR_IN, OPERATOR_HIDDEN, OPERATOR_IN * OPERATOR_HIDDEN, OPERATOR_IN),
        OwnedLayer::random(rng, OPERATOR_HIDDEN, 1, OPERATOR_HIDDEN, OPERATOR_HIDDEN),
        OwnedLayer::random(rng, OPERATOR_HIDDEN, 1, OPERATOR_HIDDEN, OPERATOR_HIDDEN),
    ]
}

impl OwnedMetadata {
    /// The metadata of [`OwnedArtifact::random`]: says it is no trained model.
    fn random(seed: u64) -> OwnedMetadata {
        OwnedMetadata {
            dataset_id: String::from("random"),
            seed,
            ablation: Ablation::Full,
            epochs: 0,
            profile: String::from("random"),
            source_revision: String::from("test"),
            loss_weights: None,
        }
    }
}

impl GroupGaussians {
    /// Two labels at -1 and 1 and an unknown component between (for tests).
    fn unit_spaced() -> GroupGaussians {
        GroupGaussians {
            labels: [Normal { mean: -1.0, std: 0.3, weight: 0.45 }, Normal { mean: 1.0, std: 0.3, weight: 0.45 }],
            unknown: [Normal { mean: 0.0, std: 0.3, weight: 0.1 }].into_iter().collect(),
        }
    }
}
