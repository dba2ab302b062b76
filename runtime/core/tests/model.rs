//! The model's forward pass against an independent naive reference written straight
//! from the artifact's documented layouts (CHW activations, f64): z, c, the label
//! probabilities and the pose agree within 1e-4 relative, on every instruction set.
//! (Parity against the trainer itself waits for the trainer.)

// The references are written as the textbook index formulas on purpose.
#![allow(clippy::needless_range_loop)]

use runtime_core::Isa;
use runtime_core::Model;
use shared::ROBOT_GROUPS;
use shared::artifact::{Artifact, Dense, OwnedArtifact};
use shared::spec::{ENCODER_CHANNELS, Z_DIM};

const SIDE: usize = 32;
const G: usize = 3;

fn dense64(d: &Dense<'_>, x: &[f64], relu: bool) -> Vec<f64> {
    let n = d.inputs as usize;
    (0..d.outputs as usize)
        .map(|o| {
            let mut s = d.bias.get(o).unwrap() as f64;
            for i in 0..n {
                s += d.weight.get(o * n + i).unwrap() as f64 * x[i];
            }
            if relu { s.max(0.0) } else { s }
        })
        .collect()
}

/// Input given HWC (as the runtime takes it); the reference works in CHW.
fn encode64(a: &Artifact<'_>, input_hwc: &[f32]) -> Vec<f64> {
    let mut side = SIDE;
    let mut x: Vec<f64> =
        (0..5 * side * side).map(|k| input_hwc[(k % (side * side)) * 5 + k / (side * side)] as f64).collect();
    for (i, c) in a.encoder.convs.iter().enumerate() {
        let (ci, co) = (ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]);
        let os = side.div_ceil(2);
        let s = side;
        let y = testkit::conv3x3_s2_relu_f64(
            side,
            (ci, co),
            |cc, iy, ix| x[(cc * s + iy) * s + ix],
            |o, cc, ky, kx| c.weight.get(((o * ci + cc) * 3 + ky) * 3 + kx).unwrap() as f64,
            |o| c.bias.get(o).unwrap() as f64,
        );
        x = y;
        side = os;
    }
    let h = dense64(&a.encoder.fc, &x, true);
    dense64(&a.encoder.mu, &h, false)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-4 * b.abs().max(1.0)
}

#[test]
fn forward_matches_the_reference_on_100_inputs() {
    let owned = OwnedArtifact::random(SIDE, &ROBOT_GROUPS, true, 42);
    let bytes = owned.view().encode_to_vec().unwrap();
    let art = Artifact::decode(&bytes).unwrap();
    let isas: Vec<Isa> = [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|i| i.available()).collect();
    let mut models: Vec<Model<SIDE, G>> = isas.iter().map(|&i| Model::load(&art, i).unwrap()).collect();
    let mut seed = 9u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
    for case in 0..100 {
        let input: Vec<f32> = (0..SIDE * SIDE * 5).map(|_| rnd()).collect();
        let other: Vec<f32> = (0..SIDE * SIDE * 5).map(|_| rnd()).collect();
        let zt = encode64(&art, &input);
        let zr = encode64(&art, &other);
        for m in models.iter_mut() {
            let z = m.encode(&input);
            let z2 = m.encode(&other);
            for k in 0..Z_DIM {
                assert!(close(z[k] as f64, zt[k]), "case {case} {:?} z[{k}]: {} vs {}", m.isa(), z[k], zt[k]);
            }
            let c = m.relate(&z, &z2);
            let x: Vec<f64> = zt.iter().chain(&zr).copied().collect();
            for g in 0..G {
                let h = dense64(&art.operators[g].hidden, &x, true);
                let want = dense64(&art.operators[g].mu, &h, false)[0];
                assert!(close(c[g] as f64, want), "case {case} c[{g}]: {} vs {want}", c[g]);
                let logits = dense64(&art.group_heads[g], &[want], false);
                let e: Vec<f64> = logits.iter().map(|l| l.exp()).collect();
                let p = m.group_probs(g, c[g]);
                assert!(close(p[0] as f64, e[0] / (e[0] + e[1])), "case {case} probs");
            }
            let mut probs = [0.0f32; 8];
            let attr = m.object_probs(0, &z, &mut probs[..6]);
            assert_eq!(attr, shared::Attribute::Colour);
            assert!((probs[..6].iter().sum::<f32>() - 1.0).abs() < 1e-5);
            let pose = m.pose(&z, &z, &c).unwrap();
            let p = art.pose.as_ref().unwrap();
            let x: Vec<f64> = zt.iter().chain(&zt).copied().chain(c.iter().map(|v| *v as f64)).collect();
            let h1 = dense64(&p.layers[0], &x, true);
            let h2 = dense64(&p.layers[1], &h1, true);
            let y = dense64(&p.layers[2], &h2, false);
            for i in 0..6 {
                let want = p.out_mean[i] as f64 + p.out_std[i] as f64 * y[i];
                assert!(close(pose[i] as f64, want), "case {case} pose[{i}]: {} vs {want}", pose[i]);
            }
        }
    }
}

#[test]
fn an_artifact_for_other_shapes_is_refused() {
    let bytes = OwnedArtifact::random(64, &ROBOT_GROUPS, false, 1).view().encode_to_vec().unwrap();
    let art = Artifact::decode(&bytes).unwrap();
    assert!(Model::<SIDE, G>::load(&art, Isa::Portable).is_err());
    let m = Model::<64, 3>::load(&art, Isa::Portable).unwrap();
    assert!(m.pose(&[0.0; Z_DIM], &[0.0; Z_DIM], &[0.0; 3]).is_err(), "no pose regressor: a typed error");
}

#[test]
fn a_frame_encoded_together_is_each_object_encoded_alone_bit_for_bit() {
    let owned = OwnedArtifact::random(SIDE, &ROBOT_GROUPS, true, 8);
    let bytes = owned.view().encode_to_vec().unwrap();
    let art = Artifact::decode(&bytes).unwrap();
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let mut m = Model::<SIDE, G>::load(&art, isa).unwrap();
        // Six objects: one batch of four and one of two.
        let inputs: Vec<Vec<f32>> =
            (0..6).map(|k| (0..SIDE * SIDE * 5).map(|i| ((i * 7 + k * 3) % 11) as f32 / 11.0).collect()).collect();
        for n in 1..=inputs.len() {
            let mut z = vec![[0.0f32; Z_DIM]; n];
            m.encode_many(&inputs[..n], &mut z);
            for (k, input) in inputs[..n].iter().enumerate() {
                let alone = m.encode(input);
                assert_eq!(z[k].map(f32::to_bits), alone.map(f32::to_bits), "{isa:?}, {n} objects, object {k}");
            }
        }
    }
}
