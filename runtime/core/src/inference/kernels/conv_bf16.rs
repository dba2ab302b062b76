//! The reduced-precision convolution: the same 3x3, stride 2, padding 1 convolution
//! with ReLU as [`super::conv3x3_s2_relu`], its weights and inputs rounded to bf16 and
//! its sums kept in f32, on AVX-512 BF16 (`vdpbf16ps`: per f32 lane, two bf16 products
//! of a channel pair added to the accumulator).
//!
//! Layouts: the input is HWC in channel pairs, `side x side x pairs(ci)` `u32`s (the
//! even channel in the low half, an odd channel count padded with a zero channel); the
//! weights are `[ky][kx][pairs(ci)][co]` pairs ([`pack_weights`], once at load). The
//! portable version computes exactly what the instruction does, in its order (the odd
//! channel's product first, then the even one's; each bf16 product is exact in f32), so
//! it is the reference the SIMD version is tested against on any machine, and its
//! distance from f32 is measurable where the instruction is missing.

/// f32 to bf16 bits, rounded to nearest, ties to even (the encoder's values are finite).
pub fn bf16_bits(x: f32) -> u16 {
    let b = x.to_bits();
    ((b + 0x7FFF + ((b >> 16) & 1)) >> 16) as u16
}

/// bf16 bits to f32 (exact).
pub fn bf16_value(h: u16) -> f32 {
    f32::from_bits(u32::from(h) << 16)
}

/// Channel pairs of `ci` channels.
pub const fn pairs(ci: usize) -> usize {
    ci.div_ceil(2)
}

fn pair(lo: f32, hi: f32) -> u32 {
    u32::from(bf16_bits(lo)) | (u32::from(bf16_bits(hi)) << 16)
}

/// Packs HWC activations (`pixels x ci` f32) into bf16 channel pairs (`pixels x
/// pairs(ci)` u32).
///
/// # Panics
/// If the lengths disagree (a caller bug: the model sizes its buffers at load).
pub fn pack_activations(input: &[f32], ci: usize, out: &mut [u32]) {
    let cp = pairs(ci);
    assert_eq!(input.len() % ci, 0, "activations are whole pixels");
    assert_eq!(out.len(), input.len() / ci * cp, "packed activations");
    for (px, o) in input.chunks_exact(ci).zip(out.chunks_exact_mut(cp)) {
        for (c, slot) in o.iter_mut().enumerate() {
            let hi = px.get(2 * c + 1).copied().unwrap_or(0.0);
            *slot = pair(px[2 * c], hi);
        }
    }
}

/// Packs `[ky][kx][ci][co]` f32 weights into `[ky][kx][pairs(ci)][co]` bf16 pairs.
pub fn pack_weights(weight: &[f32], ci: usize, co: usize) -> Box<[u32]> {
    assert_eq!(weight.len(), 9 * ci * co, "conv weight");
    let cp = pairs(ci);
    let mut out = vec![0u32; 9 * cp * co];
    for k in 0..9 {
        for c in 0..cp {
            for o in 0..co {
                let at = |c_in: usize| if c_in < ci { weight[(k * ci + c_in) * co + o] } else { 0.0 };
                out[(k * cp + c) * co + o] = pair(at(2 * c), at(2 * c + 1));
            }
        }
    }
    out.into()
}

/// One bf16 convolution's operands (`input` `side x side x cp`, `weight` `[3][3][cp][co]`).
#[derive(Clone, Copy)]
struct Packed<'a> {
    input: &'a [u32],
    side: usize,
    cp: usize,
    weight: &'a [u32],
    bias: &'a [f32],
}

/// `vdpbf16ps` on one lane: the odd channel's product, then the even one's.
#[inline(always)]
fn dot2(acc: f32, x: u32, w: u32) -> f32 {
    let (x0, x1) = (bf16_value(x as u16), bf16_value((x >> 16) as u16));
    let (w0, w1) = (bf16_value(w as u16), bf16_value((w >> 16) as u16));
    (acc + x1 * w1) + x0 * w0
}

