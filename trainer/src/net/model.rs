//! The disentangled relational beta-VAE of docs/method.md section 1, in burn: the encoder
//! q_theta, the spatial-broadcast decoder p_phi, one operator q_psi per concept group,
//! one `Linear(1, 2)` head per `c` dimension and one `Linear(1, n)` head per object
//! attribute on its dimension of `z`. Only this module and `loss` touch burn's layers.

use burn::module::Param;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Linear, LinearConfig, PaddingConfig2d};
use burn::prelude::*;
use burn::tensor::activation::relu;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use shared::spec::{
    CHANNELS, ENCODER_CHANNELS, ENCODER_CONVS, ENCODER_FC, KERNEL, OPERATOR_HIDDEN, OPERATOR_IN, Z_DIM, encoder_flat,
};

/// The shapes of one network. The encoder, operators and heads are the artifact's
/// fixed shapes; the decoder (never exported) may be narrower and coarser.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NetConfig {
    /// Input image side.
    pub side: usize,
    /// Number of concept groups (`c` dimensions).
    pub groups: usize,
    /// Labels of each object head, in head order (head k reads `z[k]`).
    pub object_heads: Vec<usize>,
    /// Object heads on `(z[k], z[k]^2)` instead of `z[k]` (`shared::spec::head_features`).
    pub quadratic_heads: bool,
    /// Side the decoder reconstructs at (divides `side`).
    pub decoder_side: usize,
    /// Channels of the decoder's hidden convolutions (the paper: 64).
    pub decoder_width: usize,
}

/// The network's parameters.
#[derive(Module, Debug)]
pub struct Net {
    pub(crate) enc_convs: Vec<Conv2d>,
    pub(crate) enc_fc: Linear,
    pub(crate) enc_mu: Linear,
    pub(crate) enc_ln_var: Linear,
    pub(crate) dec_convs: Vec<Conv2d>,
    pub(crate) op_hidden: Vec<Linear>,
    pub(crate) op_mu: Vec<Linear>,
    pub(crate) op_ln_var: Vec<Linear>,
    /// One `Linear(1, 2)` per group.
    pub group_heads: Vec<Linear>,
    /// One `Linear(1, n)` per object attribute.
    pub object_heads: Vec<Linear>,
}

/// What the object heads read while training samples `z`. The runtime names objects
/// from the mean, so `Mean` trains the heads on what they will be given; `Sample` (the
/// paper's) makes them read the noisy draw the decoder reads, which costs their
/// dimensions variance under the KL term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum HeadInput {
    /// The reparameterised sample of `z`.
    Sample,
    /// The mean of `z`.
    Mean,
}

impl HeadInput {
    /// The word used on the command line and in summaries.
    pub fn word(self) -> &'static str {
        match self {
            HeadInput::Sample => "sample",
            HeadInput::Mean => "mean",
        }
    }
}

/// The form of the object heads. Each reads one dimension of z; `Linear` is the paper's
/// `Linear(1, n)`, whose labels win intervals of the dimension in the order of their
/// slopes, so a label can be left with none (the robot model's bowls, all read as
/// cups); `Quadratic` reads the dimension and its square, so any label can win any
/// interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum HeadKind {
    /// `Linear(1, n)` on `z[k]`.
    Linear,
    /// `Linear(2, n)` on `(z[k], z[k]^2)`.
    Quadratic,
}

impl HeadKind {
    /// The word used on the command line and in summaries.
    pub fn word(self) -> &'static str {
        match self {
            HeadKind::Linear => "linear",
            HeadKind::Quadratic => "quadratic",
        }
    }
}

/// What a forward pass gives, per image (`n`) and per pair (`p`).
pub struct Forward {
    /// Mean of `z`, `[n, 8]`.
    pub mu_z: Tensor<2>,
    /// Log-variance of `z`, `[n, 8]`.
    pub ln_var_z: Tensor<2>,
    /// `z` (a sample while training, the mean otherwise), `[n, 8]`.
    pub z: Tensor<2>,
    /// Decoder logits, `[n, 5, decoder_side, decoder_side]` (none when not asked for).
    pub recon: Option<Tensor<4>>,
    /// Mean of `c`, `[p, groups]`.
    pub mu_c: Tensor<2>,
    /// Log-variance of `c`, `[p, groups]`.
    pub ln_var_c: Tensor<2>,
    /// `c` (sampled or mean), `[p, groups]`.
    pub c: Tensor<2>,
    /// Per group, the head's logits `[p, 2]`.
    pub group_logits: Vec<Tensor<2>>,
    /// Per object head, logits `[n, labels]`.
    pub object_logits: Vec<Tensor<2>>,
}

