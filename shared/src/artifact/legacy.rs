//! Reading older artifacts so that models trained before a format change can be
//! refitted or re-exported without being retrained (`trainer refit-k`): format 2,
//! whose K had unweighted components (two of them beyond the labels), and format 3,
//! whose metadata did not record the loss weights. Only the offline side needs it.

use heapless::Vec;
use serde::Deserialize;

use super::model::*;
use super::{ArtifactError, OwnedArtifact};
use crate::spec::{MAX_GROUPS, MAX_OBJECT_HEADS, ShapeSpec};

/// Format 2's and 3's metadata: no loss weights.
#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct MetadataV3<'a> {
    dataset_id: &'a str,
    seed: u64,
    ablation: Ablation,
    epochs: u32,
    profile: &'a str,
    source_revision: &'a str,
}

impl<'a> MetadataV3<'a> {
    fn upgraded(self) -> Metadata<'a> {
        Metadata {
            dataset_id: self.dataset_id,
            seed: self.seed,
            ablation: self.ablation,
            epochs: self.epochs,
            profile: self.profile,
            source_revision: self.source_revision,
            loss_weights: None,
        }
    }
}

/// Format 2's and 3's payload: [`Artifact`]'s fields with [`MetadataV3`], K as `K`
/// and the quality as `Q` (format 3: today's; format 2: [`GroupGaussiansV2`],
/// [`QualityV2`]).
#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct OldArtifact<'a, K, Q> {
    shape: ShapeSpec,
    vocabulary: Vocabulary,
    #[serde(borrow)]
    meta: MetadataV3<'a>,
    #[serde(borrow)]
    encoder: Encoder<'a>,
    #[serde(borrow)]
    operators: Vec<Operator<'a>, MAX_GROUPS>,
    #[serde(borrow)]
    group_heads: Vec<Dense<'a>, MAX_GROUPS>,
    #[serde(borrow)]
    object_heads: Vec<Dense<'a>, MAX_OBJECT_HEADS>,
    // Read to get past it; dropped (see `upgraded`).
    #[serde(borrow)]
    #[allow(dead_code)]
    pose: Option<PoseRegressor<'a>>,
    gaussians: Vec<K, MAX_GROUPS>,
    movement: MovementCovariances,
    quality: Q,
}

type ArtifactV3<'a> = OldArtifact<'a, GroupGaussians, Quality>;
type ArtifactV2<'a> = OldArtifact<'a, GroupGaussiansV2, QualityV2>;

