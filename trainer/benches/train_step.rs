//! Milliseconds per training step (forward, loss, backward, Adam) with the default
//! backend (burn flex), on random inputs of the right shapes:
//!
//! - `reference`: the configuration the PyTorch figure was measured on (32 pairs = 64
//!   images at 64 x 64, the full 64-wide decoder at 64 x 64);
//! - `cpu`: the cpu profile's step (8 scenes = 32 images, 96 pairs, 64 x 64 input, a
//!   32-wide decoder at 32 x 32);
//! - `paper`: the paper profile's step (32 pairs = 64 images at 128 x 128, full decoder).
//!
//! `cargo bench -p trainer --bench train_step [-- --quick]` (quick: 2 steps each and
//! no paper profile). Prints the medians and, when python3 has torch, the ratio to the
//! same network's PyTorch step measured in the same run by
//! `../shared/anchors/train_step.py` (`XNR_ANCHORS` to point elsewhere); otherwise it
//! says why it skipped. `cpu-old` is the cpu profile's step before the models issue
//! (32-wide decoder at 32 x 32), `cpu-64x16` the one it chose (16 wide at 64 x 64).

use std::time::Instant;

use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use burn::tensor::Distribution;
use trainer::Batch;
use trainer::{Net, NetConfig};
use trainer::{Weights, loss_terms};

struct Case {
    name: &'static str,
    side: usize,
    decoder_side: usize,
    decoder_width: usize,
    images: usize,
    pairs: usize,
    steps: usize,
}

fn run(case: &Case) -> Vec<f64> {
    let device = Device::flex().autodiff();
    let cfg = NetConfig {
        side: case.side,
        groups: 6,
        object_heads: vec![6, 6, 2],
        quadratic_heads: false,
        decoder_side: case.decoder_side,
        decoder_width: case.decoder_width,
    };
    let mut net = Net::new(&cfg, &device, 1);
    let mut optim = AdamConfig::new().init();
    let mut batch = Batch::default();
    batch.n = case.images;
    batch.object_labels = (0..case.images).map(|i| [(i % 6) as i8, (i % 3) as i8, (i % 2) as i8, -1]).collect();
    batch.target = (0..case.pairs).map(|p| (p % case.images) as i64).collect();
    batch.referent = (0..case.pairs).map(|p| ((p + 1) % case.images) as i64).collect();
    batch.pair_labels = (0..case.pairs).map(|p| [(p % 2) as i8, -1, 1, 0, -1, (p % 2) as i8]).collect();
    let idx = |v: &[i64]| Tensor::<1, Int>::from_data(TensorData::new(v.to_vec(), [v.len()]), &device);
    let mut times = Vec::new();
    for step in 0..case.steps + 1 {
        let x: Tensor<4> =
            Tensor::random([case.images, 5, case.side, case.side], Distribution::Uniform(0.0, 1.0), &device);
        let t: Tensor<4> = Tensor::random(
            [case.images, 5, case.decoder_side, case.decoder_side],
            Distribution::Uniform(0.0, 1.0),
            &device,
        );
        let t0 = Instant::now();
        let f = net.forward(
            x,
            idx(&batch.target),
            idx(&batch.referent),
            Some(step as u64),
            Some(case.decoder_side),
            trainer::HeadInput::Sample,
        );
        let loss = loss_terms(&f, &batch, Some(t), Weights::paper(shared::artifact::Ablation::Full));
        let _ = loss.total.clone().into_scalar::<f32>();
        let grads = GradientsParams::from_grads(loss.total.backward(), &net);
        net = optim.step(1e-3, net, grads);
        // The first step includes one-time allocations; it is not timed.
        if step > 0 {
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    times
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let steps = if quick { 2 } else { 5 };
    let mut cases = vec![
        Case { name: "reference", side: 64, decoder_side: 64, decoder_width: 64, images: 64, pairs: 32, steps },
        Case {
            name: "cpu-old",
            side: 64,
            decoder_side: 32,
            decoder_width: 32,
            images: 32,
            pairs: 96,
            steps: steps * 2,
        },
        Case {
            name: "cpu-64x16",
            side: 64,
            decoder_side: 64,
            decoder_width: 16,
            images: 32,
            pairs: 96,
            steps: steps * 2,
        },
        Case {
            name: "cpu-64x24",
            side: 64,
            decoder_side: 64,
            decoder_width: 24,
            images: 32,
            pairs: 96,
            steps: steps * 2,
        },
    ];
    if !quick {
        cases.push(Case {
            name: "paper",
            side: 128,
            decoder_side: 128,
            decoder_width: 64,
            images: 64,
            pairs: 32,
            steps: 2,
        });
    }
    println!("{:<10} {:>7} {:>7} {:>6} {:>10} {:>10}", "case", "images", "pairs", "steps", "median ms", "min ms");
    let mut reference = f64::NAN;
    for c in &cases {
        let mut t = run(c);
        t.sort_by(f64::total_cmp);
        let median = t[t.len() / 2];
        if c.name == "reference" {
            reference = median;
        }
        println!("{:<10} {:>7} {:>7} {:>6} {:>10.0} {:>10.0}", c.name, c.images, c.pairs, t.len(), median, t[0]);
    }
    if reference.is_finite() {
        match pytorch_reference() {
            Ok(torch_ms) => println!(
                "PyTorch, same run (../shared/anchors/train_step.py 64 2 steps 32 5): median {torch_ms:.0} ms; burn flex / PyTorch: {:.2}x",
                reference / torch_ms
            ),
            Err(why) => println!("PyTorch, same run: skipped ({why}); the trainer issue measured 1200-1600 ms"),
        }
    }
}

/// The median step of the PyTorch anchor on the reference configuration (64 x 64,
/// 2 threads, 32 pairs, 5 channels), run now so the ratio is of one run.
fn pytorch_reference() -> Result<f64, String> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let anchors =
        std::env::var_os("XNR_ANCHORS").map(std::path::PathBuf::from).unwrap_or_else(|| root.join("shared/anchors"));
    let script = anchors.join("train_step.py");
    if !script.is_file() {
        return Err(format!("{} not found (set XNR_ANCHORS)", script.display()));
    }
    let probe = std::process::Command::new("python3").args(["-c", "import torch"]).output();
    match probe {
        Ok(o) if o.status.success() => {}
        Ok(_) => return Err("python3 has no torch module".into()),
        Err(e) => return Err(format!("python3: {e}")),
    }
    let out = std::process::Command::new("python3")
        .current_dir(&anchors)
        .args(["train_step.py", "64", "2", "10", "32", "5"])
        .output()
        .map_err(|e| format!("python3 train_step.py: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .find(|l| l.starts_with("RESULT"))
        .and_then(|l| l.split_whitespace().find_map(|w| w.strip_prefix("median_ms=")))
        .and_then(|v| v.parse::<f64>().ok())
        .ok_or_else(|| format!("no RESULT line from train_step.py: {}", String::from_utf8_lossy(&out.stderr)))
}
