//! The trained model's forward pass at compile-time shapes `Spec<SIDE, G>`: encoder
//! (mean of `z`, as at run time), relational operators (mean of `c`), the label heads
//! and the pose regressor. Weights are copied once from an artifact into buffers sized
//! by the spec (reordered for the kernels); every forward call then works in those
//! buffers and allocates nothing.

use shared::artifact::{Artifact, ArtifactError, Conv, Dense, F32s, GroupGaussians};
use shared::spec::{
    ENCODER_CHANNELS, ENCODER_CONVS, ENCODER_FC, OPERATOR_HIDDEN, POSE_HIDDEN, POSE_OUT, Spec, Z_DIM, encoder_flat,
    side_after,
};
use shared::{Attribute, ConceptGroup, Relation};

use crate::inference::kernels::{
    DENSE_BATCH, conv3x3_s2_relu_bf16, dense_batch, pack_activations, pack_weights, pairs,
};
use crate::{Isa, conv3x3_s2_relu, dense};

/// Why an artifact cannot run in this build.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// The artifact is invalid or for other shapes.
    Artifact(ArtifactError),
    /// It has no pose regressor (run `trainer train-pose`).
    NoPoseRegressor,
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Artifact(e) => write!(f, "{e}"),
            LoadError::NoPoseRegressor => f.write_str("artifact has no pose regressor (run `trainer train-pose`)"),
        }
    }
}

impl std::error::Error for LoadError {}

impl From<ArtifactError> for LoadError {
    fn from(e: ArtifactError) -> Self {
        LoadError::Artifact(e)
    }
}

/// A dense layer's weights, owned.
#[derive(Clone, Debug)]
struct Layer {
    weight: Box<[f32]>,
    bias: Box<[f32]>,
}

fn owned(f: F32s<'_>) -> Box<[f32]> {
    f.iter().collect()
}

impl Layer {
    fn from(d: &Dense<'_>) -> Layer {
        Layer { weight: owned(d.weight), bias: owned(d.bias) }
    }

    fn run(&self, isa: Isa, x: &[f32], relu: bool, y: &mut [f32]) {
        dense(isa, &self.weight, &self.bias, x, relu, y);
    }
}

/// The model of `Spec<SIDE, G>`, ready to run.
pub struct Model<const SIDE: usize, const G: usize> {
    isa: Isa,
    groups: [ConceptGroup; G],
    convs: Vec<Layer>,
    fc: Layer,
    mu: Layer,
    ops: Vec<(Layer, Layer)>,
    group_heads: Vec<Layer>,
    object_heads: Vec<(Attribute, Layer)>,
    pose: Option<([Layer; 3], [f32; POSE_OUT], [f32; POSE_OUT])>,
    k: Vec<GroupGaussians>,
    s_stat: [f32; G],
    s_mov: [f32; G],
    ping: Box<[f32]>,
    pong: Box<[f32]>,
    /// The last convolution's output of up to `DENSE_BATCH` objects (slot 0 for
    /// `encode`), the first dense layer's input.
    flats: Box<[f32]>,
    bf16: Option<Bf16Convs>,
}

/// The convolutions' weights in bf16 pairs and the packed input of the layer at hand,
/// for [`Isa::Avx512Bf16`].
struct Bf16Convs {
    weights: Vec<Box<[u32]>>,
    packed: Box<[u32]>,
}

impl Bf16Convs {
    fn new(convs: &[Layer], side: usize) -> Bf16Convs {
        let weights = convs
            .iter()
            .enumerate()
            .map(|(i, l)| pack_weights(&l.weight, ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]))
            .collect();
        let largest = (0..ENCODER_CONVS).map(|i| side_after(side, i).pow(2) * pairs(ENCODER_CHANNELS[i])).max();
        Bf16Convs { weights, packed: vec![0; largest.unwrap_or(0)].into() }
    }
}

