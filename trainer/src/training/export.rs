//! Export: the trained network's encoder, operators and heads, K, the movement
//! covariances and the held-out quality, as `shared`'s artifact (the decoder stays
//! behind: the runtime never reconstructs).

use shared::ConceptGroup;
use shared::artifact::{
    GroupGaussians, MovementCovariances, OwnedArtifact, OwnedLayer, OwnedMetadata, Quality, Vocabulary,
};
use shared::spec::{CHANNELS, ShapeSpec, Z_DIM};

use crate::net::model::Net;
use crate::training::data::OBJECT_HEADS;

/// S_stat, the movement test's covariance of `c` for a still object (docs/method.md section 5).
pub(crate) const S_STAT: f32 = 0.1;
/// S_mov, for a moving object.
pub(crate) const S_MOV: f32 = 1.0;

/// The artifact of a trained network.
pub fn export_artifact(
    net: &Net,
    side: usize,
    groups: &[ConceptGroup],
    k: Vec<GroupGaussians>,
    quality: Quality,
    meta: OwnedMetadata,
) -> OwnedArtifact {
    let layers: Vec<OwnedLayer> =
        net.export_layers().into_iter().map(|(i, o, w, b)| OwnedLayer::new(i, o, &w, &b)).collect();
    let g = groups.len();
    let mut it = layers.into_iter();
    let mut next = || it.next().expect("layer count");
    let convs = std::array::from_fn(|_| next());
    let encoder_dense = std::array::from_fn(|_| next());
    let operators = (0..g).map(|_| std::array::from_fn(|_| next())).collect();
    let group_heads = (0..g).map(|_| next()).collect();
    let object_heads = (0..OBJECT_HEADS.len()).map(|_| next()).collect();
    OwnedArtifact {
        shape: ShapeSpec { side: side as u16, channels: CHANNELS as u8, z_dim: Z_DIM as u8, groups: g as u8 },
        vocabulary: Vocabulary {
            groups: groups.iter().copied().collect(),
            object_heads: OBJECT_HEADS.into_iter().collect(),
        },
        meta,
        convs,
        encoder_dense,
        operators,
        group_heads,
        object_heads,
        pose: None,
        gaussians: k.into_iter().collect(),
        movement: MovementCovariances {
            stationary: (0..g).map(|_| S_STAT).collect(),
            moving: (0..g).map(|_| S_MOV).collect(),
        },
        quality,
    }
}
