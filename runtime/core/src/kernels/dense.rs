//! Fully connected layers: `y = W x + b` with `W` row-major `[outputs][inputs]`, and
//! an optional ReLU. Eight partial sums per row let LLVM vectorise the dot product
//! without reordering a single reduction; eight rows at a time keep eight such chains
//! in flight.

use super::{Isa, madd};

/// Output rows summed together: one chain of eight partial sums per row waits on the
/// multiply-add latency every step, so `ROWS` rows share each load of `x` and keep
/// that many chains in flight. Each row's sums are still the same ones in the same
/// order as a row alone.
const ROWS: usize = 8;

/// Row `o`'s result from its eight partial sums: the remainder past the last full
/// chunk of eight, the bias, the pairwise total, the ReLU.
#[inline(always)]
fn finish<const FMA: bool>(row: &[f32], bias: f32, x: &[f32], lanes: &[f32; 8], relu: bool) -> f32 {
    let full = x.len() / 8 * 8;
    let mut s = bias;
    for (w, v) in row[full..].iter().zip(&x[full..]) {
        s = madd::<FMA>(*w, *v, s);
    }
    let total = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]));
    let v = s + total;
    if relu { v.max(0.0) } else { v }
}

#[inline(always)]
fn body<const FMA: bool>(weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    let n = x.len();
    let full = n / 8 * 8;
    let groups = y.len() / ROWS;
    for g in 0..groups {
        let o0 = g * ROWS;
        let rows: [&[f32]; ROWS] = std::array::from_fn(|r| &weight[(o0 + r) * n..(o0 + r + 1) * n]);
        let mut lanes = [[0.0f32; 8]; ROWS];
        for k in (0..full).step_by(8) {
            let x8: &[f32; 8] = x[k..k + 8].try_into().expect("8 inputs");
            for (l, row) in lanes.iter_mut().zip(&rows) {
                let w8: &[f32; 8] = row[k..k + 8].try_into().expect("8 weights");
                for i in 0..8 {
                    l[i] = madd::<FMA>(w8[i], x8[i], l[i]);
                }
            }
        }
        for (r, (l, row)) in lanes.iter().zip(&rows).enumerate() {
            y[o0 + r] = finish::<FMA>(row, bias[o0 + r], x, l, relu);
        }
    }
    for o in groups * ROWS..y.len() {
        let row = &weight[o * n..(o + 1) * n];
        let mut lanes = [0.0f32; 8];
        for (w8, x8) in row.chunks_exact(8).zip(x.chunks_exact(8)) {
            for k in 0..8 {
                lanes[k] = madd::<FMA>(w8[k], x8[k], lanes[k]);
            }
        }
        y[o] = finish::<FMA>(row, bias[o], x, &lanes, relu);
    }
}

/// Rows a batch step sums together (times the batch's inputs: the chains in flight).
const BATCH_ROWS: usize = 4;

/// `B` inputs stacked in `x` through the layer, each weight row loaded once for all of
/// them: what a frame's objects share in the encoder's first dense layer (1 MiB of
/// weights at 128 x 128, streamed from beyond L2 once per object otherwise). Each
/// input's sums are those of [`body`], in the same order: bit for bit its result.
#[inline(always)]
fn body_batch<const FMA: bool, const B: usize>(weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    let (n, m) = (x.len() / B, bias.len());
    let full = n / 8 * 8;
    let xs: [&[f32]; B] = std::array::from_fn(|b| &x[b * n..(b + 1) * n]);
    let groups = m / BATCH_ROWS;
    for g in 0..groups {
        let o0 = g * BATCH_ROWS;
        let rows: [&[f32]; BATCH_ROWS] = std::array::from_fn(|r| &weight[(o0 + r) * n..(o0 + r + 1) * n]);
        let mut lanes = [[[0.0f32; 8]; B]; BATCH_ROWS];
        for k in (0..full).step_by(8) {
            let x8: [&[f32; 8]; B] = std::array::from_fn(|b| xs[b][k..k + 8].try_into().expect("8 inputs"));
            for (lr, row) in lanes.iter_mut().zip(&rows) {
                let w8: &[f32; 8] = row[k..k + 8].try_into().expect("8 weights");
                for (l, xb) in lr.iter_mut().zip(&x8) {
                    for i in 0..8 {
                        l[i] = madd::<FMA>(w8[i], xb[i], l[i]);
                    }
                }
            }
        }
        for (r, (lr, row)) in lanes.iter().zip(&rows).enumerate() {
            for (b, (l, xb)) in lr.iter().zip(&xs).enumerate() {
                y[b * m + o0 + r] = finish::<FMA>(row, bias[o0 + r], xb, l, relu);
            }
        }
    }
    for o in groups * BATCH_ROWS..m {
        let row = &weight[o * n..(o + 1) * n];
        for (b, xb) in xs.iter().enumerate() {
            let mut lanes = [0.0f32; 8];
            for (w8, x8) in row.chunks_exact(8).zip(xb.chunks_exact(8)) {
                for k in 0..8 {
                    lanes[k] = madd::<FMA>(w8[k], x8[k], lanes[k]);
                }
            }
            y[b * m + o] = finish::<FMA>(row, bias[o], xb, &lanes, relu);
        }
    }
}

