//! 3x3, stride 2, padding 1 convolution followed by ReLU, on HWC activations with
//! weights laid out `[ky][kx][c_in][c_out]` (reordered once at load from the artifact's
//! `[c_out][c_in][ky][kx]`), so the innermost loop runs over contiguous output channels.

use super::{Isa, madd};

/// Output side of a stride-2, pad-1, 3x3 convolution.
pub const fn conv_out_side(side: usize) -> usize {
    side.div_ceil(2)
}

/// The same loop with the output channels in a fixed-size accumulator, which LLVM keeps
/// in vector registers across the whole 3x3 x c_in reduction.
#[inline(always)]
fn body_fixed<const FMA: bool, const CO: usize>(
    input: &[f32],
    side: usize,
    ci: usize,
    weight: &[f32],
    bias: &[f32],
    out: &mut [f32],
) {
    let os = conv_out_side(side);
    for oy in 0..os {
        for ox in 0..os {
            let mut acc = [0.0f32; CO];
            acc.copy_from_slice(bias);
            for ky in 0..3 {
                let iy = (2 * oy + ky) as isize - 1;
                if iy < 0 || iy >= side as isize {
                    continue;
                }
                for kx in 0..3 {
                    let ix = (2 * ox + kx) as isize - 1;
                    if ix < 0 || ix >= side as isize {
                        continue;
                    }
                    let px = &input[(iy as usize * side + ix as usize) * ci..][..ci];
                    let wk = &weight[(ky * 3 + kx) * ci * CO..][..ci * CO];
                    for (c, &v) in px.iter().enumerate() {
                        let w: &[f32; CO] = wk[c * CO..(c + 1) * CO].try_into().expect("CO weights");
                        for k in 0..CO {
                            acc[k] = madd::<FMA>(v, w[k], acc[k]);
                        }
                    }
                }
            }
            let o = &mut out[(oy * os + ox) * CO..(oy * os + ox + 1) * CO];
            for k in 0..CO {
                o[k] = acc[k].max(0.0);
            }
        }
    }
}

#[inline(always)]
fn dispatch<const FMA: bool>(
    input: &[f32],
    side: usize,
    ci: usize,
    weight: &[f32],
    bias: &[f32],
    co: usize,
    out: &mut [f32],
) {
    match co {
        32 => body_fixed::<FMA, 32>(input, side, ci, weight, bias, out),
        _ => body_fixed::<FMA, 64>(input, side, ci, weight, bias, out),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn body_avx2(input: &[f32], side: usize, ci: usize, weight: &[f32], bias: &[f32], co: usize, out: &mut [f32]) {
    dispatch::<true>(input, side, ci, weight, bias, co, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn body_avx512(input: &[f32], side: usize, ci: usize, weight: &[f32], bias: &[f32], co: usize, out: &mut [f32]) {
    dispatch::<true>(input, side, ci, weight, bias, co, out)
}

/// `out = relu(conv(input))`. `input` is `side x side x ci` (HWC), `weight` is
/// `[3][3][ci][co]`, `bias` is `[co]` with `co` 32 or 64 (the encoder's widths, so the
/// accumulators have a fixed size), `out` is `ceil(side/2)^2 x co`.
///
/// # Panics
/// If a slice has the wrong length (a caller bug: the model sizes every buffer at load).
pub fn conv3x3_s2_relu(isa: Isa, input: &[f32], side: usize, ci: usize, weight: &[f32], bias: &[f32], out: &mut [f32]) {
    let co = bias.len();
    assert!(co == 32 || co == 64, "the convolution is built for the encoder's 32 or 64 output channels, not {co}");
    assert_eq!(input.len(), side * side * ci, "conv input");
    assert_eq!(weight.len(), 9 * ci * co, "conv weight");
    assert_eq!(out.len(), conv_out_side(side).pow(2) * co, "conv output");
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX2 and FMA.
            unsafe { body_avx2(input, side, ci, weight, bias, co, out) }
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX-512F and FMA.
            unsafe { body_avx512(input, side, ci, weight, bias, co, out) }
        }
        _ => dispatch::<false>(input, side, ci, weight, bias, co, out),
    }
}