fn conv(i: usize, o: usize, stride: usize, device: &Device) -> Conv2d {
    Conv2dConfig::new([i, o], [KERNEL, KERNEL])
        .with_stride([stride, stride])
        .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
        .init(device)
}

impl Net {
    /// A freshly initialised network: every weight and bias uniform in +-sqrt(1 / fan_in)
    /// (burn's and PyTorch's default), drawn on the host from `seed` so the result does
    /// not depend on burn's process-wide generator (which other threads may use).
    pub fn new(cfg: &NetConfig, device: &Device, seed: u64) -> Net {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut net = Net::shaped(cfg, device);
        for c in net.enc_convs.iter_mut().chain(net.dec_convs.iter_mut()) {
            init_conv(c, &mut rng);
        }
        let mut dense: Vec<&mut Linear> = vec![&mut net.enc_fc, &mut net.enc_mu, &mut net.enc_ln_var];
        dense.extend(net.op_hidden.iter_mut());
        dense.extend(net.op_mu.iter_mut());
        dense.extend(net.op_ln_var.iter_mut());
        dense.extend(net.group_heads.iter_mut());
        dense.extend(net.object_heads.iter_mut());
        for l in dense {
            init_dense(l, &mut rng);
        }
        net
    }

    fn shaped(cfg: &NetConfig, device: &Device) -> Net {
        let w = cfg.decoder_width;
        let dec = [Z_DIM + 2, w, w, w, CHANNELS];
        Net {
            enc_convs: (0..ENCODER_CONVS)
                .map(|i| conv(ENCODER_CHANNELS[i], ENCODER_CHANNELS[i + 1], 2, device))
                .collect(),
            enc_fc: LinearConfig::new(encoder_flat(cfg.side), ENCODER_FC).init(device),
            enc_mu: LinearConfig::new(ENCODER_FC, Z_DIM).init(device),
            enc_ln_var: LinearConfig::new(ENCODER_FC, Z_DIM).init(device),
            dec_convs: (0..4).map(|i| conv(dec[i], dec[i + 1], 1, device)).collect(),
            op_hidden: (0..cfg.groups).map(|_| LinearConfig::new(OPERATOR_IN, OPERATOR_HIDDEN).init(device)).collect(),
            op_mu: (0..cfg.groups).map(|_| LinearConfig::new(OPERATOR_HIDDEN, 1).init(device)).collect(),
            op_ln_var: (0..cfg.groups).map(|_| LinearConfig::new(OPERATOR_HIDDEN, 1).init(device)).collect(),
            group_heads: (0..cfg.groups).map(|_| LinearConfig::new(1, 2).init(device)).collect(),
            object_heads: cfg
                .object_heads
                .iter()
                .map(|&n| LinearConfig::new(if cfg.quadratic_heads { 2 } else { 1 }, n).init(device))
                .collect(),
        }
    }

    /// The encoder: images `[n, 5, side, side]` to (mu, ln_var) of `z`.
    pub fn encode(&self, images: Tensor<4>) -> (Tensor<2>, Tensor<2>) {
        let mut h = images;
        for c in &self.enc_convs {
            h = relu(c.forward(h));
        }
        let h = relu(self.enc_fc.forward(h.flatten(1, 3)));
        (self.enc_mu.forward(h.clone()), self.enc_ln_var.forward(h))
    }

    /// The spatial-broadcast decoder: `z` `[n, 8]` to logits `[n, 5, side, side]`.
    pub fn decode(&self, z: Tensor<2>, side: usize) -> Tensor<4> {
        let [n, d] = z.dims();
        let device = z.device();
        let tiled = z.reshape([n, d, 1, 1]).expand([n, d, side, side]);
        let lin: Tensor<1> = Tensor::from_data(
            TensorData::new((0..side).map(|i| -1.0 + 2.0 * i as f32 / (side - 1).max(1) as f32).collect(), [side]),
            &device,
        );
        let xs = lin.clone().reshape([1, 1, 1, side]).expand([n, 1, side, side]);
        let ys = lin.reshape([1, 1, side, 1]).expand([n, 1, side, side]);
        let mut h = Tensor::cat(vec![tiled, xs, ys], 1);
        let last = self.dec_convs.len() - 1;
        for (i, c) in self.dec_convs.iter().enumerate() {
            h = c.forward(h);
            if i < last {
                h = relu(h);
            }
        }
        h
    }