fn portable(op: Packed<'_>, out: &mut [f32]) {
    let Packed { input, side, cp, weight, bias } = op;
    let (co, os) = (bias.len(), super::conv_out_side(side));
    for oy in 0..os {
        for ox in 0..os {
            let o = &mut out[(oy * os + ox) * co..(oy * os + ox + 1) * co];
            o.copy_from_slice(bias);
            for ky in 0..3 {
                let iy = (2 * oy + ky) as isize - 1;
                for kx in 0..3 {
                    let ix = (2 * ox + kx) as isize - 1;
                    if iy < 0 || iy >= side as isize || ix < 0 || ix >= side as isize {
                        continue;
                    }
                    let px = &input[(iy as usize * side + ix as usize) * cp..][..cp];
                    let wk = &weight[(ky * 3 + kx) * cp * co..][..cp * co];
                    for (c, &x) in px.iter().enumerate() {
                        for (a, &w) in o.iter_mut().zip(&wk[c * co..(c + 1) * co]) {
                            *a = dot2(*a, x, w);
                        }
                    }
                }
            }
            for a in o.iter_mut() {
                *a = a.max(0.0);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512bf16 {
    //! `PX` neighbouring output pixels x `V` vectors of 16 output channels per block, as
    //! the f32 microkernel, with one `vdpbf16ps` (32 multiply-adds) where it has one FMA.

    use std::arch::x86_64::*;

    use super::Packed;
    // The accumulators are f32 vectors as in the f32 AVX-512 microkernel.
    use crate::inference::kernels::conv::avx512::{bias_rows, store_relu};
    use crate::inference::kernels::conv_out_side;

    const L: usize = 16;

    #[inline(always)]
    fn bh(v: __m512i) -> __m512bh {
        // SAFETY: both are 64-byte plain vectors; the bits are bf16 pairs by construction.
        unsafe { std::mem::transmute::<__m512i, __m512bh>(v) }
    }

    /// `PX` pixels from `ox`; `LEFT` (only with `ox` 0) skips pixel 0's left column
    /// tap, which falls in the padding. As the f32 microkernel's block, whose tap loop
    /// this one repeats on purpose: shared through a closure or a table of taps, the
    /// first pixel that has a tap stops being a constant, the accumulator loop is no
    /// longer unrolled and its vectors leave the registers (tried: the f32 conv3 fell
    /// from 100 % to 56 % of the peak through a closure, every layer to 30 % through a
    /// table).
    #[target_feature(enable = "avx512f,avx512bf16")]
    fn block<const V: usize, const PX: usize, const LEFT: bool>(op: Packed<'_>, out: &mut [f32], oy: usize, ox: usize) {
        let Packed { input, side, cp, weight, bias } = op;
        let co = L * V;
        let os = conv_out_side(side);
        let mut acc = bias_rows::<V, PX>(bias);
        for ky in 0..3 {
            let iy = (2 * oy + ky) as isize - 1;
            if iy < 0 || iy >= side as isize {
                continue;
            }
            for kx in 0..3 {
                let p0 = usize::from(LEFT && kx == 0);
                if p0 >= PX {
                    continue;
                }
                let (first, last) = (2 * (ox + p0) + kx, 2 * (ox + PX - 1) + kx);
                if first == 0 || last > side {
                    continue;
                }
                let x0 = (iy as usize * side + first - 1) * cp;
                let xs = &input[x0..x0 + (2 * (PX - 1 - p0)) * cp + cp];
                let wk = &weight[(ky * 3 + kx) * cp * co..(ky * 3 + kx + 1) * cp * co];
                // Pixel p's pair c is at 2 * (p - p0) * cp + c of `xs`.
                let (wp, xp) = (wk.as_ptr(), xs.as_ptr().wrapping_sub(2 * p0 * cp));
                for c in 0..cp {
                    let mut w = [bh(_mm512_setzero_si512()); V];
                    for (v, wv) in w.iter_mut().enumerate() {
                        // SAFETY: c < cp and v < V, so c * co + L * v + L <= cp * co = wk.len().
                        *wv = bh(unsafe { _mm512_loadu_si512(wp.add(c * co + L * v).cast()) });
                    }
                    for (p, row) in acc.iter_mut().enumerate().skip(p0) {
                        // SAFETY: p0 <= p < PX and c < cp, so 2 * (p - p0) * cp + c < xs.len().
                        let x = bh(_mm512_set1_epi32(unsafe { *xp.wrapping_add(2 * p * cp + c) } as i32));
                        for (a, wv) in row.iter_mut().zip(&w) {
                            *a = _mm512_dpbf16_ps(*a, x, *wv);
                        }
                    }
                }
            }
        }
        store_relu(&acc, &mut out[(oy * os + ox) * co..(oy * os + ox + PX) * co]);
    }

    #[inline(always)]
    fn pixels<const V: usize, const N: usize>(op: Packed<'_>, out: &mut [f32], oy: usize, ox: usize) {
        // SAFETY: the caller is compiled with this block's target features.
        unsafe { if ox == 0 { block::<V, N, true>(op, out, oy, ox) } else { block::<V, N, false>(op, out, oy, ox) } }
    }

    /// The blocks of [`crate::inference::kernels::conv::row_blocks`], as the f32 microkernel.
    #[target_feature(enable = "avx512f,avx512bf16")]
    fn body<const V: usize, const PX: usize>(op: Packed<'_>, out: &mut [f32]) {
        crate::inference::kernels::conv::row_blocks(op.side, PX, |oy, ox, n| match n {
            4 if PX != 4 => pixels::<V, 4>(op, out, oy, ox),
            2 if PX != 2 => pixels::<V, 2>(op, out, oy, ox),
            1 if PX != 1 => pixels::<V, 1>(op, out, oy, ox),
            _ => pixels::<V, PX>(op, out, oy, ox),
        });
    }

    /// The whole convolution (the register blocking of the f32 AVX-512 path).
    #[target_feature(enable = "avx512f,avx512bf16")]
    pub(super) fn run(op: Packed<'_>, out: &mut [f32]) {
        match op.bias.len() {
            32 => body::<2, 12>(op, out),
            _ => body::<4, 6>(op, out),
        }
    }
}

/// Whether this processor has the instruction (AVX-512F and AVX-512 BF16).
pub fn bf16_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512bf16")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `out = relu(conv(input))` in bf16 with f32 sums: `input` `side x side x pairs(ci)`
/// ([`pack_activations`]), `weight` from [`pack_weights`], `bias` `[co]` with `co` 32 or
/// 64, `out` `ceil(side/2)^2 x co` f32. `simd` picks the AVX-512 BF16 kernel where the
/// processor has it; otherwise (or with `simd` false) the portable one, which gives the
/// same sums.
///
/// # Panics
/// If a slice has the wrong length (a caller bug: the model sizes every buffer at load).
pub fn conv3x3_s2_relu_bf16(
    simd: bool,
    input: &[u32],
    side: usize,
    ci: usize,
    weight: &[u32],
    bias: &[f32],
    out: &mut [f32],
) {
    let (co, cp) = (bias.len(), pairs(ci));
    assert!(co == 32 || co == 64, "the convolution is built for the encoder's 32 or 64 output channels, not {co}");
    assert_eq!(input.len(), side * side * cp, "packed conv input");
    assert_eq!(weight.len(), 9 * cp * co, "packed conv weight");
    assert_eq!(out.len(), super::conv_out_side(side).pow(2) * co, "conv output");
    let op = Packed { input, side, cp, weight, bias };
    #[cfg(target_arch = "x86_64")]
    if simd && bf16_available() {
        // SAFETY: `bf16_available()` checked that this processor has AVX-512F and BF16.
        unsafe { avx512bf16::run(op, out) };
        return;
    }
    let _ = simd;
    portable(op, out);
}
