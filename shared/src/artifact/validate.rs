//! Structural checks of a decoded (or about to be encoded) artifact: every tensor has
//! the size its declared shapes imply, every value is finite, every scale is positive.

use super::F32s;
use super::error::{ArtifactError, Layer, Param, TensorId};
use super::model::{Artifact, Conv, Dense, Normal};
use crate::spec::{
    CHANNELS, ENCODER_CHANNELS, ENCODER_FC, KERNEL, OPERATOR_HIDDEN, OPERATOR_IN, POSE_HIDDEN, POSE_OUT, Z_DIM,
    encoder_flat,
};

fn id(layer: Layer, param: Param) -> TensorId {
    TensorId { layer, param }
}

fn values(layer: Layer, param: Param, data: F32s<'_>, expected: usize) -> Result<(), ArtifactError> {
    let tensor = id(layer, param);
    if !data.is_whole() || data.len() != expected {
        return Err(ArtifactError::ShapeMismatch { tensor, expected, found: data.len() });
    }
    match data.first_non_finite() {
        Some(index) => Err(ArtifactError::NonFiniteWeight { tensor, index }),
        None => Ok(()),
    }
}

fn dense(layer: Layer, d: &Dense<'_>, inputs: usize, outputs: usize) -> Result<(), ArtifactError> {
    if d.inputs as usize != inputs {
        return Err(ArtifactError::ShapeMismatch {
            tensor: id(layer, Param::Weight),
            expected: inputs,
            found: d.inputs as usize,
        });
    }
    if d.outputs as usize != outputs {
        return Err(ArtifactError::ShapeMismatch {
            tensor: id(layer, Param::Bias),
            expected: outputs,
            found: d.outputs as usize,
        });
    }
    values(layer, Param::Weight, d.weight, inputs * outputs)?;
    values(layer, Param::Bias, d.bias, outputs)
}

fn conv(layer: Layer, c: &Conv<'_>, inputs: usize, outputs: usize) -> Result<(), ArtifactError> {
    if c.in_channels as usize != inputs || c.out_channels as usize != outputs {
        return Err(ArtifactError::ShapeMismatch {
            tensor: id(layer, Param::Weight),
            expected: inputs * outputs * KERNEL * KERNEL,
            // The counts come from the file: saturate rather than overflow on a bad one.
            found: (c.in_channels as usize).saturating_mul(c.out_channels as usize).saturating_mul(KERNEL * KERNEL),
        });
    }
    values(layer, Param::Weight, c.weight, inputs * outputs * KERNEL * KERNEL)?;
    values(layer, Param::Bias, c.bias, outputs)
}

fn scales(layer: Layer, items: impl Iterator<Item = f32>) -> Result<(), ArtifactError> {
    for (index, v) in items.enumerate() {
        let tensor = id(layer, Param::Value);
        if !v.is_finite() {
            return Err(ArtifactError::NonFiniteWeight { tensor, index });
        }
        if v <= 0.0 {
            return Err(ArtifactError::NonPositiveScale { tensor, index });
        }
    }
    Ok(())
}

fn normals(layer: Layer, ns: &[Normal]) -> Result<(), ArtifactError> {
    for (index, n) in ns.iter().enumerate() {
        if !n.mean.is_finite() {
            return Err(ArtifactError::NonFiniteWeight { tensor: id(layer, Param::Value), index });
        }
    }
    scales(layer, ns.iter().map(|n| n.std))?;
    scales(layer, ns.iter().map(|n| n.weight))
}