/// Encoder convolution `i` in the kernels' order: the artifact's `[co][ci][ky][kx]` as
/// `[ky][kx][ci][co]`.
fn hwc_conv(i: usize, c: &Conv<'_>) -> Layer {
    let (ci, co) = (ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]);
    let mut w = vec![0.0f32; 9 * ci * co];
    for o in 0..co {
        for c_in in 0..ci {
            for k in 0..9 {
                w[(k * ci + c_in) * co + o] = c.weight.get((o * ci + c_in) * 9 + k).unwrap_or(0.0);
            }
        }
    }
    Layer { weight: w.into(), bias: owned(c.bias) }
}

/// The encoder's dense layer over the kernels' H, W, C order: the artifact flattens
/// channel-major (C, H, W).
fn hwc_fc<const SIDE: usize>(fc: &Dense<'_>) -> Layer {
    let s = side_after(SIDE, ENCODER_CONVS);
    let ch = ENCODER_CHANNELS[ENCODER_CONVS];
    let flat = ch * s * s;
    let mut fcw = vec![0.0f32; flat * ENCODER_FC];
    for o in 0..ENCODER_FC {
        for c in 0..ch {
            for p in 0..s * s {
                fcw[o * flat + p * ch + c] = fc.weight.get(o * flat + c * s * s + p).unwrap_or(0.0);
            }
        }
    }
    Layer { weight: fcw.into(), bias: owned(fc.bias) }
}

impl<const SIDE: usize, const G: usize> Model<SIDE, G> {
    /// Floats of one object's input (HWC: R, G, B, depth, mask per pixel).
    pub const INPUT_LEN: usize = Spec::<SIDE, G>::INPUT_LEN;

    /// Loads an artifact (validated again by `decode`) for this build's shapes.
    pub fn load(artifact: &Artifact<'_>, isa: Isa) -> Result<Self, LoadError> {
        artifact.check_spec::<SIDE, G>()?;
        let groups = std::array::from_fn(|g| artifact.vocabulary.groups[g]);
        let e = &artifact.encoder;
        let convs: Vec<Layer> = e.convs.iter().enumerate().map(|(i, c)| hwc_conv(i, c)).collect();
        let fc = hwc_fc::<SIDE>(&e.fc);
        let ops = artifact.operators.iter().map(|o| (Layer::from(&o.hidden), Layer::from(&o.mu))).collect();
        let group_heads = artifact.group_heads.iter().map(Layer::from).collect();
        let object_heads = artifact
            .vocabulary
            .object_heads
            .iter()
            .zip(&artifact.object_heads)
            .map(|(a, d)| (*a, Layer::from(d)))
            .collect();
        let pose =
            artifact.pose.as_ref().map(|p| (std::array::from_fn(|i| Layer::from(&p.layers[i])), p.out_mean, p.out_std));
        let k = artifact.gaussians.iter().cloned().collect();
        let s_stat = std::array::from_fn(|g| artifact.movement.stationary[g]);
        let s_mov = std::array::from_fn(|g| artifact.movement.moving[g]);
        let largest =
            (0..ENCODER_CONVS).map(|i| side_after(SIDE, i + 1).pow(2) * ENCODER_CHANNELS[i + 1]).max().unwrap_or(0);
        Ok(Model {
            isa,
            groups,
            fc,
            mu: Layer::from(&e.mu),
            ops,
            group_heads,
            object_heads,
            pose,
            k,
            s_stat,
            s_mov,
            ping: vec![0.0; largest.max(ENCODER_FC)].into(),
            pong: vec![0.0; largest.max(ENCODER_FC)].into(),
            flats: vec![0.0; DENSE_BATCH * encoder_flat(SIDE)].into(),
            bf16: (isa == Isa::Avx512Bf16).then(|| Bf16Convs::new(&convs, SIDE)),
            convs,
        })
    }

    /// The instruction set in use.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// The concept group of each `c` dimension.
    pub fn groups(&self) -> &[ConceptGroup; G] {
        &self.groups
    }

    /// The mean of `z` for one object's input (`INPUT_LEN` floats, HWC).
    pub fn encode(&mut self, input: &[f32]) -> [f32; Z_DIM] {
        self.convolve(input, 0);
        let mut hidden = [0.0f32; ENCODER_FC];
        self.fc.run(self.isa, &self.flats[..encoder_flat(SIDE)], true, &mut hidden);
        let mut z = [0.0f32; Z_DIM];
        self.mu.run(self.isa, &hidden, false, &mut z);
        z
    }