    /// The operators: `(z_tar, z_ref)` pairs `[p, 8]` each to (mu, ln_var) of `c`.
    pub fn relate(&self, z_tar: Tensor<2>, z_ref: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = Tensor::cat(vec![z_tar, z_ref], 1);
        let (mut mus, mut lvs) = (Vec::new(), Vec::new());
        for g in 0..self.op_hidden.len() {
            let h = relu(self.op_hidden[g].forward(x.clone()));
            mus.push(self.op_mu[g].forward(h.clone()));
            lvs.push(self.op_ln_var[g].forward(h));
        }
        (Tensor::cat(mus, 1), Tensor::cat(lvs, 1))
    }

    /// The full forward pass. `sample`: draw z and c by the reparameterisation trick
    /// with noise from this seed (training); `None` uses the means. `decoder_side`:
    /// reconstruct at this side, or skip the decoder when `None`. `heads`: what the
    /// object heads read while sampling (without sampling they read the means).
    pub fn forward(
        &self,
        images: Tensor<4>,
        target: Tensor<1, Int>,
        referent: Tensor<1, Int>,
        sample: Option<u64>,
        decoder_side: Option<usize>,
        heads: HeadInput,
    ) -> Forward {
        let mut rng = sample.map(ChaCha8Rng::seed_from_u64);
        let (mu_z, ln_var_z) = self.encode(images);
        let z = match rng.as_mut() {
            Some(r) => reparameterise(mu_z.clone(), ln_var_z.clone(), r),
            None => mu_z.clone(),
        };
        let recon = decoder_side.map(|s| self.decode(z.clone(), s));
        let (mu_c, ln_var_c) = self.relate(z.clone().select(0, target), z.clone().select(0, referent));
        let c = match rng.as_mut() {
            Some(r) => reparameterise(mu_c.clone(), ln_var_c.clone(), r),
            None => mu_c.clone(),
        };
        let group_logits =
            (0..self.group_heads.len()).map(|g| self.group_heads[g].forward(c.clone().narrow(1, g, 1))).collect();
        let read = match heads {
            HeadInput::Sample => z.clone(),
            HeadInput::Mean => mu_z.clone(),
        };
        let object_logits =
            (0..self.object_heads.len()).map(|k| self.object_head(k, read.clone().narrow(1, k, 1))).collect();
        Forward { mu_z, ln_var_z, z, recon, mu_c, ln_var_c, c, group_logits, object_logits }
    }

    /// Object head `k`'s logits `[n, labels]` for its dimension's values `x` `[n, 1]`
    /// (a quadratic head reads `x` and `x^2`).
    pub fn object_head(&self, k: usize, x: Tensor<2>) -> Tensor<2> {
        let h = &self.object_heads[k];
        if h.weight.val().dims()[0] == 2 {
            h.forward(Tensor::cat(vec![x.clone(), x.powi_scalar(2)], 1))
        } else {
            h.forward(x)
        }
    }

    /// Number of concept groups.
    pub fn groups(&self) -> usize {
        self.op_hidden.len()
    }

    /// Host copies of every exported layer as (weight `[out][in]` or `[out][in][3][3]`,
    /// bias), in artifact order: 5 convs, fc, mu, ln_var, then per group hidden, mu,
    /// ln_var, then group heads, then object heads.
    pub fn export_layers(&self) -> Vec<(usize, usize, Vec<f32>, Vec<f32>)> {
        let mut out = Vec::new();
        for c in &self.enc_convs {
            let [o, i, _, _] = c.weight.val().dims();
            out.push((i, o, host(c.weight.val()), host(c.bias.as_ref().expect("conv bias").val())));
        }
        let mut dense = vec![&self.enc_fc, &self.enc_mu, &self.enc_ln_var];
        for g in 0..self.groups() {
            dense.extend([&self.op_hidden[g], &self.op_mu[g], &self.op_ln_var[g]]);
        }
        dense.extend(self.group_heads.iter());
        dense.extend(self.object_heads.iter());
        for l in dense {
            out.push(dense_host(l));
        }
        out
    }
}

