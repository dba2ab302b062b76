//! `cargo bench -p runtime --bench encoder`: the encoder at batch 1 and batch 4 (one
//! frame of four objects) at 128 x 128 x 5 and 64 x 64 x 5, on the detected instruction
//! set and on the portable kernels (the baseline, same run); GFLOP/s and the fraction
//! of this machine's FMA peak (141 GFLOP/s per core, as measured for the issue).
//! ONNX Runtime here, one thread, 128 x 128 x 5: 0.44 ms at batch 1, 1.43 ms at batch 4.

use std::hint::black_box;
use std::time::Instant;

use runtime::Isa;
use runtime::Model;
use shared::BLOCKSWORLD_GROUPS;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::spec::{ENCODER_CHANNELS, ENCODER_CONVS, ENCODER_FC, Z_DIM, encoder_flat, side_after};

const PEAK_GFLOPS: f64 = 141.0;

fn flops(side: usize) -> f64 {
    let mut f = 0.0;
    for i in 0..ENCODER_CONVS {
        let os = side_after(side, i + 1);
        f += 2.0 * (os * os * ENCODER_CHANNELS[i + 1] * ENCODER_CHANNELS[i] * 9) as f64;
    }
    f + 2.0 * (encoder_flat(side) * ENCODER_FC + ENCODER_FC * Z_DIM) as f64
}

fn bench<const S: usize>(isa: Isa, batch: usize) -> f64 {
    let bytes = OwnedArtifact::random(S, &BLOCKSWORLD_GROUPS, false, 1).view().encode_to_vec().unwrap();
    let mut m = Model::<S, 6>::load(&Artifact::decode(&bytes).unwrap(), isa).unwrap();
    let inputs: Vec<Vec<f32>> =
        (0..batch).map(|k| (0..S * S * 5).map(|i| ((i * 7 + k) % 13) as f32 / 13.0).collect()).collect();
    let mut times = Vec::new();
    for _ in 0..30 {
        let t = Instant::now();
        for x in &inputs {
            black_box(m.encode(black_box(x)));
        }
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn row(name: &str, side: usize, batch: usize, secs: f64) {
    let gflops = flops(side) * batch as f64 / secs / 1e9;
    println!("{name:<34} {:>9.3} ms {gflops:>8.1} GFLOP/s {:>6.1} % of peak", secs * 1e3, 100.0 * gflops / PEAK_GFLOPS);
}

/// Each convolution of the 128 x 128 encoder alone (median of 30), so the table shows
/// where the time goes.
fn layers(isa: Isa) {
    use runtime::{conv_out_side, conv3x3_s2_relu};
    let mut side = 128;
    for i in 0..ENCODER_CONVS {
        let (ci, co) = (ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]);
        let input: Vec<f32> = (0..side * side * ci).map(|k| (k % 11) as f32 / 11.0).collect();
        let w: Vec<f32> = (0..9 * ci * co).map(|k| ((k % 7) as f32 - 3.0) / 30.0).collect();
        let b = vec![0.01f32; co];
        let os = conv_out_side(side);
        let mut out = vec![0.0f32; os * os * co];
        let mut t = Vec::new();
        for _ in 0..30 {
            let t0 = Instant::now();
            conv3x3_s2_relu(isa, black_box(&input), side, ci, &w, &b, &mut out);
            t.push(t0.elapsed().as_secs_f64());
        }
        t.sort_by(f64::total_cmp);
        let f = 2.0 * (os * os * co * ci * 9) as f64;
        println!(
            "  conv{} {side:>3}x{side:<3} {ci:>2}->{co:<2} {:>7.3} ms {:>6.1} GFLOP/s",
            i + 1,
            t[15] * 1e3,
            f / t[15] / 1e9
        );
        side = os;
    }
}

fn main() {
    let isa = Isa::detect();
    println!("encoder, one thread, detected {isa:?}; {:.1} MFLOP per object at 128", flops(128) / 1e6);
    for batch in [1, 4] {
        let fast = bench::<128>(isa, batch);
        let base = bench::<128>(Isa::Portable, batch);
        row(&format!("128x128 batch {batch}, {isa:?}"), 128, batch, fast);
        row(&format!("128x128 batch {batch}, portable (baseline)"), 128, batch, base);
        println!("  speed-up over portable, same run: {:.2}x", base / fast);
    }
    if isa == Isa::Avx512 && Isa::Avx2.available() {
        let t = bench::<128>(Isa::Avx2, 1);
        row("128x128 batch 1, Avx2", 128, 1, t);
    }
    for batch in [1, 4] {
        let fast = bench::<64>(isa, batch);
        row(&format!("64x64 batch {batch}, {isa:?}"), 64, batch, fast);
    }
    println!("per convolution at 128 x 128, {isa:?}:");
    layers(isa);
}