    /// The means of `z` for a frame's objects, `z[k]` for `inputs[k]`: each object
    /// through the convolutions alone (their blocking keeps each at the FMA peak:
    /// docs/runtime.md), then up to [`DENSE_BATCH`] objects through the first dense
    /// layer together, so its weights are read once for them. Each `z[k]` is
    /// [`Model::encode`]'s bit for bit.
    ///
    /// # Panics
    /// If `z` is shorter than `inputs` or an input has the wrong length (a caller bug).
    pub fn encode_many<T: AsRef<[f32]>>(&mut self, inputs: &[T], z: &mut [[f32; Z_DIM]]) {
        assert!(z.len() >= inputs.len(), "a z for every input");
        let flat = encoder_flat(SIDE);
        for (chunk, zs) in inputs.chunks(DENSE_BATCH).zip(z.chunks_mut(DENSE_BATCH)) {
            for (b, input) in chunk.iter().enumerate() {
                self.convolve(input.as_ref(), b);
            }
            let n = chunk.len();
            let mut hidden = [0.0f32; ENCODER_FC * DENSE_BATCH];
            let fc = &self.fc;
            dense_batch(
                self.isa,
                &fc.weight,
                &fc.bias,
                &self.flats[..n * flat],
                n,
                true,
                &mut hidden[..n * ENCODER_FC],
            );
            for (b, zb) in zs.iter_mut().take(n).enumerate() {
                self.mu.run(self.isa, &hidden[b * ENCODER_FC..(b + 1) * ENCODER_FC], false, zb);
            }
        }
    }

