//! Builds one object's masked 5-channel input straight from a camera frame into a
//! preallocated buffer: RGB in 0..1 and depth divided by the frame's largest depth,
//! both multiplied by the object's mask after its clean-up ([`object_mask`]), then the
//! mask (HWC, row-major).

use shared::messages::CameraFrame;

use crate::object_mask;

/// The largest depth in a frame (what depth is divided by).
pub fn max_depth<const S: usize>(frame: &CameraFrame<S, S>) -> f32 {
    frame.depth.iter().flatten().copied().fold(0.0f32, f32::max)
}

/// Fills `out` (`S * S * 5` floats) with object `id`'s masked input; returns its pixels.
///
/// # Panics
/// If `out` has the wrong length (a caller bug: buffers are sized at start-up).
pub fn fill_input<const S: usize>(frame: &CameraFrame<S, S>, id: u8, max_depth: f32, out: &mut [f32]) -> usize {
    fill_input_from(frame, &frame.instance, id, max_depth, out)
}

/// [`fill_input`] with the object's mask read from `instance` (a segmenter's ids, not the
/// frame's own instance image).
///
/// # Panics
/// If `out` has the wrong length.
pub fn fill_input_from<const S: usize>(
    frame: &CameraFrame<S, S>,
    instance: &[[u8; S]; S],
    id: u8,
    max_depth: f32,
    out: &mut [f32],
) -> usize {
    assert_eq!(out.len(), S * S * 5, "input buffer");
    let inv_depth = if max_depth > 0.0 { 1.0 / max_depth } else { 0.0 };
    // On the stack: 2 x S^2 bytes (8 KiB at 64 x 64).
    let mut mask = [[false; S]; S];
    let mut scratch = [[false; S]; S];
    object_mask(instance.as_flattened(), id, S, mask.as_flattened_mut(), scratch.as_flattened_mut());
    let depth = |i: usize| frame.depth.as_flattened()[i];
    masked_planes(frame.rgb.as_flattened().as_flattened(), depth, mask.as_flattened(), inv_depth, Planes::Hwc, out)
}

/// How a 5-plane input is laid out: pixel-major (the runtime's kernels) or
/// channel-major (the trainer's NCHW tensors).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Planes {
    /// `out[pixel * 5 + channel]`.
    Hwc,
    /// `out[channel * pixels + pixel]`.
    Chw,
}

/// The input rule, once for the runtime and the trainer: at each pixel of `mask`, RGB
/// (`rgb`, 3 bytes a pixel) in 0..1, depth times `inv_depth`, and 1; zero elsewhere.
/// `out` holds 5 floats a pixel in `layout`. Returns the mask's pixels.
///
/// # Panics
/// If the lengths disagree (a caller bug).
pub fn masked_planes(
    rgb: &[u8],
    depth: impl Fn(usize) -> f32,
    mask: &[bool],
    inv_depth: f32,
    layout: Planes,
    out: &mut [f32],
) -> usize {
    let n = mask.len();
    assert!(rgb.len() == 3 * n && out.len() == 5 * n, "input buffers");
    let mut pixels = 0;
    for (i, &on) in mask.iter().enumerate() {
        let v = if on {
            pixels += 1;
            let c = |k: usize| f32::from(rgb[3 * i + k]) / 255.0;
            [c(0), c(1), c(2), depth(i) * inv_depth, 1.0]
        } else {
            [0.0; 5]
        };
        match layout {
            Planes::Hwc => out[5 * i..5 * i + 5].copy_from_slice(&v),
            Planes::Chw => (0..5).for_each(|k| out[k * n + i] = v[k]),
        }
    }
    pixels
}

#[cfg(test)]
mod layout_tests {
    use super::*;

    #[test]
    fn the_two_layouts_hold_the_same_values_transposed() {
        let n = 6;
        let rgb: Vec<u8> = (0..3 * n as u8).map(|v| v * 13).collect();
        let mask = [true, false, true, true, false, true];
        let depth = |i: usize| 1.0 + i as f32;
        let (mut hwc, mut chw) = (vec![9.0; 5 * n], vec![9.0; 5 * n]);
        assert_eq!(masked_planes(&rgb, depth, &mask, 0.25, Planes::Hwc, &mut hwc), 4);
        assert_eq!(masked_planes(&rgb, depth, &mask, 0.25, Planes::Chw, &mut chw), 4);
        for i in 0..n {
            for c in 0..5 {
                assert_eq!(hwc[5 * i + c], chw[c * n + i], "pixel {i} channel {c}");
            }
        }
        assert_eq!(&hwc[10..15], &[78.0 / 255.0, 91.0 / 255.0, 104.0 / 255.0, 0.75, 1.0], "pixel 2");
        assert_eq!(&hwc[5..10], &[0.0; 5], "pixel 1 is off the mask");
    }
}