#[inline(always)]
fn batch_of<const FMA: bool>(weight: &[f32], bias: &[f32], x: &[f32], count: usize, relu: bool, y: &mut [f32]) {
    match count {
        4 => body_batch::<FMA, 4>(weight, bias, x, relu, y),
        3 => body_batch::<FMA, 3>(weight, bias, x, relu, y),
        2 => body_batch::<FMA, 2>(weight, bias, x, relu, y),
        _ => body::<FMA>(weight, bias, x, relu, y),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn batch_avx2(weight: &[f32], bias: &[f32], x: &[f32], count: usize, relu: bool, y: &mut [f32]) {
    batch_of::<true>(weight, bias, x, count, relu, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn batch_avx512(weight: &[f32], bias: &[f32], x: &[f32], count: usize, relu: bool, y: &mut [f32]) {
    batch_of::<true>(weight, bias, x, count, relu, y)
}

/// Most inputs [`dense_batch`] takes at once.
pub const DENSE_BATCH: usize = 4;

/// `count` (1 to [`DENSE_BATCH`]) inputs stacked in `x` through `y_b = W x_b + b`
/// (then ReLU if `relu`), the outputs stacked in `y`; each equals [`dense`]'s bit for bit.
///
/// # Panics
/// If the lengths disagree or `count` is out of range (a caller bug).
pub fn dense_batch(isa: Isa, weight: &[f32], bias: &[f32], x: &[f32], count: usize, relu: bool, y: &mut [f32]) {
    assert!((1..=DENSE_BATCH).contains(&count), "dense batch of {count}");
    assert_eq!(y.len(), count * bias.len(), "dense batch output");
    assert_eq!(weight.len() * count, x.len() * bias.len(), "dense batch weight");
    let isa = isa.f32_part();
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX2 and FMA.
            unsafe { batch_avx2(weight, bias, x, count, relu, y) }
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX-512F and FMA.
            unsafe { batch_avx512(weight, bias, x, count, relu, y) }
        }
        _ => batch_of::<false>(weight, bias, x, count, relu, y),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn body_avx2(weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    body::<true>(weight, bias, x, relu, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn body_avx512(weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    body::<true>(weight, bias, x, relu, y)
}

/// `y = W x + b`, then ReLU if `relu`.
///
/// # Panics
/// If the slice lengths disagree (a caller bug: the model sizes every buffer at load).
pub fn dense(isa: Isa, weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    assert_eq!(bias.len(), y.len(), "dense bias");
    assert_eq!(weight.len(), x.len() * y.len(), "dense weight");
    let isa = isa.f32_part();
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX2 and FMA.
            unsafe { body_avx2(weight, bias, x, relu, y) }
        }
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 if isa.available() => {
            // SAFETY: `available()` checked that this processor has AVX-512F and FMA.
            unsafe { body_avx512(weight, bias, x, relu, y) }
        }
        _ => body::<false>(weight, bias, x, relu, y),
    }
}
