//! Fully connected layers: `y = W x + b` with `W` row-major `[outputs][inputs]`, and
//! an optional ReLU. Eight partial sums per row let LLVM vectorise the dot product
//! without reordering a single reduction; eight rows at a time keep eight such chains
//! in flight.

use super::{Isa, madd};

/// Output rows summed together for one input: one chain of eight partial sums per row
/// waits on the multiply-add latency every step, so `ROWS` rows share each load of `x`
/// and keep that many chains in flight.
const ROWS: usize = 8;

/// Rows summed together for a batch of inputs (times the inputs: the chains in flight).
const BATCH_ROWS: usize = 4;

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

/// Rows `o0..o0 + R` of the layer for the `B` inputs `xs`, into `y` (`B` outputs of `m`
/// stacked). Each row's and input's sums are the same ones in the same order whatever
/// `R` and `B`: eight partial sums over the full chunks of eight, then [`finish`].
#[inline(always)]
fn rows<const FMA: bool, const R: usize, const B: usize>(
    weight: &[f32],
    bias: &[f32],
    xs: &[&[f32]; B],
    o0: usize,
    relu: bool,
    y: &mut [f32],
) {
    let (n, m) = (xs[0].len(), bias.len());
    let rows: [&[f32]; R] = std::array::from_fn(|r| &weight[(o0 + r) * n..(o0 + r + 1) * n]);
    let mut lanes = [[[0.0f32; 8]; B]; R];
    for k in (0..n / 8 * 8).step_by(8) {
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
        for (b, (l, xb)) in lr.iter().zip(xs).enumerate() {
            y[b * m + o0 + r] = finish::<FMA>(row, bias[o0 + r], xb, l, relu);
        }
    }
}

/// The whole layer for the `B` inputs stacked in `x`: rows `R` at a time, the rest one
/// by one.
#[inline(always)]
fn layer<const FMA: bool, const R: usize, const B: usize>(
    weight: &[f32],
    bias: &[f32],
    x: &[f32],
    relu: bool,
    y: &mut [f32],
) {
    let (n, m) = (x.len() / B, bias.len());
    let xs: [&[f32]; B] = std::array::from_fn(|b| &x[b * n..(b + 1) * n]);
    let grouped = m / R * R;
    for o0 in (0..grouped).step_by(R) {
        rows::<FMA, R, B>(weight, bias, &xs, o0, relu, y);
    }
    for o in grouped..m {
        rows::<FMA, 1, B>(weight, bias, &xs, o, relu, y);
    }
}

#[inline(always)]
fn body<const FMA: bool>(weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    layer::<FMA, ROWS, 1>(weight, bias, x, relu, y)
}

#[inline(always)]
fn batch_of<const FMA: bool>(weight: &[f32], bias: &[f32], x: &[f32], count: usize, relu: bool, y: &mut [f32]) {
    match count {
        // Each weight row loaded once for all of them: what a frame's objects share in the
        // encoder's first dense layer (1 MiB of weights at 128 x 128).
        4 => layer::<FMA, BATCH_ROWS, 4>(weight, bias, x, relu, y),
        3 => layer::<FMA, BATCH_ROWS, 3>(weight, bias, x, relu, y),
        2 => layer::<FMA, BATCH_ROWS, 2>(weight, bias, x, relu, y),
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
