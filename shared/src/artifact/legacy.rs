//! Reading format-2 artifacts, whose K had unweighted components (two of them beyond
//! the labels), so models trained before format 3 can have K refitted without being
//! retrained (`trainer refit-k`). Only the offline side needs it.

use heapless::Vec;
use serde::Deserialize;

use super::model::*;
use super::{ArtifactError, OwnedArtifact};
use crate::spec::{MAX_GROUPS, MAX_OBJECT_HEADS, ShapeSpec};

/// A format-2 normal (no weight).
#[derive(Deserialize)]
struct NormalV2 {
    mean: f32,
    std: f32,
}

#[derive(Deserialize)]
struct GroupGaussiansV2 {
    labels: [NormalV2; 2],
    unknown: Vec<NormalV2, MAX_UNKNOWN>,
}

#[derive(Deserialize)]
struct QualityV2 {
    group_accuracy: Vec<f32, MAX_GROUPS>,
    object_accuracy: Vec<f32, MAX_OBJECT_HEADS>,
    pairs: u32,
}

/// Format 2's payload: the same fields as [`Artifact`] but for K.
#[derive(Deserialize)]
struct ArtifactV2<'a> {
    shape: ShapeSpec,
    vocabulary: Vocabulary,
    #[serde(borrow)]
    meta: Metadata<'a>,
    #[serde(borrow)]
    encoder: Encoder<'a>,
    #[serde(borrow)]
    operators: Vec<Operator<'a>, MAX_GROUPS>,
    #[serde(borrow)]
    group_heads: Vec<Dense<'a>, MAX_GROUPS>,
    #[serde(borrow)]
    object_heads: Vec<Dense<'a>, MAX_OBJECT_HEADS>,
    #[serde(borrow)]
    pose: Option<PoseRegressor<'a>>,
    gaussians: Vec<GroupGaussiansV2, MAX_GROUPS>,
    movement: MovementCovariances,
    quality: QualityV2,
}

/// Decodes a format-2 artifact into an owned format-3 one. K keeps its label normals
/// (equal weights) and its first unknown component (the one between the labels, weight
/// 0.1); the components beyond the labels are dropped. Refit K afterwards.
pub fn upgrade_v2(bytes: &[u8]) -> Result<OwnedArtifact, ArtifactError> {
    let body = super::payload(bytes, 2)?;
    let (old, _) = postcard::take_from_bytes::<ArtifactV2<'_>>(body).map_err(ArtifactError::Malformed)?;
    let gaussians = old
        .gaussians
        .iter()
        .map(|k| GroupGaussians {
            labels: [0, 1].map(|i| Normal { mean: k.labels[i].mean, std: k.labels[i].std, weight: 0.45 }),
            unknown: k.unknown.iter().take(1).map(|n| Normal { mean: n.mean, std: n.std, weight: 0.1 }).collect(),
        })
        .collect();
    let view = Artifact {
        shape: old.shape,
        vocabulary: old.vocabulary,
        meta: old.meta,
        encoder: old.encoder,
        operators: old.operators,
        group_heads: old.group_heads,
        object_heads: old.object_heads,
        pose: old.pose,
        gaussians,
        movement: old.movement,
        quality: Quality {
            group_accuracy: old.quality.group_accuracy,
            group_unknown: Vec::new(),
            object_accuracy: old.quality.object_accuracy,
            pairs: old.quality.pairs,
        },
    };
    view.validate()?;
    Ok(OwnedArtifact::from_view(&view))
}
