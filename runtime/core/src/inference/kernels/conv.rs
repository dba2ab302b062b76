//! 3x3, stride 2, padding 1 convolution followed by ReLU, on HWC activations with
//! weights laid out `[ky][kx][c_in][c_out]` (reordered once at load from the artifact's
//! `[c_out][c_in][ky][kx]`), so the innermost loop runs over contiguous output channels.

use super::{Isa, madd};

/// Output side of a stride-2, pad-1, 3x3 convolution.
pub const fn conv_out_side(side: usize) -> usize {
    side.div_ceil(2)
}

/// One convolution's operands, checked once by [`conv3x3_s2_relu`] and passed down
/// the loops whole (`input` HWC `side x side x ci`, `weight` `[3][3][ci][co]`, `bias` `[co]`).
#[derive(Clone, Copy)]
struct Operands<'a> {
    input: &'a [f32],
    side: usize,
    ci: usize,
    weight: &'a [f32],
    bias: &'a [f32],
}

/// One output pixel, with the output channels in a fixed-size accumulator, which LLVM
/// keeps in vector registers across the whole 3x3 x c_in reduction. Handles padding.
#[inline(always)]
fn pixel<const FMA: bool, const CO: usize>(op: Operands<'_>, out: &mut [f32], oy: usize, ox: usize) {
    let Operands { input, side, ci, weight, bias } = op;
    let os = conv_out_side(side);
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

#[inline(always)]
fn body_fixed<const FMA: bool, const CO: usize>(op: Operands<'_>, out: &mut [f32]) {
    let os = conv_out_side(op.side);
    for oy in 0..os {
        for ox in 0..os {
            pixel::<FMA, CO>(op, out, oy, ox);
        }
    }
}

/// The AVX-512 and AVX2 paths: an explicit register-blocked microkernel, written once
/// and instantiated per instruction set (`L` lanes per vector). A one-pixel loop has
/// only CO / L independent accumulator chains, so it waits on FMA latency; `PX`
/// neighbouring output pixels at once give `PX * CO / L` chains, and each weight vector
/// loaded serves all `PX` pixels.
macro_rules! microkernel {
    ($name:ident, $inner:literal, $outer:literal, $lanes:literal, $vec:ty, $zero:ident, $load:ident, $store:ident,
     $set1:ident, $fmadd:ident, $max:ident) => {
        #[cfg(target_arch = "x86_64")]
        pub(super) mod $name {
            /// Lanes per vector.
            const L: usize = $lanes;

            use std::arch::x86_64::*;

            use super::{Operands, conv_out_side};

            /// `PX` output pixels of row `oy` from `ox` on. `LEFT` (only with `ox` 0):
            /// pixel 0's left column tap falls in the padding and is skipped for it alone.
            /// Callers keep the block's last pixel clear of the right padding (single
            /// pixels there skip the tap for themselves).
            #[target_feature(enable = $inner)]
            fn block<const V: usize, const PX: usize, const LEFT: bool>(
                op: Operands<'_>,
                out: &mut [f32],
                oy: usize,
                ox: usize,
            ) {
                let Operands { input, side, ci, weight, bias } = op;
                let co = L * V;
                let os = conv_out_side(side);
                let mut acc = bias_rows::<V, PX>(bias);
                for ky in 0..3 {
                    let iy = (2 * oy + ky) as isize - 1;
                    if iy < 0 || iy >= side as isize {
                        continue;
                    }
                    // Away from both paddings a row's three column taps are 3 * ci contiguous
                    // inputs per pixel against 3 * ci contiguous weight rows: one reduction.
                    if !LEFT && 2 * (ox + PX - 1) + 2 <= side {
                        let n = 3 * ci;
                        let x0 = (iy as usize * side + 2 * ox - 1) * ci;
                        let xs = &input[x0..x0 + (2 * (PX - 1)) * ci + n];
                        reduce::<V, PX>(&mut acc, &weight[ky * n * co..(ky + 1) * n * co], xs, n, 2 * ci, 0);
                        continue;
                    }
                    for kx in 0..3 {
                        // The first pixel that has this tap.
                        let p0 = usize::from(LEFT && kx == 0);
                        if p0 >= PX {
                            continue;
                        }
                        let (first, last) = (2 * (ox + p0) + kx, 2 * (ox + PX - 1) + kx);
                        if first == 0 || last > side {
                            continue;
                        }
                        let x0 = (iy as usize * side + first - 1) * ci;
                        let xs = &input[x0..x0 + (2 * (PX - 1 - p0)) * ci + ci];
                        let wk = &weight[(ky * 3 + kx) * ci * co..(ky * 3 + kx + 1) * ci * co];
                        reduce::<V, PX>(&mut acc, wk, xs, ci, 2 * ci, p0);
                    }
                }
                store_relu(&acc, &mut out[(oy * os + ox) * co..(oy * os + ox + PX) * co]);
            }

            /// Every pixel's accumulators set to the bias (`L * V` floats).
            #[target_feature(enable = $inner)]
            #[inline]
            pub(in crate::inference::kernels) fn bias_rows<const V: usize, const PX: usize>(
                bias: &[f32],
            ) -> [[$vec; V]; PX] {
                let bias = &bias[..L * V];
                let mut acc: [[$vec; V]; PX] = [[$zero(); V]; PX];
                for row in acc.iter_mut() {
                    for (v, a) in row.iter_mut().enumerate() {
                        // SAFETY: `bias` holds L * V floats, so L from L * v are in it.
                        *a = unsafe { $load(bias.as_ptr().add(L * v)) };
                    }
                }
                acc
            }

            /// `relu(acc)` into `out`, pixel after pixel (`PX * L * V` floats).
            #[target_feature(enable = $inner)]
            #[inline]
            pub(in crate::inference::kernels) fn store_relu<const V: usize, const PX: usize>(
                acc: &[[$vec; V]; PX],
                out: &mut [f32],
            ) {
                let co = L * V;
                let zero = $zero();
                for (row, o) in acc.iter().zip(out[..PX * co].chunks_exact_mut(co)) {
                    for (v, a) in row.iter().enumerate() {
                        // SAFETY: `o` holds `L * V` floats, so L from `L * v` are in it.
                        unsafe { $store(o.as_mut_ptr().add(L * v), $max(*a, zero)) };
                    }
                }
            }

            /// `acc[p] += x_p . W` over `n` inputs for the pixels `p0..PX`: pixel p's inputs
            /// start at `(p - p0) * stride` of `xs`, input j's weights (one vector per V) at
            /// `j * L * V` of `wk`. The slices are checked once here; the loop reads through
            /// their pointers so no check runs per multiply-add.
            #[target_feature(enable = $inner)]
            #[inline]
            fn reduce<const V: usize, const PX: usize>(
                acc: &mut [[$vec; V]; PX],
                wk: &[f32],
                xs: &[f32],
                n: usize,
                stride: usize,
                p0: usize,
            ) {
                let co = L * V;
                assert!(p0 < PX && wk.len() >= n * co && xs.len() >= (PX - 1 - p0) * stride + n, "reduce operands");
                let (wp, xp) = (wk.as_ptr(), xs.as_ptr().wrapping_sub(p0 * stride));
                for j in 0..n {
                    let mut w: [$vec; V] = [$zero(); V];
                    for (v, wv) in w.iter_mut().enumerate() {
                        // SAFETY: j < n and v < V, so j * co + L * v + L <= n * co <= wk.len().
                        *wv = unsafe { $load(wp.add(j * co + L * v)) };
                    }
                    for (p, row) in acc.iter_mut().enumerate().skip(p0) {
                        // SAFETY: p0 <= p < PX and j < n, so the offset from `xs`'s start,
                        // (p - p0) * stride + j, is below (PX - 1 - p0) * stride + n <= xs.len().
                        let x = $set1(unsafe { *xp.wrapping_add(p * stride + j) });
                        for (a, wv) in row.iter_mut().zip(&w) {
                            *a = $fmadd(x, *wv, *a);
                        }
                    }
                }
            }

            /// `N` pixels from `ox`, with the left-padding variant at the row's start.
            #[inline(always)]
            fn run<const V: usize, const N: usize>(op: Operands<'_>, out: &mut [f32], oy: usize, ox: usize) {
                // SAFETY: the callers are compiled with this block's target features.
                unsafe {
                    if ox == 0 { block::<V, N, true>(op, out, oy, ox) } else { block::<V, N, false>(op, out, oy, ox) }
                }
            }

            /// The whole convolution, in the blocks of [`super::row_blocks`].
            #[target_feature(enable = $outer)]
            pub(super) fn body<const V: usize, const PX: usize>(op: Operands<'_>, out: &mut [f32]) {
                super::row_blocks(op.side, PX, |oy, ox, n| match n {
                    4 if PX != 4 => run::<V, 4>(op, out, oy, ox),
                    2 if PX != 2 => run::<V, 2>(op, out, oy, ox),
                    1 if PX != 1 => run::<V, 1>(op, out, oy, ox),
                    _ => run::<V, PX>(op, out, oy, ox),
                });
            }
        }
    };
}

microkernel!(
    avx512,
    "avx512f",
    "avx512f,avx2,fma",
    16,
    __m512,
    _mm512_setzero_ps,
    _mm512_loadu_ps,
    _mm512_storeu_ps,
    _mm512_set1_ps,
    _mm512_fmadd_ps,
    _mm512_max_ps
);
microkernel!(
    avx2,
    "avx2,fma",
    "avx2,fma",
    8,
    __m256,
    _mm256_setzero_ps,
    _mm256_loadu_ps,
    _mm256_storeu_ps,
    _mm256_set1_ps,
    _mm256_fmadd_ps,
    _mm256_max_ps
);

/// How the SIMD kernels cover an output row: blocks of `px` pixels from the first,
/// then of 4, 2 and 1 (so small late layers and a row's last pixels keep enough
/// independent accumulator chains); a block never reaches the right padding, so the
/// last pixel of an odd side goes alone. Calls `block(oy, ox, n)` for each.
#[inline(always)]
pub(super) fn row_blocks(side: usize, px: usize, mut block: impl FnMut(usize, usize, usize)) {
    let os = conv_out_side(side);
    // Pixels clear of the right padding: 2 * ox + 1 <= side - 1.
    let hi = if side >= 2 { (side - 2) / 2 } else { 0 };
    let fits = |ox: usize, n: usize| ox + n - 1 <= hi;
    for oy in 0..os {
        let mut ox = 0;
        while ox < os {
            let n = [px, 4, 2].into_iter().find(|&n| n <= px && fits(ox, n)).unwrap_or(1);
            block(oy, ox, n);
            ox += n;
        }
    }
}

#[inline(always)]
fn dispatch<const FMA: bool>(op: Operands<'_>, out: &mut [f32]) {
    match op.bias.len() {
        32 => body_fixed::<FMA, 32>(op, out),
        _ => body_fixed::<FMA, 64>(op, out),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn body_avx2(op: Operands<'_>, out: &mut [f32]) {
    // 16 ymm registers: 3 pixels x 4 vectors (+ 4 weights) for 32 channels, 1 x 8 for 64.
    match op.bias.len() {
        32 => avx2::body::<4, 3>(op, out),
        _ => avx2::body::<8, 1>(op, out),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn body_avx512(op: Operands<'_>, out: &mut [f32]) {
    match op.bias.len() {
        32 => avx512::body::<2, 12>(op, out),
        _ => avx512::body::<4, 6>(op, out),
    }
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
    let op = Operands { input, side, ci, weight, bias };
    let isa = isa.f32_part();
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX2 and FMA.
            unsafe { body_avx2(op, out) }
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX-512F and FMA.
            unsafe { body_avx512(op, out) }
        }
        _ => dispatch::<false>(op, out),
    }
}
