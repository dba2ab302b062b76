//! The pose regressor (docs/method.md section 6): with the model frozen, an MLP
//! concat(z_tar, c) -> 256 -> 64 -> 6 learns the gripper pose that makes a relation
//! hold, from the robot demos; MSE on standardised outputs, Adam, 10 epochs.
//!
//! Its inputs are computed by the runtime's own forward pass on the artifact, so the
//! regressor is trained on exactly what the robot will feed it. Examples (ours; the
//! paper does not say which frames): every labelled frame of a demo's first segment,
//! with the task group's `c` set to K's mean for the goal label (what the runtime's
//! `goal_pose` does when asked), mapped to the demo's final gripper pose; and every
//! labelled frame of its last segment, as it is, mapped to that frame's pose.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use burn::tensor::activation::relu;
use rand_core::SeedableRng;
use shared::artifact::{Artifact, OwnedLayer, OwnedPose};
use shared::dataset::{DemoInfo, DemoSet, Split};
use shared::spec::{POSE_HIDDEN, POSE_OUT, Z_DIM};
use shared::{ConceptGroup, Relation};

use crate::evaluation::runtime_model::{RuntimeModel, fill_input_hwc, load_runtime_model};
use crate::net::model::dense_host;
use crate::training::data::shuffle;

/// One example: regressor input and the pose it should give.
#[derive(Clone, Debug)]
pub(crate) struct Example {
    /// concat(z_tar, z_ref, c).
    pub x: Vec<f32>,
    /// x, y, z (m), roll, pitch, yaw (rad).
    pub y: [f32; POSE_OUT],
    /// The demo's task key ("on", "facing", "in").
    pub task: String,
    /// Whether it comes from the demo's first segment (a request made before the move).
    pub before: bool,
}

/// The task a demo teaches: its group and the label it ends in.
pub(crate) fn task_of(demo: &DemoInfo, groups: &[ConceptGroup]) -> Option<(usize, Relation)> {
    let step = demo.plan.iter().rev().find(|s| s.target == demo.target && s.referent == demo.referent)?;
    let g = groups.iter().position(|g| *g == step.group)?;
    Some((g, step.to))
}

/// The examples of the demos of `split` ("train" or "test").
pub(crate) fn examples(model: &mut dyn RuntimeModel, set: &DemoSet, split: Split) -> Vec<Example> {
    let side = model.side();
    let groups = model.groups();
    let mut buf = vec![0.0f32; side * side * 5];
    let mut out = Vec::new();
    for demo in set.index.demos.iter().filter(|d| d.split == split) {
        let Some((g, goal)) = task_of(demo, &groups) else { continue };
        let goal_pose = set.frames.frame(demo.start + demo.frames - 1).pose;
        for t in 0..demo.frames {
            let rec = demo.start + t;
            let frame = set.frames.frame(rec);
            if !frame.labelled {
                continue;
            }
            let raw = set.frames.record(rec);
            if fill_input_hwc(&raw, demo.target, &mut buf) == 0 {
                continue;
            }
            let zt = model.encode(&buf);
            if fill_input_hwc(&raw, demo.referent, &mut buf) == 0 {
                continue;
            }
            let zr = model.encode(&buf);
            let c = model.relate(&zt, &zr);
            let input = |c: &[f32]| zt.iter().chain(&zr).chain(c).copied().collect::<Vec<f32>>();
            let before = t < demo.frames / 2;
            let example = if before {
                // The goal query: c with the task's dimension at K's mean for the goal.
                let mut goal_c = c.clone();
                goal_c[g] = model.label_mean(g, goal);
                Example { x: input(&goal_c), y: goal_pose, task: demo.behaviour.word().into(), before: true }
            } else {
                // c as it is, to the pose holding the target where it is now.
                Example { x: input(&c), y: frame.pose, task: demo.behaviour.word().into(), before: false }
            };
            out.push(example);
        }
    }
    out
}

/// The regressor's network: three dense layers, ReLU between.
#[derive(Module, Debug)]
pub(crate) struct Mlp {
    /// Input first.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// Freshly initialised from `seed` (host-drawn, see [`crate::net::model::init_dense`]),
    /// `inputs` -> 256 -> 64 -> 6.
    pub(crate) fn new(inputs: usize, device: &Device, seed: u64) -> Mlp {
        let widths = [inputs, POSE_HIDDEN[0], POSE_HIDDEN[1], POSE_OUT];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut layers: Vec<Linear> =
            (0..3).map(|i| LinearConfig::new(widths[i], widths[i + 1]).init(device)).collect();
        for l in &mut layers {
            crate::net::model::init_dense(l, &mut rng);
        }
        Mlp { layers }
    }

    /// Standardised outputs for inputs `[n, inputs]`.
    pub(crate) fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mut h = x;
        for (i, l) in self.layers.iter().enumerate() {
            h = l.forward(h);
            if i + 1 < self.layers.len() {
                h = relu(h);
            }
        }
        h
    }
}

