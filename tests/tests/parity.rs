//! Parity: on the same artifact and 100 random masked inputs, the runtime's hand-written
//! kernels (every instruction set this machine has, the portable one always) give the
//! trainer's burn forward pass's z, c, label probabilities and pose within 1e-4
//! relative (the largest difference over the largest magnitude of each quantity).

use runtime_core::Isa;
use shared::SplitMix64;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::spec::Z_DIM;
use shared::{BLOCKSWORLD_GROUPS, ROBOT_GROUPS};
use trainer::Reference;
use trainer::load_runtime_model;

/// The test's inputs need a repeatable stream, not distribution quality.
struct Rng(SplitMix64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0.uniform_f32(0.0, 1.0)
    }
}

const TOLERANCE: f32 = 1e-4;
const INPUTS: usize = 100;

/// `n` masked inputs: a random rectangle of random colour and depth per object, as
/// (NCHW for burn, HWC for the runtime).
fn inputs(side: usize, n: usize, rng: &mut Rng) -> (Vec<f32>, Vec<f32>) {
    let px = side * side;
    let (mut chw, mut hwc) = (vec![0.0; n * 5 * px], vec![0.0; n * 5 * px]);
    for i in 0..n {
        let (x0, y0) = ((rng.next() * side as f32 * 0.7) as usize, (rng.next() * side as f32 * 0.7) as usize);
        let (w, h) = (2 + (rng.next() * side as f32 * 0.3) as usize, 2 + (rng.next() * side as f32 * 0.3) as usize);
        for y in y0..(y0 + h).min(side) {
            for x in x0..(x0 + w).min(side) {
                let p = y * side + x;
                let v = [rng.next(), rng.next(), rng.next(), 0.5 + 0.5 * rng.next(), 1.0];
                for c in 0..5 {
                    chw[i * 5 * px + c * px + p] = v[c];
                    hwc[i * 5 * px + p * 5 + c] = v[c];
                }
            }
        }
    }
    (chw, hwc)
}

struct Worst {
    diff: f32,
    scale: f32,
}

impl Worst {
    fn new() -> Worst {
        Worst { diff: 0.0, scale: 0.0 }
    }
    fn add(&mut self, runtime: &[f32], trainer: &[f32]) {
        assert_eq!(runtime.len(), trainer.len());
        for (a, b) in runtime.iter().zip(trainer) {
            assert!(a.is_finite() && b.is_finite());
            self.diff = self.diff.max((a - b).abs());
            self.scale = self.scale.max(b.abs());
        }
    }
    fn check(&self, what: &str, isa: Isa) {
        let rel = self.diff / self.scale.max(f32::MIN_POSITIVE);
        println!("{isa:?} {what}: max |diff| {:.3e}, max |value| {:.3e}, relative {rel:.2e}", self.diff, self.scale);
        assert!(self.scale > 0.0, "{what}: all zero, nothing compared");
        assert!(rel <= TOLERANCE, "{isa:?} {what}: relative difference {rel:.2e} > {TOLERANCE:e}");
    }
}

fn parity(owned: &OwnedArtifact, seed: u64) {
    let bytes = owned.view().encode_to_vec().unwrap();
    let art = Artifact::decode(&bytes).unwrap();
    let side = usize::from(art.shape.side);
    let reference = Reference::new(&art);
    let (chw, hwc) = inputs(side, INPUTS, &mut Rng(SplitMix64::new(seed)));
    let z_ref = reference.encode(&chw, INPUTS, side);
    let (targets, referents): (Vec<[f32; Z_DIM]>, Vec<[f32; Z_DIM]>) =
        (0..INPUTS).map(|i| (z_ref[i], z_ref[(i + 1) % INPUTS])).unzip();
    let c_ref = reference.relate(&targets, &referents);
    for isa in [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|i| i.available()) {
        let mut model = load_runtime_model(&art, Some(isa)).unwrap();
        let (mut z, mut c, mut gp, mut op, mut pose) =
            (Worst::new(), Worst::new(), Worst::new(), Worst::new(), Worst::new());
        let len = 5 * side * side;
        let zs: Vec<[f32; Z_DIM]> = (0..INPUTS).map(|i| model.encode(&hwc[i * len..(i + 1) * len])).collect();
        for i in 0..INPUTS {
            z.add(&zs[i], &z_ref[i]);
            // Same z into both, so c is compared on its own kernels.
            let ci = model.relate(&targets[i], &referents[i]);
            c.add(&ci, &c_ref[i]);
            for (g, &cg) in c_ref[i].iter().enumerate() {
                gp.add(&model.group_probs(g, cg), &reference.group_probs(g, &[cg])[0]);
            }
            for (k, attr) in art.vocabulary.object_heads.iter().enumerate() {
                let mut out = vec![0.0; attr.label_count()];
                model.object_probs(k, &z_ref[i], &mut out);
                op.add(&out, &reference.object_probs(k, &[z_ref[i]])[0]);
            }
            if art.pose.is_some() {
                let want = reference.pose(&targets[i], &referents[i], &c_ref[i]).unwrap();
                pose.add(&model.pose(&targets[i], &referents[i], &c_ref[i]).unwrap(), &want);
            }
        }
        z.check("z", isa);
        c.check("c", isa);
        gp.check("group probabilities", isa);
        op.check("object probabilities", isa);
        if art.pose.is_some() {
            pose.check("pose", isa);
        }
    }
}

#[test]
fn runtime_equals_trainer_on_the_blocksworld_model_at_64() {
    parity(&OwnedArtifact::random(64, &BLOCKSWORLD_GROUPS, true, 21), 1);
}

#[test]
fn runtime_equals_trainer_on_the_robot_model_at_64() {
    parity(&OwnedArtifact::random(64, &ROBOT_GROUPS, true, 22), 2);
}

#[test]
fn runtime_equals_trainer_at_the_papers_128() {
    parity(&OwnedArtifact::random(128, &BLOCKSWORLD_GROUPS, false, 23), 3);
}

#[test]
fn runtime_equals_trainer_on_quadratic_object_heads() {
    // Each head reads (z[k], z[k]^2): weights `[labels][2]` of both signs, so the
    // square's term matters, and a wrong feature order or a missing square shows.
    let mut a = OwnedArtifact::random(64, &ROBOT_GROUPS, true, 24);
    let mut rng = Rng(SplitMix64::new(25));
    a.object_heads = a
        .vocabulary
        .object_heads
        .iter()
        .map(|h| {
            let n = h.label_count();
            let w: Vec<f32> = (0..2 * n).map(|_| 4.0 * rng.next() - 2.0).collect();
            let b: Vec<f32> = (0..n).map(|_| rng.next() - 0.5).collect();
            shared::artifact::OwnedLayer::new(2, n, &w, &b)
        })
        .collect();
    parity(&a, 6);
}

/// The trained models the repository ships (results/models, made by scripts/train-cpu.sh):
/// trained weights have other scales than random ones.
fn shipped(name: &str) -> OwnedArtifact {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/models").join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    OwnedArtifact::from_view(&Artifact::decode(&bytes).unwrap())
}

#[test]
fn runtime_equals_trainer_on_the_shipped_trained_models() {
    parity(&shipped("blocksworld-full.xnr"), 4);
    parity(&shipped("robot-full.xnr"), 5);
}