impl Net {
    /// This network with the exported layers replaced by `layers` (the order and
    /// layouts of [`Net::export_layers`]): how the trainer runs an artifact's weights.
    pub fn import_layers(mut self, layers: &[(Vec<f32>, Vec<f32>)]) -> Net {
        let groups = self.groups();
        let heads = self.object_heads.len();
        assert_eq!(layers.len(), 5 + 3 + 4 * groups + heads, "layer count");
        let mut it = layers.iter();
        for c in &mut self.enc_convs {
            let (w, b) = it.next().expect("conv");
            let dims = c.weight.val().dims();
            let device = c.weight.val().device();
            c.weight = Param::from_tensor(Tensor::from_data(TensorData::new(w.clone(), dims), &device));
            c.bias = Some(Param::from_tensor(Tensor::from_data(TensorData::new(b.clone(), [dims[0]]), &device)));
        }
        let mut dense: Vec<&mut Linear> = vec![&mut self.enc_fc, &mut self.enc_mu, &mut self.enc_ln_var];
        for ((h, m), v) in self.op_hidden.iter_mut().zip(self.op_mu.iter_mut()).zip(self.op_ln_var.iter_mut()) {
            dense.extend([h, m, v]);
        }
        dense.extend(self.group_heads.iter_mut());
        dense.extend(self.object_heads.iter_mut());
        for l in dense {
            let (w, b) = it.next().expect("dense");
            set_dense(l, w, b);
        }
        self
    }
}

/// Sets a dense layer from weight `[out][in]` and bias.
pub(crate) fn set_dense(l: &mut Linear, w: &[f32], b: &[f32]) {
    let [i, o] = l.weight.val().dims();
    assert_eq!((w.len(), b.len()), (i * o, o), "dense shape");
    let device = l.weight.val().device();
    let mut t = vec![0.0; i * o];
    for a in 0..i {
        for c in 0..o {
            t[a * o + c] = w[c * i + a];
        }
    }
    l.weight = Param::from_tensor(Tensor::from_data(TensorData::new(t, [i, o]), &device));
    l.bias = Some(Param::from_tensor(Tensor::from_data(TensorData::new(b.to_vec(), [o]), &device)));
}

/// A dense layer as (inputs, outputs, weight `[out][in]`, bias); burn stores `[in][out]`.
pub(crate) fn dense_host(l: &Linear) -> (usize, usize, Vec<f32>, Vec<f32>) {
    let [i, o] = l.weight.val().dims();
    let w = host(l.weight.val());
    let mut t = vec![0.0; i * o];
    for a in 0..i {
        for b in 0..o {
            t[b * i + a] = w[a * o + b];
        }
    }
    (i, o, t, host(l.bias.as_ref().expect("linear bias").val()))
}

/// A tensor's values on the host.
pub(crate) fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32 tensor")
}

/// `mu + exp(ln_var / 2) * eps`, eps ~ N(0, I) drawn on the host from `rng`.
pub(crate) fn reparameterise(mu: Tensor<2>, ln_var: Tensor<2>, rng: &mut ChaCha8Rng) -> Tensor<2> {
    let dims = mu.dims();
    let eps: Tensor<2> = Tensor::from_data(TensorData::new(normals(rng, dims[0] * dims[1]), dims), &mu.device());
    mu + (ln_var * 0.5).exp() * eps
}

/// `n` standard normal draws (Box-Muller).
pub(crate) fn normals(rng: &mut ChaCha8Rng, n: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(n + 1);
    while out.len() < n {
        let u1 = ((rng.next_u32() >> 8) as f64 + 0.5) / (1u64 << 24) as f64;
        let u2 = (rng.next_u32() >> 8) as f64 / (1u64 << 24) as f64;
        let r = (-2.0 * u1.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        out.push((r * a.cos()) as f32);
        out.push((r * a.sin()) as f32);
    }
    out.truncate(n);
    out
}

pub(crate) fn uniforms(rng: &mut ChaCha8Rng, n: usize, k: f32) -> Vec<f32> {
    (0..n).map(|_| ((rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0) * k).collect()
}

fn init_conv(c: &mut Conv2d, rng: &mut ChaCha8Rng) {
    let dims = c.weight.val().dims();
    let device = c.weight.val().device();
    let k = (1.0 / (dims[1] * dims[2] * dims[3]) as f32).sqrt();
    let w = uniforms(rng, dims.iter().product(), k);
    c.weight = Param::from_tensor(Tensor::from_data(TensorData::new(w, dims), &device));
    c.bias =
        Some(Param::from_tensor(Tensor::from_data(TensorData::new(uniforms(rng, dims[0], k), [dims[0]]), &device)));
}

/// Re-initialises a dense layer uniformly in +-sqrt(1 / inputs) from `rng`.
pub(crate) fn init_dense(l: &mut Linear, rng: &mut ChaCha8Rng) {
    let [i, o] = l.weight.val().dims();
    let device = l.weight.val().device();
    let k = (1.0 / i as f32).sqrt();
    l.weight = Param::from_tensor(Tensor::from_data(TensorData::new(uniforms(rng, i * o, k), [i, o]), &device));
    l.bias = Some(Param::from_tensor(Tensor::from_data(TensorData::new(uniforms(rng, o, k), [o]), &device)));
}