/// What `train-pose` did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PoseReport {
    /// Training examples.
    pub train_examples: usize,
    /// Test examples (first segments of the unseen demos).
    pub test_examples: usize,
    /// Epochs.
    pub epochs: u32,
    /// Final training MSE (standardised units).
    pub train_mse: f32,
    /// Per task: MAE per axis (x, y, z in m; roll, pitch, yaw in rad) of the goal pose
    /// predicted, by the runtime, from the unseen demos' first frames.
    pub test_mae: BTreeMap<String, [f32; POSE_OUT]>,
    /// The same for the mean-pose baseline: per task, the training demos' mean goal
    /// pose (angles as circular means), whatever the scene; the regressor must beat it
    /// on every axis that varies.
    pub baseline_mae: BTreeMap<String, [f32; POSE_OUT]>,
    /// The artifact written.
    pub artifact: PathBuf,
}

/// Why `train-pose` failed.
#[derive(Debug)]
pub enum PoseError {
    /// Reading or writing.
    Io(String),
    /// The demo set was refused.
    DemoSet(shared::dataset::DemoSetError),
    /// The artifact.
    Model(String),
    /// The demos gave no examples (not a robot set, or no labelled frames).
    NoExamples,
}

impl std::fmt::Display for PoseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseError::Io(m) | PoseError::Model(m) => f.write_str(m),
            PoseError::DemoSet(e) => write!(f, "{e}"),
            PoseError::NoExamples => f.write_str("the demo set gave no pose examples (is it the robot set?)"),
        }
    }
}

impl std::error::Error for PoseError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PoseError::DemoSet(e) => Some(e),
            _ => None,
        }
    }
}

/// Angle difference wrapped into [-pi, pi].
fn angle_diff(a: f32, b: f32) -> f32 {
    let d = a - b;
    d - (2.0 * std::f32::consts::PI) * (d / (2.0 * std::f32::consts::PI)).round()
}

/// Mean absolute error per axis of `model` on `examples` (angles wrapped).
pub(crate) fn mae(model: &dyn RuntimeModel, examples: &[Example]) -> BTreeMap<String, [f32; POSE_OUT]> {
    let mut sums: BTreeMap<String, ([f64; POSE_OUT], usize)> = BTreeMap::new();
    for e in examples {
        let zt: [f32; Z_DIM] = std::array::from_fn(|i| e.x[i]);
        let zr: [f32; Z_DIM] = std::array::from_fn(|i| e.x[Z_DIM + i]);
        let Ok(p) = model.pose(&zt, &zr, &e.x[2 * Z_DIM..]) else { continue };
        let entry = sums.entry(e.task.clone()).or_insert(([0.0; POSE_OUT], 0));
        for (a, (sum, (&got, &want))) in entry.0.iter_mut().zip(p.iter().zip(&e.y)).enumerate() {
            let d = if a < 3 { got - want } else { angle_diff(got, want) };
            *sum += f64::from(d.abs());
        }
        entry.1 += 1;
    }
    sums.into_iter().map(|(k, (s, n))| (k, std::array::from_fn(|a| (s[a] / n.max(1) as f64) as f32))).collect()
}

/// Per task, the training examples' mean pose (angles as circular means).
fn mean_poses(train: &[Example]) -> BTreeMap<String, [f32; POSE_OUT]> {
    let mut sums: BTreeMap<String, ([f64; POSE_OUT], [f64; POSE_OUT], usize)> = BTreeMap::new();
    for e in train {
        let entry = sums.entry(e.task.clone()).or_insert(([0.0; POSE_OUT], [0.0; POSE_OUT], 0));
        for a in 0..POSE_OUT {
            let y = f64::from(e.y[a]);
            if a < 3 {
                entry.0[a] += y;
            } else {
                entry.0[a] += y.sin();
                entry.1[a] += y.cos();
            }
        }
        entry.2 += 1;
    }
    sums.into_iter()
        .map(|(k, (s, c, n))| {
            let m = std::array::from_fn(|a| if a < 3 { (s[a] / n as f64) as f32 } else { s[a].atan2(c[a]) as f32 });
            (k, m)
        })
        .collect()
}

/// Mean absolute error per axis of the mean-pose baseline on `examples`.
fn baseline_mae(means: &BTreeMap<String, [f32; POSE_OUT]>, examples: &[Example]) -> BTreeMap<String, [f32; POSE_OUT]> {
    let mut sums: BTreeMap<String, ([f64; POSE_OUT], usize)> = BTreeMap::new();
    for e in examples {
        let Some(m) = means.get(&e.task) else { continue };
        let entry = sums.entry(e.task.clone()).or_insert(([0.0; POSE_OUT], 0));
        for (a, (sum, (&got, &want))) in entry.0.iter_mut().zip(m.iter().zip(&e.y)).enumerate() {
            let d = if a < 3 { got - want } else { angle_diff(got, want) };
            *sum += f64::from(d.abs());
        }
        entry.1 += 1;
    }
    sums.into_iter().map(|(k, (s, n))| (k, std::array::from_fn(|a| (s[a] / n.max(1) as f64) as f32))).collect()
}

