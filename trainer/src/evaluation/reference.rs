//! The trainer's own (burn) forward pass of an artifact: the reference the runtime's
//! hand-written kernels are checked against (`tests/tests/parity.rs`). Inputs are
//! channel-major (NCHW), as the trainer feeds burn.

use burn::prelude::*;
use shared::artifact::{Artifact, Dense};
use shared::spec::{POSE_OUT, Z_DIM};

use crate::net::model::{Net, NetConfig, host, set_dense};
use crate::training::pose::Mlp;

/// An artifact's weights in burn, on the plain (no autodiff) flex device.
pub struct Reference {
    net: Net,
    pose: Option<(Mlp, [f32; POSE_OUT], [f32; POSE_OUT])>,
    device: Device,
}

fn dense(d: &Dense<'_>) -> (Vec<f32>, Vec<f32>) {
    (d.weight.iter().collect(), d.bias.iter().collect())
}

impl Reference {
    /// Loads an artifact's weights.
    pub fn new(a: &Artifact<'_>) -> Reference {
        let device = Device::flex();
        let cfg = NetConfig {
            side: usize::from(a.shape.side),
            groups: usize::from(a.shape.groups),
            object_heads: a.vocabulary.object_heads.iter().map(|h| h.label_count()).collect(),
            quadratic_heads: a.object_heads.first().is_some_and(|h| h.inputs == 2),
            decoder_side: 8,
            decoder_width: 1,
        };
        let mut layers: Vec<(Vec<f32>, Vec<f32>)> =
            a.encoder.convs.iter().map(|c| (c.weight.iter().collect(), c.bias.iter().collect())).collect();
        layers.extend([dense(&a.encoder.fc), dense(&a.encoder.mu), dense(&a.encoder.ln_var)]);
        for o in &a.operators {
            layers.extend([dense(&o.hidden), dense(&o.mu), dense(&o.ln_var)]);
        }
        layers.extend(a.group_heads.iter().map(dense));
        layers.extend(a.object_heads.iter().map(dense));
        let net = Net::new(&cfg, &device, 0).import_layers(&layers);
        let pose = a.pose.as_ref().map(|p| {
            let mut mlp = Mlp::new(p.layers[0].inputs as usize, &device, 0);
            for (l, d) in mlp.layers.iter_mut().zip(&p.layers) {
                let (w, b) = dense(d);
                set_dense(l, &w, &b);
            }
            (mlp, p.out_mean, p.out_std)
        });
        Reference { net, pose, device }
    }

    /// Mean of `z` for each of `n` images `[n][5][side][side]`.
    pub fn encode(&self, images: &[f32], n: usize, side: usize) -> Vec<[f32; Z_DIM]> {
        let x: Tensor<4> = Tensor::from_data(TensorData::new(images.to_vec(), [n, 5, side, side]), &self.device);
        let mu = host(self.net.encode(x).0);
        (0..n).map(|i| std::array::from_fn(|d| mu[i * Z_DIM + d])).collect()
    }

    fn rows(&self, v: &[[f32; Z_DIM]]) -> Tensor<2> {
        Tensor::from_data(
            TensorData::new(v.iter().flatten().copied().collect::<Vec<f32>>(), [v.len(), Z_DIM]),
            &self.device,
        )
    }

    /// Mean of `c` for each (target, referent) pair.
    pub fn relate(&self, targets: &[[f32; Z_DIM]], referents: &[[f32; Z_DIM]]) -> Vec<Vec<f32>> {
        let g = self.net.groups();
        let c = host(self.net.relate(self.rows(targets), self.rows(referents)).0);
        c.chunks(g).map(<[f32]>::to_vec).collect()
    }

    /// Group `g`'s label probabilities for each value of `c[g]`.
    pub fn group_probs(&self, g: usize, c: &[f32]) -> Vec<[f32; 2]> {
        let x: Tensor<2> = Tensor::from_data(TensorData::new(c.to_vec(), [c.len(), 1]), &self.device);
        let p = host(burn::tensor::activation::softmax(self.net.group_heads[g].forward(x), 1));
        p.chunks(2).map(|r| [r[0], r[1]]).collect()
    }

    /// Object head `k`'s label probabilities for each `z` (head k reads `z[k]`).
    pub fn object_probs(&self, k: usize, z: &[[f32; Z_DIM]]) -> Vec<Vec<f32>> {
        let x: Tensor<2> = Tensor::from_data(
            TensorData::new(z.iter().map(|v| v[k]).collect::<Vec<f32>>(), [z.len(), 1]),
            &self.device,
        );
        let logits = burn::tensor::activation::softmax(self.net.object_head(k, x), 1);
        let n = logits.dims()[1];
        host(logits).chunks(n).map(<[f32]>::to_vec).collect()
    }

    /// The pose for concat(z_tar, z_ref, c), de-standardised; `None` without a regressor.
    pub fn pose(&self, z_tar: &[f32; Z_DIM], z_ref: &[f32; Z_DIM], c: &[f32]) -> Option<[f32; POSE_OUT]> {
        let (mlp, mean, std) = self.pose.as_ref()?;
        let mut x = z_tar.to_vec();
        x.extend_from_slice(z_ref);
        x.extend_from_slice(c);
        let n = x.len();
        let y = host(mlp.forward(Tensor::from_data(TensorData::new(x, [1, n]), &self.device)));
        Some(std::array::from_fn(|i| mean[i] + std[i] * y[i]))
    }
}
