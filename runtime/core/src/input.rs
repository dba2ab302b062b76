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
    let mut pixels = 0;
    for y in 0..S {
        for x in 0..S {
            let o = &mut out[(y * S + x) * 5..(y * S + x + 1) * 5];
            if mask[y][x] {
                let [r, g, b] = frame.rgb[y][x];
                o[0] = f32::from(r) / 255.0;
                o[1] = f32::from(g) / 255.0;
                o[2] = f32::from(b) / 255.0;
                o[3] = frame.depth[y][x] * inv_depth;
                o[4] = 1.0;
                pixels += 1;
            } else {
                o.fill(0.0);
            }
        }
    }
    pixels
}
