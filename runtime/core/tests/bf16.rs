//! The bf16 path ([`Isa::Avx512Bf16`]): the packing and the portable convolution on any
//! machine; the AVX-512 BF16 kernel against the portable one where the processor has
//! the instruction (skipped elsewhere, saying why). The whole model in bf16 against f32
//! on the committed models and demo sets is `tests/tests/bf16.rs`.

use runtime_core::bf16::{
    bf16_available, bf16_bits, bf16_value, conv3x3_s2_relu_bf16, pack_activations, pack_weights, pairs,
};
use runtime_core::{Isa, conv_out_side, conv3x3_s2_relu};

use testkit::rand_vec;

fn round(v: &[f32]) -> Vec<f32> {
    v.iter().map(|&x| bf16_value(bf16_bits(x))).collect()
}

#[test]
fn rounding_is_to_nearest_even() {
    assert_eq!(bf16_value(bf16_bits(1.0)), 1.0);
    // 1 + 2^-8 lies half-way between 1 and 1 + 2^-7: ties go to the even mantissa (1).
    assert_eq!(bf16_value(bf16_bits(1.0 + 1.0 / 256.0)), 1.0);
    // 1 + 3 * 2^-8 lies half-way between 1 + 2^-7 and 1 + 2^-6: the even one is 1 + 2^-6.
    assert_eq!(bf16_value(bf16_bits(1.0 + 3.0 / 256.0)), 1.0 + 1.0 / 64.0);
    assert_eq!(bf16_value(bf16_bits(-0.3)), -0.30078125);
    for x in rand_vec(1000, 7) {
        assert!((bf16_value(bf16_bits(x)) - x).abs() <= x.abs() / 256.0);
    }
}

#[test]
fn packing_pairs_channels_and_pads_an_odd_count() {
    let px = [1.0f32, 2.0, 3.0, 4.0, 5.0];
    let mut out = [0u32; 3];
    pack_activations(&px, 5, &mut out);
    let halves: Vec<f32> = out.iter().flat_map(|p| [bf16_value(*p as u16), bf16_value((*p >> 16) as u16)]).collect();
    assert_eq!(halves, [1.0, 2.0, 3.0, 4.0, 5.0, 0.0]);
    assert_eq!(pairs(5), 3);
}

/// (side, ci, co) covering both output widths, odd and even sides and channel counts.
const SHAPES: [(usize, usize, usize); 6] = [(8, 5, 32), (7, 3, 32), (9, 64, 64), (16, 32, 64), (34, 5, 32), (3, 5, 64)];

fn case(side: usize, ci: usize, co: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    (rand_vec(side * side * ci, 1), rand_vec(9 * ci * co, 2), rand_vec(co, 3))
}

#[test]
fn the_portable_bf16_convolution_is_the_f32_one_on_rounded_operands() {
    for (side, ci, co) in SHAPES {
        let (input, w, bias) = case(side, ci, co);
        let os = conv_out_side(side);
        let mut want = vec![0.0f32; os * os * co];
        conv3x3_s2_relu(Isa::Portable, &round(&input), side, ci, &round(&w), &bias, &mut want);
        let mut packed = vec![0u32; side * side * pairs(ci)];
        pack_activations(&input, ci, &mut packed);
        let mut got = vec![0.0f32; os * os * co];
        conv3x3_s2_relu_bf16(false, &packed, side, ci, &pack_weights(&w, ci, co), &bias, &mut got);
        for (k, (a, b)) in got.iter().zip(&want).enumerate() {
            // Exact products; only the order of the f32 sums differs.
            assert!((a - b).abs() <= 1e-5 * b.abs().max(1.0), "{side}x{side} {ci}->{co} [{k}]: {a} vs {b}");
        }
    }
}

#[test]
fn the_avx512_bf16_kernel_gives_the_portable_sums() {
    if !bf16_available() {
        eprintln!("skipped: this processor has no AVX-512 BF16 (the portable bf16 path is tested above)");
        return;
    }
    let (mut outputs, mut bitwise) = (0usize, 0usize);
    for (side, ci, co) in SHAPES {
        let (input, w, bias) = case(side, ci, co);
        let os = conv_out_side(side);
        let mut packed = vec![0u32; side * side * pairs(ci)];
        pack_activations(&input, ci, &mut packed);
        let wp = pack_weights(&w, ci, co);
        let (mut simd, mut portable) = (vec![0.0f32; os * os * co], vec![0.0f32; os * os * co]);
        conv3x3_s2_relu_bf16(true, &packed, side, ci, &wp, &bias, &mut simd);
        conv3x3_s2_relu_bf16(false, &packed, side, ci, &wp, &bias, &mut portable);
        for (k, (a, b)) in simd.iter().zip(&portable).enumerate() {
            // The same products in the same order: bit-identical on the AMD machine this was
            // written on; the instruction flushes denormals, which the portable one does not.
            assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "{side}x{side} {ci}->{co} [{k}]: {a} vs {b}");
            outputs += 1;
            bitwise += usize::from(a.to_bits() == b.to_bits());
        }
    }
    eprintln!("the AVX-512 BF16 kernel against the portable one: {bitwise} of {outputs} outputs bit for bit");
}
