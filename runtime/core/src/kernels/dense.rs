//! Fully connected layers: `y = W x + b` with `W` row-major `[outputs][inputs]`, and
//! an optional ReLU. Eight partial sums per row let LLVM vectorise the dot product
//! without reordering a single reduction.

use super::{Isa, madd};

#[inline(always)]
fn body<const FMA: bool>(weight: &[f32], bias: &[f32], x: &[f32], relu: bool, y: &mut [f32]) {
    let n = x.len();
    for (o, out) in y.iter_mut().enumerate() {
        let row = &weight[o * n..(o + 1) * n];
        let mut lanes = [0.0f32; 8];
        let mut chunks_w = row.chunks_exact(8);
        let mut chunks_x = x.chunks_exact(8);
        for (w8, x8) in (&mut chunks_w).zip(&mut chunks_x) {
            for k in 0..8 {
                lanes[k] = madd::<FMA>(w8[k], x8[k], lanes[k]);
            }
        }
        let mut s = bias[o];
        for (w, v) in chunks_w.remainder().iter().zip(chunks_x.remainder()) {
            s = madd::<FMA>(*w, *v, s);
        }
        let total = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]));
        let v = s + total;
        *out = if relu { v.max(0.0) } else { v };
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
