//! The model's fixed shapes (docs/method.md section 1), as constants and const generics, so
//! the runtime sizes every buffer at compile time and an artifact can be checked
//! against the shapes a binary was built for.

use crate::concept::ConceptGroup;

/// Input channels per object: RGB, depth, mask.
pub const CHANNELS: usize = 5;
/// Dimensions of the object latent `z`.
pub const Z_DIM: usize = 8;
/// Channel widths of the encoder's five 3x3 stride-2 convolutions, input first.
pub const ENCODER_CHANNELS: [usize; 6] = [CHANNELS, 32, 32, 64, 64, 64];
/// Number of encoder convolutions.
pub const ENCODER_CONVS: usize = ENCODER_CHANNELS.len() - 1;
/// Convolution kernel side.
pub const KERNEL: usize = 3;
/// Width of the encoder's fully connected layer.
pub const ENCODER_FC: usize = 256;
/// Channel widths of the spatial-broadcast decoder, input (z + 2 coordinates) first.
pub const DECODER_CHANNELS: [usize; 5] = [Z_DIM + 2, 64, 64, 64, CHANNELS];
/// Hidden width of each relational operator.
pub const OPERATOR_HIDDEN: usize = 256;
/// Input width of each operator: concat(z_tar, z_ref).
pub const OPERATOR_IN: usize = 2 * Z_DIM;
/// Hidden widths of the pose regressor.
pub const POSE_HIDDEN: [usize; 2] = [256, 64];
/// Pose output: x, y, z (m), roll, pitch, yaw (rad).
pub const POSE_OUT: usize = 6;
/// Most concept groups a model can have (BlocksWorld's six).
pub const MAX_GROUPS: usize = 6;
/// Most object-attribute heads on `z` (colour, shape, size, material).
pub const MAX_OBJECT_HEADS: usize = 4;
/// The paper's image side.
pub const PAPER_SIDE: usize = 128;

/// Side of the feature map after `n` stride-2, pad-1, 3x3 convolutions of a `side`
/// input: each halves it, rounding up.
pub const fn side_after(side: usize, n: usize) -> usize {
    let mut s = side;
    let mut i = 0;
    while i < n {
        s = s.div_ceil(2);
        i += 1;
    }
    s
}

/// Length of the flattened encoder output for a `side` x `side` input.
pub const fn encoder_flat(side: usize) -> usize {
    let s = side_after(side, ENCODER_CONVS);
    ENCODER_CHANNELS[ENCODER_CONVS] * s * s
}

/// The shapes an artifact was trained with, as a value (stored in the artifact).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ShapeSpec {
    /// Image side in pixels (square images).
    pub side: u16,
    /// Input channels (always [`CHANNELS`]).
    pub channels: u8,
    /// Width of `z` (always [`Z_DIM`]).
    pub z_dim: u8,
    /// Number of concept groups, one `c` dimension each.
    pub groups: u8,
}

/// The shapes a binary is built for, as types: `Spec<128, 6>` is the paper's BlocksWorld
/// model, `Spec<128, 3>` its robot model.
#[derive(Clone, Copy, Debug)]
pub struct Spec<const SIDE: usize, const GROUPS: usize>;

impl<const SIDE: usize, const GROUPS: usize> Spec<SIDE, GROUPS> {
    /// Image side.
    pub const SIDE: usize = {
        assert!(SIDE >= 32 && SIDE.is_multiple_of(32), "image side must be a multiple of 32");
        SIDE
    };
    /// Number of `c` dimensions.
    pub const GROUPS: usize = {
        assert!(GROUPS >= 1 && GROUPS <= MAX_GROUPS, "1..=MAX_GROUPS concept groups");
        GROUPS
    };
    /// Floats in one object's input image.
    pub const INPUT_LEN: usize = Self::SIDE * Self::SIDE * CHANNELS;
    /// Flattened encoder output.
    pub const FLAT: usize = encoder_flat(Self::SIDE);
    /// Pose regressor input: concat(z_tar, z_ref, c) (format 4 on; the authors' code
    /// fed z_ref too: where the referent is decides where the target goes).
    pub const POSE_IN: usize = 2 * Z_DIM + Self::GROUPS;
    /// The same shapes as a value.
    pub const SHAPE: ShapeSpec =
        ShapeSpec { side: Self::SIDE as u16, channels: CHANNELS as u8, z_dim: Z_DIM as u8, groups: Self::GROUPS as u8 };
}

/// The BlocksWorld model at the paper's resolution.
pub type PaperBlocksWorld = Spec<PAPER_SIDE, 6>;
/// The robot-task model at the paper's resolution.
pub type PaperRobot = Spec<PAPER_SIDE, 3>;

/// Where each object-attribute head reads `z`: colour `z[0]`, shape `z[1]`, size `z[2]`
/// (docs/method.md section 1); material, when trained, `z[3]`.
pub const fn attribute_dim(attribute: crate::attribute::Attribute) -> usize {
    attribute as usize
}

/// What an object head with `inputs` inputs reads from its dimension's value `x`: the
/// paper's linear head reads `x`; a quadratic head reads `(x, x^2)`, so each label's
/// logit is a parabola in `x` and any label can win any interval of it. A linear
/// head's labels win intervals in the order of their slopes, and training can leave a
/// label with none (the robot model's bowls, all read as cups).
pub const fn head_features(x: f32, inputs: usize) -> ([f32; 2], usize) {
    if inputs == 2 { ([x, x * x], 2) } else { ([x, 0.0], 1) }
}

/// The `c` dimension of `group` within `groups`, if the model has it.
pub fn group_dim(groups: &[ConceptGroup], group: ConceptGroup) -> Option<usize> {
    groups.iter().position(|&g| g == group)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_encoder_flattens_to_1024() {
        assert_eq!(side_after(128, 5), 4);
        assert_eq!(PaperBlocksWorld::FLAT, 1024);
        assert_eq!(Spec::<64, 6>::FLAT, 256);
        assert_eq!(PaperRobot::POSE_IN, 19);
        assert_eq!(PaperBlocksWorld::SHAPE.groups, 6);
    }
}