impl Artifact<'_> {
    /// Checks shapes, finiteness and scales; `decode` and `encode` both call it.
    pub fn validate(&self) -> Result<(), ArtifactError> {
        self.validate_counts()?;
        let (side, groups) = (usize::from(self.shape.side), usize::from(self.shape.groups));
        let v = &self.vocabulary;
        let e = &self.encoder;
        for (i, c) in e.convs.iter().enumerate() {
            conv(Layer::EncoderConv(i as u8), c, ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1])?;
        }
        dense(Layer::EncoderFc, &e.fc, encoder_flat(side), ENCODER_FC)?;
        dense(Layer::EncoderMu, &e.mu, ENCODER_FC, Z_DIM)?;
        dense(Layer::EncoderLnVar, &e.ln_var, ENCODER_FC, Z_DIM)?;
        for (g, op) in self.operators.iter().enumerate() {
            let g8 = g as u8;
            dense(Layer::OperatorHidden(g8), &op.hidden, OPERATOR_IN, OPERATOR_HIDDEN)?;
            dense(Layer::OperatorMu(g8), &op.mu, OPERATOR_HIDDEN, 1)?;
            dense(Layer::OperatorLnVar(g8), &op.ln_var, OPERATOR_HIDDEN, 1)?;
        }
        for (g, h) in self.group_heads.iter().enumerate() {
            dense(Layer::GroupHead(g as u8), h, 1, 2)?;
        }
        for (k, (h, a)) in self.object_heads.iter().zip(v.object_heads.iter()).enumerate() {
            // One input: the paper's linear head on z[k]; two: a quadratic head on
            // (z[k], z[k]^2) (`shared::spec::head_features`).
            let inputs = if h.inputs == 2 { 2 } else { 1 };
            dense(Layer::ObjectHead(k as u8), h, inputs, a.label_count())?;
        }
        if let Some(p) = &self.pose {
            let widths = [2 * Z_DIM + groups, POSE_HIDDEN[0], POSE_HIDDEN[1], POSE_OUT];
            for (i, l) in p.layers.iter().enumerate() {
                dense(Layer::Pose(i as u8), l, widths[i], widths[i + 1])?;
            }
            for (index, m) in p.out_mean.iter().enumerate() {
                if !m.is_finite() {
                    return Err(ArtifactError::NonFiniteWeight { tensor: id(Layer::PoseScaling, Param::Bias), index });
                }
            }
            scales(Layer::PoseScaling, p.out_std.iter().copied())?;
        }
        for (g, k) in self.gaussians.iter().enumerate() {
            normals(Layer::Gaussians(g as u8), &k.labels)?;
            normals(Layer::Gaussians(g as u8), &k.unknown)?;
        }
        scales(Layer::Movement, self.movement.stationary.iter().chain(self.movement.moving.iter()).copied())
    }

    /// The shape, the vocabulary (each group and attribute once) and the count of every
    /// per-group and per-attribute part.
    fn validate_counts(&self) -> Result<(), ArtifactError> {
        let s = self.shape;
        let side = usize::from(s.side);
        let groups = usize::from(s.groups);
        let spec_ok = usize::from(s.channels) == CHANNELS
            && usize::from(s.z_dim) == Z_DIM
            && (32..=512).contains(&side)
            && side.is_multiple_of(32);
        if !spec_ok {
            return Err(ArtifactError::BadVocabulary { group: None });
        }
        let v = &self.vocabulary;
        if groups == 0 || v.groups.len() != groups {
            return Err(ArtifactError::BadVocabulary { group: None });
        }
        for (i, g) in v.groups.iter().enumerate() {
            if v.groups[..i].contains(g) {
                return Err(ArtifactError::BadVocabulary { group: Some(*g) });
            }
        }
        for (i, a) in v.object_heads.iter().enumerate() {
            if v.object_heads[..i].contains(a) {
                return Err(ArtifactError::BadVocabulary { group: None });
            }
        }
        let counts_ok = self.operators.len() == groups
            && self.group_heads.len() == groups
            && self.gaussians.len() == groups
            && self.movement.stationary.len() == groups
            && self.movement.moving.len() == groups
            && self.object_heads.len() == v.object_heads.len()
            && (self.quality.group_accuracy.is_empty() || self.quality.group_accuracy.len() == groups)
            && (self.quality.group_unknown.is_empty() || self.quality.group_unknown.len() == groups)
            && (self.quality.object_accuracy.is_empty() || self.quality.object_accuracy.len() == v.object_heads.len());
        if !counts_ok {
            return Err(ArtifactError::BadVocabulary { group: None });
        }
        Ok(())
    }
}