    /// The convolutions on one input; the last one writes its result (HWC, flattened)
    /// into slot `slot` of `flats`, where the dense layers read it.
    fn convolve(&mut self, input: &[f32], slot: usize) {
        let flat = encoder_flat(SIDE);
        let mut side = SIDE;
        for (i, layer) in self.convs.iter().enumerate() {
            let (ci, co) = (ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1]);
            let os = side.div_ceil(2);
            let src: &[f32] = if i == 0 { input } else { &self.ping[..side * side * ci] };
            let out = if i + 1 == ENCODER_CONVS {
                &mut self.flats[slot * flat..(slot + 1) * flat]
            } else {
                &mut self.pong[..os * os * co]
            };
            match &mut self.bf16 {
                Some(b) => {
                    let packed = &mut b.packed[..side * side * pairs(ci)];
                    pack_activations(src, ci, packed);
                    conv3x3_s2_relu_bf16(true, packed, side, ci, &b.weights[i], &layer.bias, out);
                }
                None => conv3x3_s2_relu(self.isa, src, side, ci, &layer.weight, &layer.bias, out),
            }
            std::mem::swap(&mut self.ping, &mut self.pong);
            side = os;
        }
    }

    /// The mean of `c` for (target, referent).
    pub fn relate(&self, target: &[f32; Z_DIM], referent: &[f32; Z_DIM]) -> [f32; G] {
        let mut x = [0.0f32; 2 * Z_DIM];
        x[..Z_DIM].copy_from_slice(target);
        x[Z_DIM..].copy_from_slice(referent);
        let mut c = [0.0f32; G];
        let mut hidden = [0.0f32; OPERATOR_HIDDEN];
        for (g, (h, mu)) in self.ops.iter().enumerate() {
            h.run(self.isa, &x, true, &mut hidden);
            let mut out = [0.0f32; 1];
            mu.run(self.isa, &hidden, false, &mut out);
            c[g] = out[0];
        }
        c
    }

    /// Group `g`'s label probabilities from `c[g]` (softmax of its `Linear(1, 2)` head).
    pub fn group_probs(&self, g: usize, c: f32) -> [f32; 2] {
        let mut logits = [0.0f32; 2];
        self.group_heads[g].run(self.isa, &[c], false, &mut logits);
        softmax2(logits)
    }

    /// How many object heads the model has.
    pub fn object_heads(&self) -> usize {
        self.object_heads.len()
    }

    /// The attribute object head `k` predicts.
    ///
    /// # Panics
    /// If `k` is not below [`Model::object_heads`].
    pub fn object_head(&self, k: usize) -> Attribute {
        self.object_heads[k].0
    }

    /// Object head `k`'s label probabilities from its dimension of `z` into `out`
    /// (one per label of its attribute); returns the attribute. A quadratic head reads
    /// the dimension and its square (`shared::spec::head_features`).
    pub fn object_probs(&self, k: usize, z: &[f32; Z_DIM], out: &mut [f32]) -> Attribute {
        let (attr, head) = &self.object_heads[k];
        let inputs = head.weight.len() / head.bias.len().max(1);
        let (x, n) = shared::spec::head_features(z[shared::spec::attribute_dim(*attr)], inputs);
        head.run(self.isa, &x[..n], false, out);
        let m = out.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let mut sum = 0.0;
        for v in out.iter_mut() {
            *v = (*v - m).exp();
            sum += *v;
        }
        for v in out.iter_mut() {
            *v /= sum;
        }
        *attr
    }

    /// The symbol K gives `c[g]` ([`GroupGaussians::decide`]), `None` for unknown.
    pub fn symbol(&self, g: usize, c: f32) -> Option<Relation> {
        self.k[g].decide(c).map(|i| self.groups[g].labels()[i])
    }

    /// K of group `g`.
    pub fn gaussians(&self, g: usize) -> &GroupGaussians {
        &self.k[g]
    }

    /// K's mean for a label of group `g`.
    pub fn label_mean(&self, g: usize, label: Relation) -> f32 {
        self.k[g].labels[label.index()].mean
    }

    /// The movement test's log-likelihood ratio `ln N(c1 | c0, S_mov) - ln N(c1 | c0,
    /// S_stat)`: positive when the pair's change looks like movement.
    pub fn movement_llr(&self, c0: &[f32; G], c1: &[f32; G]) -> f32 {
        let mut llr = 0.0;
        for g in 0..G {
            let d2 = (c1[g] - c0[g]) * (c1[g] - c0[g]);
            llr += -0.5 * (d2 / self.s_mov[g] + self.s_mov[g].ln()) + 0.5 * (d2 / self.s_stat[g] + self.s_stat[g].ln());
        }
        llr
    }

    /// The movement test: is `N(c1 | c0, S_mov)` more likely than `N(c1 | c0, S_stat)`?
    pub fn moving(&self, c0: &[f32; G], c1: &[f32; G]) -> bool {
        self.movement_llr(c0, c1) > 0.0
    }

    /// Whether the artifact carries a pose regressor.
    pub fn has_pose(&self) -> bool {
        self.pose.is_some()
    }

    /// The 6-DoF end-effector pose (x, y, z, roll, pitch, yaw) for target `z` and
    /// relational latent `c`.
    pub fn pose(&self, z_tar: &[f32; Z_DIM], z_ref: &[f32; Z_DIM], c: &[f32; G]) -> Result<[f32; POSE_OUT], LoadError> {
        let (layers, mean, std) = self.pose.as_ref().ok_or(LoadError::NoPoseRegressor)?;
        let mut x = [0.0f32; 2 * Z_DIM + shared::spec::MAX_GROUPS];
        x[..Z_DIM].copy_from_slice(z_tar);
        x[Z_DIM..2 * Z_DIM].copy_from_slice(z_ref);
        x[2 * Z_DIM..2 * Z_DIM + G].copy_from_slice(c);
        let mut h1 = [0.0f32; POSE_HIDDEN[0]];
        let mut h2 = [0.0f32; POSE_HIDDEN[1]];
        let mut y = [0.0f32; POSE_OUT];
        layers[0].run(self.isa, &x[..2 * Z_DIM + G], true, &mut h1);
        layers[1].run(self.isa, &h1, true, &mut h2);
        layers[2].run(self.isa, &h2, false, &mut y);
        Ok(std::array::from_fn(|i| mean[i] + std[i] * y[i]))
    }
}

fn softmax2(l: [f32; 2]) -> [f32; 2] {
    let m = l[0].max(l[1]);
    let (a, b) = ((l[0] - m).exp(), (l[1] - m).exp());
    [a / (a + b), b / (a + b)]
}
