//! `cargo bench -p runtime --bench encoder`: the encoder at batch 1 and batch 4 (one
//! frame of four objects) at 128 x 128 x 5 and 64 x 64 x 5, on the detected instruction
//! set and on the portable kernels (the baseline, same run); GFLOP/s and the fraction
//! of this machine's FMA peak, measured in the same run by a loop of independent FMAs;
//! each layer alone at both sides; and, when `../shared/anchors/ort_encoder.py` and
//! Python's `onnxruntime` are at hand, ONNX Runtime on the same network, one thread,
//! in the same run, interleaved with ours, best of three, as a ratio (skipped with the
//! reason otherwise).

use std::hint::black_box;
use std::time::Instant;

use runtime_core::Isa;
use runtime_core::Model;
use shared::BLOCKSWORLD_GROUPS;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::spec::{ENCODER_CHANNELS, ENCODER_CONVS, ENCODER_FC, Z_DIM, encoder_flat, side_after};

/// Independent accumulator chains: more than FMA latency x issue width (4 x 2) needs.
const CHAINS: usize = 12;

/// The single-core FMA peak (GFLOP/s) with `isa`'s widest vectors: `CHAINS` independent
/// chains of fused multiply-adds, best of five 100-million-FMA runs after one to warm
/// the clock up.
fn fma_peak(isa: Isa) -> f64 {
    let iters = 100_000_000 / CHAINS;
    let (lanes, best) = match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` checked AVX-512F and FMA (bf16's dense layers are f32).
        Isa::Avx512 | Isa::Avx512Bf16 if isa.available() => (16.0, best_secs(|| unsafe { peak::avx512(iters) })),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `available()` checked AVX2 and FMA.
        Isa::Avx2 if isa.available() => (8.0, best_secs(|| unsafe { peak::avx2(iters) })),
        _ => (1.0, best_secs(|| peak::scalar(iters))),
    };
    2.0 * lanes * (iters * CHAINS) as f64 / best / 1e9
}

/// The best of five timed runs of a peak loop, after one to warm the clock up.
fn best_secs(mut run: impl FnMut() -> f32) -> f64 {
    (0..6)
        .map(|_| {
            let t = Instant::now();
            black_box(run());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::MAX, f64::min)
}

/// [`bench_as`] at side 128 or 64.
fn bench_side(side: usize, isa: Isa, batch: usize, together: bool) -> f64 {
    if side == 128 { bench_as::<128>(isa, batch, together) } else { bench_as::<64>(isa, batch, together) }
}

mod peak {
    #[cfg(target_arch = "x86_64")]
    use std::arch::x86_64::*;

    use super::CHAINS;

    macro_rules! chains {
        ($name:ident, $feat:literal, $vec:ty, $set1:ident, $fmadd:ident, $lanes:ident) => {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = $feat)]
            pub(super) fn $name(iters: usize) -> f32 {
                // Opaque operands, or LLVM folds the chains away.
                let (a, b) = (std::hint::black_box($set1(0.999_99)), std::hint::black_box($set1(1e-7)));
                let mut acc: [$vec; CHAINS] = std::hint::black_box([$set1(1.0); CHAINS]);
                for _ in 0..std::hint::black_box(iters) {
                    for x in acc.iter_mut() {
                        *x = $fmadd(*x, a, b);
                    }
                }
                let mut out = [0.0f32; 16];
                // SAFETY: `out` holds 16 floats, at least one vector's lanes.
                unsafe { $lanes(out.as_mut_ptr(), acc.iter().fold($set1(0.0), |s, x| $fmadd(*x, a, s))) };
                out[0]
            }
        };
    }
    chains!(avx512, "avx512f,fma", __m512, _mm512_set1_ps, _mm512_fmadd_ps, _mm512_storeu_ps);
    chains!(avx2, "avx2,fma", __m256, _mm256_set1_ps, _mm256_fmadd_ps, _mm256_storeu_ps);

    /// `CHAINS` independent chains of `vdpbf16ps` (32 multiply-adds each).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bf16")]
    pub(super) fn avx512bf16(iters: usize) -> f32 {
        let a = _mm512_cvtne2ps_pbh(_mm512_set1_ps(0.5), _mm512_set1_ps(0.5));
        let b = _mm512_cvtne2ps_pbh(_mm512_set1_ps(1e-3), _mm512_set1_ps(1e-3));
        // Opaque operands, or LLVM folds the chains away.
        let (a, b) = (std::hint::black_box(a), std::hint::black_box(b));
        let mut acc = std::hint::black_box([_mm512_set1_ps(1.0); CHAINS]);
        for _ in 0..std::hint::black_box(iters) {
            for x in acc.iter_mut() {
                *x = _mm512_dpbf16_ps(*x, a, b);
            }
        }
        _mm512_reduce_add_ps(acc.iter().fold(_mm512_setzero_ps(), |s, x| _mm512_add_ps(s, *x)))
    }

    pub(super) fn scalar(iters: usize) -> f32 {
        let mut acc = [1.0f32; CHAINS];
        for _ in 0..iters {
            for x in acc.iter_mut() {
                *x = std::hint::black_box(*x).mul_add(0.999_99, 1e-7);
            }
        }
        acc.iter().sum()
    }
}

fn flops(side: usize) -> f64 {
    let mut f = 0.0;
    for i in 0..ENCODER_CONVS {
        let os = side_after(side, i + 1);
        f += 2.0 * (os * os * ENCODER_CHANNELS[i + 1] * ENCODER_CHANNELS[i] * 9) as f64;
    }
    f + 2.0 * (encoder_flat(side) * ENCODER_FC + ENCODER_FC * Z_DIM) as f64
}

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// The encoder on `batch` objects, together (`Model::encode_many`, as the perception
/// cycle runs a frame) or one by one (`Model::encode`).
fn bench_as<const S: usize>(isa: Isa, batch: usize, together: bool) -> f64 {
    let bytes = OwnedArtifact::random(S, &BLOCKSWORLD_GROUPS, false, 1).view().encode_to_vec().unwrap();
    let mut m = Model::<S, 6>::load(&Artifact::decode(&bytes).unwrap(), isa).unwrap();
    let inputs: Vec<Vec<f32>> =
        (0..batch).map(|k| (0..S * S * 5).map(|i| ((i * 7 + k) % 13) as f32 / 13.0).collect()).collect();
    let runs = if S == 128 { 60 } else { 200 };
    let mut z = vec![[0.0f32; Z_DIM]; batch];
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                if together {
                    m.encode_many(black_box(&inputs), &mut z);
                } else {
                    for (x, zk) in inputs.iter().zip(z.iter_mut()) {
                        *zk = m.encode(black_box(x));
                    }
                }
                black_box(&z);
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn row(name: &str, side: usize, batch: usize, secs: f64, peak: f64) {
    let gflops = flops(side) * batch as f64 / secs / 1e9;
    println!("  {name:<34} {:>9.3} ms {gflops:>8.1} GFLOP/s {:>6.1} % of peak", secs * 1e3, 100.0 * gflops / peak);
}

/// Each layer of the encoder at `side` alone (median of 50), so the table shows where
/// the time goes and how far each is from the peak.
fn layers(isa: Isa, side: usize, peak: f64) {
    use runtime_core::{conv_out_side, conv3x3_s2_relu, dense};
    let mut s = side;
    let timed = |f: &mut dyn FnMut()| {
        median(
            (0..50)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        )
    };
    for i in 0..ENCODER_CONVS {
        let (ci, co) = (ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]);
        let input: Vec<f32> = (0..s * s * ci).map(|k| (k % 11) as f32 / 11.0).collect();
        let w: Vec<f32> = (0..9 * ci * co).map(|k| ((k % 7) as f32 - 3.0) / 30.0).collect();
        let b = vec![0.01f32; co];
        let os = conv_out_side(s);
        let mut out = vec![0.0f32; os * os * co];
        let t = timed(&mut || conv3x3_s2_relu(isa, black_box(&input), s, ci, &w, &b, &mut out));
        let g = 2.0 * (os * os * co * ci * 9) as f64 / t / 1e9;
        println!(
            "  conv{} {s:>3}x{s:<3} {ci:>2}->{co:<2} {:>8.4} ms {g:>7.1} GFLOP/s {:>5.1} % of peak",
            i + 1,
            t * 1e3,
            100.0 * g / peak
        );
        s = os;
    }
    for (name, n_in, n_out, relu) in [("fc1", encoder_flat(side), ENCODER_FC, true), ("fc2", ENCODER_FC, Z_DIM, false)]
    {
        let x: Vec<f32> = (0..n_in).map(|k| (k % 5) as f32 / 5.0).collect();
        let w: Vec<f32> = (0..n_in * n_out).map(|k| ((k % 9) as f32 - 4.0) / 90.0).collect();
        let b = vec![0.0f32; n_out];
        let mut y = vec![0.0f32; n_out];
        let t = timed(&mut || dense(isa, &w, &b, black_box(&x), relu, &mut y));
        let g = 2.0 * (n_in * n_out) as f64 / t / 1e9;
        let mib = (n_in * n_out * 4) as f64 / t / (1u64 << 30) as f64;
        println!(
            "  {name}  {n_in:>5} -> {n_out:<4}      {:>8.4} ms {g:>7.1} GFLOP/s {:>5.1} % of peak ({mib:.1} GiB/s of weights)",
            t * 1e3,
            100.0 * g / peak
        );
    }
}

/// ONNX Runtime's medians (ms) at `side`, batch 1 and 4, from the shared script; or why not.
fn onnx_runtime(side: usize) -> Result<[f64; 2], String> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/anchors/ort_encoder.py");
    if !std::path::Path::new(script).exists() {
        return Err(format!("no {script} (a clone without ../shared)"));
    }
    let runs = if side == 128 { "300" } else { "1000" };
    let out = std::process::Command::new("python3")
        .args([script, &side.to_string(), runs])
        .output()
        .map_err(|e| format!("python3: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "the script failed (pip install onnxruntime onnx numpy?): {}",
            err.lines().last().unwrap_or("")
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let pick = |batch: usize| {
        text.lines()
            .find(|l| l.starts_with(&format!("ort {side}x{side} batch {batch}:")))
            .and_then(|l| l.split("median ").nth(1))
            .and_then(|r| r.split(' ').next())
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| format!("no batch-{batch} figure in the script's output: {text}"))
    };
    Ok([pick(1)?, pick(4)?])
}

/// The encoder with bf16 convolutions ([`Isa::Avx512Bf16`], opt-in) at both sides and
/// batches, against the f32 figures `f32s` of the same run; skipped (said so) where the
/// processor lacks the instruction.
fn bf16_rows(f32s: &[[f64; 2]; 2]) {
    if !Isa::Avx512Bf16.available() {
        println!("bf16 convolutions: skipped: this processor has no AVX-512 BF16");
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        let iters = 100_000_000 / CHAINS;
        // SAFETY: `available()` checked AVX-512F and AVX-512 BF16.
        let best = best_secs(|| unsafe { peak::avx512bf16(iters) });
        let g = 2.0 * 32.0 * (iters * CHAINS) as f64 / best / 1e9;
        println!("vdpbf16ps peak of this core, measured now: {g:.1} GFLOP/s (as 32 multiply-adds an instruction)");
    }
    println!("bf16 convolutions (AVX-512 BF16, f32 sums; opt-in: docs/runtime.md), same run:");
    for (k, side) in [128usize, 64].into_iter().enumerate() {
        for (j, batch) in [1, 4].into_iter().enumerate() {
            let t = bench_side(side, Isa::Avx512Bf16, batch, true);
            println!(
                "  {side}x{side} batch {batch}: {:.3} ms, f32 {:.3} ms: f32 / bf16 {:.2}x (above 1: bf16 is faster)",
                t * 1e3,
                f32s[k][j] * 1e3,
                f32s[k][j] / t
            );
        }
    }
}

/// Rounds of the ONNX Runtime comparison: each round times ours and then ONNX
/// Runtime at a side, back to back, and the best of each is compared, so a drift of the
/// machine's speed between them (tens of percent here) cannot make the ratio.
const ROUNDS: usize = 3;

/// The encoder against ONNX Runtime, interleaved, best of [`ROUNDS`], f32 and bf16.
fn onnx_comparison(isa: Isa) {
    println!(
        "ONNX Runtime, one thread, same network, same run, interleaved, best of {ROUNDS} (runtime / ONNX Runtime; below 1 is faster):"
    );
    let bf16 = Isa::Avx512Bf16.available();
    for side in [128usize, 64] {
        let (mut ours, mut half, mut ort) = ([f64::MAX; 2], [f64::MAX; 2], [f64::MAX; 2]);
        for _ in 0..ROUNDS {
            for (j, batch) in [1, 4].into_iter().enumerate() {
                let run = |i: Isa| bench_side(side, i, batch, true);
                ours[j] = ours[j].min(run(isa) * 1e3);
                if bf16 {
                    half[j] = half[j].min(run(Isa::Avx512Bf16) * 1e3);
                }
            }
            match onnx_runtime(side) {
                Ok(o) => (0..2).for_each(|j| ort[j] = ort[j].min(o[j])),
                Err(why) => {
                    println!("  skipped at {side}: {why}");
                    break;
                }
            }
        }
        if ort[0] == f64::MAX {
            continue;
        }
        for (j, batch) in [1, 4].into_iter().enumerate() {
            println!(
                "  {side}x{side} batch {batch}: runtime {:.3} ms, ONNX Runtime {:.3} ms, ratio {:.2}x",
                ours[j],
                ort[j],
                ours[j] / ort[j]
            );
            if bf16 {
                println!("    bf16 convolutions {:.3} ms, ratio {:.2}x", half[j], half[j] / ort[j]);
            }
        }
    }
}

fn main() {
    let isa = Isa::detect();
    let mut peak = fma_peak(isa);
    println!(
        "encoder, one thread, detected {isa:?}; FMA peak of this core, measured now: {peak:.1} GFLOP/s; {:.1} MFLOP per object at 128, {:.1} at 64",
        flops(128) / 1e6,
        flops(64) / 1e6
    );
    let mut ours = [[0.0; 2]; 2];
    for (k, side) in [128usize, 64].into_iter().enumerate() {
        for (j, batch) in [1, 4].into_iter().enumerate() {
            let fast = bench_side(side, isa, batch, true);
            let base = bench_side(side, Isa::Portable, batch, true);
            ours[k][j] = fast;
            row(&format!("{side}x{side} batch {batch}, {isa:?}"), side, batch, fast, peak);
            row(&format!("{side}x{side} batch {batch}, portable (baseline)"), side, batch, base, peak);
            println!("    speed-up over portable, same run: {:.2}x", base / fast);
            if batch > 1 {
                let alone = bench_side(side, isa, batch, false);
                row(&format!("{side}x{side} batch {batch}, one by one"), side, batch, alone, peak);
                println!("    together against one by one, same run: {:.2}x", alone / fast);
            }
        }
    }
    bf16_rows(&ours);
    // Measured again after the encoder runs (a clock that ramped up meanwhile): the best.
    peak = peak.max(fma_peak(isa));
    println!("FMA peak again, after the runs: the best of both, {peak:.1} GFLOP/s, is the peak below");
    for side in [128usize, 64] {
        println!("each layer alone at {side} x {side}, {isa:?}:");
        layers(isa, side, peak);
    }
    onnx_comparison(isa);
}