impl<'a, K, Q> OldArtifact<'a, K, Q> {
    /// Reads format `version`'s payload, all of it.
    fn read(bytes: &'a [u8], version: u16) -> Result<Self, ArtifactError>
    where
        Self: Deserialize<'a>,
    {
        let body = super::payload(bytes, version)?;
        let (old, rest) = postcard::take_from_bytes::<Self>(body).map_err(ArtifactError::Malformed)?;
        if !rest.is_empty() {
            return Err(ArtifactError::Malformed(postcard::Error::DeserializeBadEncoding));
        }
        Ok(old)
    }

    /// The current artifact with K and quality in today's form, loss weights unrecorded
    /// and the pose regressor dropped (it read concat(z_tar, c); format 4's reads z_ref
    /// too), validated and owned.
    fn upgraded(
        self,
        gaussians: impl FnOnce(&[K]) -> Vec<GroupGaussians, MAX_GROUPS>,
        quality: impl FnOnce(Q) -> Quality,
    ) -> Result<OwnedArtifact, ArtifactError> {
        let view = Artifact {
            shape: self.shape,
            vocabulary: self.vocabulary,
            meta: self.meta.upgraded(),
            encoder: self.encoder,
            operators: self.operators,
            group_heads: self.group_heads,
            object_heads: self.object_heads,
            pose: None,
            gaussians: gaussians(&self.gaussians),
            movement: self.movement,
            quality: quality(self.quality),
        };
        view.validate()?;
        Ok(OwnedArtifact::from_view(&view))
    }
}

/// Decodes an artifact of the current format, or upgrades one of format 2 or 3.
pub fn upgrade(bytes: &[u8]) -> Result<OwnedArtifact, ArtifactError> {
    match bytes.get(8..10).map(|v| u16::from_le_bytes([v[0], v[1]])) {
        Some(2) => upgrade_v2(bytes),
        Some(3) => upgrade_v3(bytes),
        _ => Artifact::decode(bytes).map(|a| OwnedArtifact::from_view(&a)),
    }
}

/// Decodes a format-3 artifact into an owned current one: loss weights unrecorded, and
/// the pose regressor dropped, so run `train-pose` again on an upgraded robot model.
pub fn upgrade_v3(bytes: &[u8]) -> Result<OwnedArtifact, ArtifactError> {
    ArtifactV3::read(bytes, 3)?.upgraded(|k| k.iter().cloned().collect(), |q| q)
}

/// A format-2 normal (no weight).
#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct NormalV2 {
    mean: f32,
    std: f32,
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct GroupGaussiansV2 {
    labels: [NormalV2; 2],
    unknown: Vec<NormalV2, MAX_UNKNOWN>,
}

#[derive(Deserialize)]
#[cfg_attr(test, derive(serde::Serialize))]
struct QualityV2 {
    group_accuracy: Vec<f32, MAX_GROUPS>,
    object_accuracy: Vec<f32, MAX_OBJECT_HEADS>,
    pairs: u32,
}

/// Decodes a format-2 artifact into an owned current one. K keeps its label normals
/// (equal weights) and its first unknown component (the one between the labels, weight
/// 0.1); the components beyond the labels are dropped. Refit K afterwards. As for
/// format 3, the loss weights are unrecorded and the pose regressor is dropped.
pub fn upgrade_v2(bytes: &[u8]) -> Result<OwnedArtifact, ArtifactError> {
    let k2 = |ks: &[GroupGaussiansV2]| {
        ks.iter()
            .map(|k| GroupGaussians {
                labels: [0, 1].map(|i| Normal { mean: k.labels[i].mean, std: k.labels[i].std, weight: 0.45 }),
                unknown: k.unknown.iter().take(1).map(|n| Normal { mean: n.mean, std: n.std, weight: 0.1 }).collect(),
            })
            .collect()
    };
    let q2 = |q: QualityV2| Quality {
        group_accuracy: q.group_accuracy,
        group_unknown: Vec::new(),
        object_accuracy: q.object_accuracy,
        pairs: q.pairs,
    };
    ArtifactV2::read(bytes, 2)?.upgraded(k2, q2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifact::{HEADER_LEN, MAGIC, crc32};

    /// `payload` framed as an artifact of format `version`.
    fn framed(version: u16, payload: &[u8]) -> std::vec::Vec<u8> {
        let mut out = std::vec::Vec::from(MAGIC);
        out.extend_from_slice(&version.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
        out.extend_from_slice(payload);
        let crc = crc32(&out[..HEADER_LEN + payload.len()]);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    #[test]
    fn a_format_3_artifact_upgrades_with_its_weights_and_without_its_pose_regressor() {
        let owned = OwnedArtifact::random(64, &crate::ROBOT_GROUPS, true, 5);
        let a = owned.view();
        let m = &a.meta;
        let old = ArtifactV3 {
            shape: a.shape,
            vocabulary: a.vocabulary.clone(),
            meta: MetadataV3 {
                dataset_id: m.dataset_id,
                seed: m.seed,
                ablation: m.ablation,
                epochs: m.epochs,
                profile: m.profile,
                source_revision: m.source_revision,
            },
            encoder: a.encoder,
            operators: a.operators.clone(),
            group_heads: a.group_heads.clone(),
            object_heads: a.object_heads.clone(),
            pose: a.pose,
            gaussians: a.gaussians.clone(),
            movement: a.movement.clone(),
            quality: a.quality.clone(),
        };
        let bytes = framed(3, &postcard::to_allocvec(&old).unwrap());
        let up = upgrade(&bytes).unwrap();
        assert_eq!(up.meta.loss_weights, None, "format 3 recorded no weights");
        assert!(up.pose.is_none(), "the old regressor read concat(z_tar, c): dropped");
        assert_eq!((up.convs.clone(), up.gaussians.clone()), (owned.convs.clone(), owned.gaussians.clone()));
        // The current format passes through; a damaged format-3 file names its checksum.
        assert_eq!(upgrade(&owned.view().encode_to_vec().unwrap()).unwrap(), owned);
        let mut bad = bytes.clone();
        bad[HEADER_LEN] ^= 1;
        assert!(matches!(upgrade(&bad), Err(ArtifactError::ChecksumMismatch { .. })));
    }
}
