//! The kernels against a naive f64 reference (CHW, textbook loops), on every
//! instruction set this processor has; the portable one always runs.

// The references are written as the textbook index formulas on purpose.
#![allow(clippy::needless_range_loop)]

use runtime_core::{DENSE_BATCH, Isa, conv_out_side, conv3x3_s2_relu, dense, dense_batch};

use testkit::rand_vec;

fn isas() -> Vec<Isa> {
    Isa::ALL.into_iter().filter(|i| i.available()).collect()
}

#[test]
fn conv_matches_the_reference() {
    for (side, ci, co) in [
        (8usize, 5usize, 32usize),
        (7, 3, 32),
        (9, 64, 64),
        (16, 32, 64),
        (34, 5, 32),
        (35, 32, 64),
        (3, 5, 64),
        (2, 4, 32),
    ] {
        let input_hwc = rand_vec(side * side * ci, 1);
        // The artifact's layout [co][ci][ky][kx], reordered as the model does.
        let w_art = rand_vec(co * ci * 9, 2);
        let bias = rand_vec(co, 3);
        let mut w = vec![0.0f32; 9 * ci * co];
        for o in 0..co {
            for c in 0..ci {
                for k in 0..9 {
                    w[(k * ci + c) * co + o] = w_art[(o * ci + c) * 9 + k];
                }
            }
        }
        let os = conv_out_side(side);
        let want = testkit::conv3x3_s2_relu_f64(
            side,
            (ci, co),
            |c, y, x| input_hwc[(y * side + x) * ci + c] as f64,
            |o, c, ky, kx| w_art[(o * ci + c) * 9 + ky * 3 + kx] as f64,
            |o| bias[o] as f64,
        );
        for isa in isas() {
            let mut out = vec![0.0f32; os * os * co];
            conv3x3_s2_relu(isa, &input_hwc, side, ci, &w, &bias, &mut out);
            for (k, a) in out.iter().enumerate() {
                // The kernel writes HWC; the oracle answers CHW.
                let b = want[(k % co) * os * os + k / co];
                assert!((*a as f64 - b).abs() < 1e-4, "{isa:?} side {side} ci {ci}: {k}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn dense_matches_the_reference() {
    for (n, m) in [(1024usize, 256usize), (16, 256), (256, 1), (11, 7), (1, 2)] {
        let w = rand_vec(n * m, 4);
        let b = rand_vec(m, 5);
        let x = rand_vec(n, 6);
        for relu in [false, true] {
            for isa in isas() {
                let mut y = vec![0.0f32; m];
                dense(isa, &w, &b, &x, relu, &mut y);
                for o in 0..m {
                    let mut s = b[o] as f64;
                    for i in 0..n {
                        s += w[o * n + i] as f64 * x[i] as f64;
                    }
                    let want = if relu { s.max(0.0) } else { s };
                    assert!((y[o] as f64 - want).abs() < 1e-4, "{isa:?} {n}x{m} row {o}: {} vs {want}", y[o]);
                }
            }
        }
    }
}

#[test]
fn detect_picks_an_available_set() {
    assert!(Isa::detect().available());
    assert!(Isa::Portable.available());
}

#[test]
fn a_batched_dense_layer_is_each_input_alone_bit_for_bit() {
    // Row counts with and without a remainder of the row groups, inputs with and
    // without a remainder of the chunks of eight.
    for (n, m) in [(1024usize, 256usize), (256, 256), (19, 7), (5, 3), (16, 9)] {
        let w = rand_vec(n * m, 4);
        let b = rand_vec(m, 5);
        let x = rand_vec(n * DENSE_BATCH, 6);
        for isa in isas() {
            for count in 1..=DENSE_BATCH {
                for relu in [false, true] {
                    let mut y = vec![0.0f32; count * m];
                    dense_batch(isa, &w, &b, &x[..count * n], count, relu, &mut y);
                    for k in 0..count {
                        let mut alone = vec![0.0f32; m];
                        dense(isa, &w, &b, &x[k * n..(k + 1) * n], relu, &mut alone);
                        let got: Vec<u32> = y[k * m..(k + 1) * m].iter().map(|v| v.to_bits()).collect();
                        let want: Vec<u32> = alone.iter().map(|v| v.to_bits()).collect();
                        assert_eq!(got, want, "{isa:?} {n}->{m} batch {count}, input {k}");
                    }
                }
            }
        }
    }
}
