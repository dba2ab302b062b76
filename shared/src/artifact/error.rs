//! Everything that can be wrong with an artifact, each a distinct variant, and the
//! names of its tensors for those messages.

use core::fmt;

use crate::concept::ConceptGroup;
use crate::spec::ShapeSpec;

/// A layer of the artifact, for naming where a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// Encoder convolution `i`.
    EncoderConv(u8),
    /// Encoder hidden layer.
    EncoderFc,
    /// Encoder mean head.
    EncoderMu,
    /// Encoder log-variance head.
    EncoderLnVar,
    /// Operator `g`'s hidden layer.
    OperatorHidden(u8),
    /// Operator `g`'s mean head.
    OperatorMu(u8),
    /// Operator `g`'s log-variance head.
    OperatorLnVar(u8),
    /// Group head `g`.
    GroupHead(u8),
    /// Object head `k`.
    ObjectHead(u8),
    /// Pose regressor layer `i`.
    Pose(u8),
    /// Pose output standardisation.
    PoseScaling,
    /// K for group `g`.
    Gaussians(u8),
    /// Movement covariances.
    Movement,
}

/// Which parameter of a layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    /// The weight matrix or kernel.
    Weight,
    /// The bias.
    Bias,
    /// Any other value (a mean, a standard deviation, a covariance).
    Value,
}

/// One tensor of the artifact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TensorId {
    /// Its layer.
    pub layer: Layer,
    /// Which parameter.
    pub param: Param,
}

impl fmt::Display for TensorId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.layer {
            Layer::EncoderConv(i) => write!(f, "encoder.conv[{i}]")?,
            Layer::EncoderFc => f.write_str("encoder.fc")?,
            Layer::EncoderMu => f.write_str("encoder.mu")?,
            Layer::EncoderLnVar => f.write_str("encoder.ln_var")?,
            Layer::OperatorHidden(g) => write!(f, "operator[{g}].hidden")?,
            Layer::OperatorMu(g) => write!(f, "operator[{g}].mu")?,
            Layer::OperatorLnVar(g) => write!(f, "operator[{g}].ln_var")?,
            Layer::GroupHead(g) => write!(f, "group_head[{g}]")?,
            Layer::ObjectHead(k) => write!(f, "object_head[{k}]")?,
            Layer::Pose(i) => write!(f, "pose.layer[{i}]")?,
            Layer::PoseScaling => f.write_str("pose.scaling")?,
            Layer::Gaussians(g) => write!(f, "gaussians[{g}]")?,
            Layer::Movement => f.write_str("movement")?,
        }
        match self.param {
            Param::Weight => f.write_str(".weight"),
            Param::Bias => f.write_str(".bias"),
            Param::Value => Ok(()),
        }
    }
}

/// Why an artifact was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ArtifactError {
    /// Fewer bytes than the header, payload and checksum need.
    Truncated {
        /// Bytes needed.
        needed: usize,
        /// Bytes given.
        len: usize,
    },
    /// The file does not start with the artifact magic.
    BadMagic,
    /// A format version this build does not read.
    UnsupportedVersion {
        /// Version in the file.
        found: u16,
        /// Version this build reads.
        supported: u16,
    },
    /// More bytes than the header declares.
    TrailingBytes {
        /// Bytes the header accounts for.
        declared: usize,
        /// Bytes given.
        len: usize,
    },
    /// The stored checksum does not match the bytes.
    ChecksumMismatch {
        /// Stored CRC-32.
        stored: u32,
        /// CRC-32 of the bytes.
        computed: u32,
    },
    /// The checksum matched but the payload does not decode (written by another tool?).
    Malformed(postcard::Error),
    /// A tensor has the wrong number of values for the declared shapes.
    ShapeMismatch {
        /// Which tensor.
        tensor: TensorId,
        /// Values the shapes require.
        expected: usize,
        /// Values found.
        found: usize,
    },
    /// A NaN or infinite value.
    NonFiniteWeight {
        /// Which tensor.
        tensor: TensorId,
        /// Index of the first bad value.
        index: usize,
    },
    /// A standard deviation or covariance that is not positive.
    NonPositiveScale {
        /// Which tensor.
        tensor: TensorId,
        /// Index of the first bad value.
        index: usize,
    },
    /// The vocabulary does not fit the shapes (group count, duplicates, head count).
    BadVocabulary {
        /// The group involved, if one.
        group: Option<ConceptGroup>,
    },
    /// The artifact was trained for other shapes than this binary is built for.
    SpecMismatch {
        /// Shapes of this binary.
        expected: ShapeSpec,
        /// Shapes in the artifact.
        found: ShapeSpec,
    },
    /// The encode buffer is too small.
    BufferTooSmall,
}

impl fmt::Display for ArtifactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ArtifactError::*;
        match self {
            Truncated { needed, len } => write!(f, "artifact truncated: {len} bytes, at least {needed} needed"),
            BadMagic => f.write_str("not a model artifact (bad magic)"),
            UnsupportedVersion { found, supported } => {
                write!(f, "artifact format version {found}, this build reads version {supported}")
            }
            TrailingBytes { declared, len } => {
                write!(f, "artifact has {len} bytes but its header accounts for {declared}")
            }
            ChecksumMismatch { stored, computed } => {
                write!(f, "artifact checksum mismatch: stored {stored:#010x}, computed {computed:#010x} (corrupt file)")
            }
            Malformed(e) => write!(f, "artifact payload does not decode: {e}"),
            ShapeMismatch { tensor, expected, found } => {
                write!(f, "tensor {tensor} has {found} values, the shapes need {expected}")
            }
            NonFiniteWeight { tensor, index } => write!(f, "tensor {tensor} value {index} is NaN or infinite"),
            NonPositiveScale { tensor, index } => write!(f, "tensor {tensor} value {index} must be positive"),
            BadVocabulary { group: Some(g) } => write!(f, "vocabulary does not fit the shapes at group {g}"),
            BadVocabulary { group: None } => f.write_str("vocabulary does not fit the shapes"),
            SpecMismatch { expected, found } => {
                write!(f, "artifact shapes {found:?} differ from this build's {expected:?}")
            }
            BufferTooSmall => f.write_str("buffer too small for the encoded artifact"),
        }
    }
}

impl core::error::Error for ArtifactError {}