/// The training targets' per-axis mean and standard deviation (at least 1e-3).
fn standardisation(train: &[Example]) -> ([f32; POSE_OUT], [f32; POSE_OUT]) {
    let n = train.len() as f64;
    let mean: [f32; POSE_OUT] =
        std::array::from_fn(|a| (train.iter().map(|e| f64::from(e.y[a])).sum::<f64>() / n) as f32);
    let std: [f32; POSE_OUT] = std::array::from_fn(|a| {
        let v = train.iter().map(|e| (f64::from(e.y[a] - mean[a])).powi(2)).sum::<f64>() / n;
        (v.sqrt() as f32).max(1e-3)
    });

    (mean, std)
}

/// The regressor fitted to the standardised targets with Adam, batches of 32; its
/// last batch's loss.
fn fit(
    train: &[Example],
    (mean, std): ([f32; POSE_OUT], [f32; POSE_OUT]),
    device: crate::net::device::DeviceChoice,
    seed: u64,
    epochs: u32,
) -> Result<(Mlp, f32), PoseError> {
    let inputs = train[0].x.len();
    let device = device.training_device().map_err(|e| PoseError::Model(e.to_string()))?;
    let mut mlp = Mlp::new(inputs, &device, seed);
    let mut optim = AdamConfig::new().init();
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut last = f32::NAN;
    for epoch in 0..epochs {
        shuffle(&mut order, seed ^ u64::from(epoch).wrapping_mul(0x9E37_79B9));
        for chunk in order.chunks(32) {
            let xs: Vec<f32> = chunk.iter().flat_map(|&i| train[i].x.iter().copied()).collect();
            let mut ys = Vec::with_capacity(chunk.len() * POSE_OUT);
            for &i in chunk {
                ys.extend((0..POSE_OUT).map(|a| (train[i].y[a] - mean[a]) / std[a]));
            }
            let x: Tensor<2> = Tensor::from_data(TensorData::new(xs, [chunk.len(), inputs]), &device);
            let y: Tensor<2> = Tensor::from_data(TensorData::new(ys, [chunk.len(), POSE_OUT]), &device);
            let loss = (mlp.forward(x) - y).powi_scalar(2).mean();
            last = loss.clone().into_scalar::<f32>();
            let grads = GradientsParams::from_grads(loss.backward(), &mlp);
            mlp = optim.step(1e-3, mlp, grads);
        }
    }
    Ok((mlp, last))
}

/// Trains the regressor on the training demos of `demos`, writes it into the artifact
/// (`out`, or in place), and measures it on the test demos with the runtime.
pub fn train_pose(
    artifact: &Path,
    demos: &Path,
    out: Option<&Path>,
    seed: u64,
    epochs: u32,
    device: crate::net::device::DeviceChoice,
) -> Result<PoseReport, PoseError> {
    let bytes = std::fs::read(artifact).map_err(|e| PoseError::Io(format!("{}: {e}", artifact.display())))?;
    // An older format's robot model is upgraded (its old pose regressor dropped).
    let mut owned =
        shared::artifact::upgrade(&bytes).map_err(|e| PoseError::Model(format!("{}: {e}", artifact.display())))?;
    let set = DemoSet::open(demos).map_err(PoseError::DemoSet)?;
    let (train, test) = {
        let view = owned.view();
        let mut model =
            load_runtime_model(&view, None).map_err(|e| PoseError::Model(format!("{}: {e}", artifact.display())))?;
        let train = examples(model.as_mut(), &set, Split::Train);
        let test: Vec<Example> = examples(model.as_mut(), &set, Split::Test).into_iter().filter(|e| e.before).collect();
        (train, test)
    };
    if train.is_empty() {
        return Err(PoseError::NoExamples);
    }
    let (mean, std) = standardisation(&train);
    let (mlp, last) = fit(&train, (mean, std), device, seed, epochs)?;
    let valid = mlp.valid();
    let layers: [OwnedLayer; 3] = std::array::from_fn(|i| {
        let (a, b, w, bias) = dense_host(&valid.layers[i]);
        OwnedLayer::new(a, b, &w, &bias)
    });
    owned.pose = Some(OwnedPose { layers, out_mean: mean, out_std: std });
    let target = out.unwrap_or(artifact).to_path_buf();
    let encoded = owned.view().encode_to_vec().map_err(|e| PoseError::Model(e.to_string()))?;
    std::fs::write(&target, &encoded).map_err(|e| PoseError::Io(format!("{}: {e}", target.display())))?;

    // Measured by the runtime on the artifact as written.
    let back = Artifact::decode(&encoded).map_err(|e| PoseError::Model(e.to_string()))?;
    let runtime = load_runtime_model(&back, None).map_err(|e| PoseError::Model(e.to_string()))?;
    Ok(PoseReport {
        train_examples: train.len(),
        test_examples: test.len(),
        epochs,
        train_mse: last,
        test_mae: mae(runtime.as_ref(), &test),
        baseline_mae: baseline_mae(&mean_poses(&train), &test),
        artifact: target,
    })
}
