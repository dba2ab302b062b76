//! The trained model's latent means on a set of frames (no sampling, no decoder): `z`
//! of every object and `c` of every pair, with their labels. K, the held-out accuracy
//! and the violin plots are computed from these.

use burn::prelude::*;
use shared::spec::{MAX_GROUPS, MAX_OBJECT_HEADS, Z_DIM};

use crate::net::model::{Net, host};
use crate::training::data::{Batch, Batching, Dataset, NOT_APPLICABLE, epoch_items};

/// Latent means and labels.
#[derive(Default)]
pub(crate) struct Latents {
    /// Per object: mean of `z`.
    pub z: Vec<[f32; Z_DIM]>,
    /// Per object: label code per head.
    pub object_labels: Vec<[i8; MAX_OBJECT_HEADS]>,
    /// Per object: the heads' predicted label per head.
    pub object_predicted: Vec<[i8; MAX_OBJECT_HEADS]>,
    /// Per pair: mean of `c` (first `groups` entries used).
    pub c: Vec<[f32; MAX_GROUPS]>,
    /// Per pair: label per group.
    pub pair_labels: Vec<[i8; MAX_GROUPS]>,
    /// Per pair: whether each group applies.
    pub pair_applies: Vec<[bool; MAX_GROUPS]>,
}

impl Latents {
    /// `c` of group `g` and its labels ([`NOT_APPLICABLE`] where the group does not
    /// apply), as two columns.
    pub(crate) fn group(&self, g: usize) -> (Vec<f32>, Vec<i8>) {
        let labels = self
            .pair_labels
            .iter()
            .zip(&self.pair_applies)
            .map(|(l, a)| if a[g] { l[g] } else { NOT_APPLICABLE })
            .collect();
        (self.c.iter().map(|c| c[g]).collect(), labels)
    }

    /// Counts of head `k`'s predictions per known label, `[label][predicted]`, over
    /// `labels` classes.
    pub(crate) fn confusion(&self, k: usize, labels: usize) -> Vec<Vec<u32>> {
        let mut m = vec![vec![0u32; labels]; labels];
        for (l, p) in self.object_labels.iter().zip(&self.object_predicted) {
            if let (Ok(l), Ok(p)) = (usize::try_from(l[k]), usize::try_from(p[k]))
                && l < labels
                && p < labels
            {
                m[l][p] += 1;
            }
        }
        m
    }

    /// Fraction of objects whose head `k` predicts the known label; NaN if none known.
    pub(crate) fn object_accuracy(&self, k: usize) -> f32 {
        let mut known = 0;
        let mut right = 0;
        for (l, p) in self.object_labels.iter().zip(&self.object_predicted) {
            if l[k] >= 0 {
                known += 1;
                right += usize::from(l[k] == p[k]);
            }
        }
        if known == 0 { f32::NAN } else { right as f32 / known as f32 }
    }
}

/// Runs `net` (a validation copy, on a plain device) over `frames` of `ds`.
pub(crate) fn latents(net: &Net, ds: &Dataset, frames: &[usize], device: &Device) -> Latents {
    let side = ds.side();
    let groups = net.groups();
    let mut out = Latents::default();
    let mut batch = Batch::default();
    for items in epoch_items(ds, frames, Batching::Scenes(16), 0, 0) {
        batch.fill(ds, &items, side);
        let images: Tensor<4> =
            Tensor::from_data(TensorData::new(batch.images.clone(), [batch.n, 5, side, side]), device);
        let p = batch.pairs();
        let idx = |v: &[i64]| Tensor::<1, Int>::from_data(TensorData::new(v.to_vec(), [v.len()]), device);
        let (t, r) = if p > 0 { (idx(&batch.target), idx(&batch.referent)) } else { (idx(&[0]), idx(&[0])) };
        let f = net.forward(images, t, r, None, None, crate::net::model::HeadInput::Mean);
        let z = host(f.mu_z);
        let heads: Vec<(usize, Vec<f32>)> = f.object_logits.into_iter().map(|l| (l.dims()[1], host(l))).collect();
        for i in 0..batch.n {
            out.z.push(std::array::from_fn(|d| z[i * Z_DIM + d]));
            let mut pred = [-1i8; MAX_OBJECT_HEADS];
            for (k, (n, l)) in heads.iter().enumerate() {
                let row = &l[i * n..(i + 1) * n];
                pred[k] = (0..*n).max_by(|&a, &b| row[a].total_cmp(&row[b])).unwrap_or(0) as i8;
            }
            out.object_predicted.push(pred);
        }
        out.object_labels.extend_from_slice(&batch.object_labels);
        if p > 0 {
            let c = host(f.mu_c);
            for i in 0..p {
                let mut row = [0.0f32; MAX_GROUPS];
                row[..groups].copy_from_slice(&c[i * groups..(i + 1) * groups]);
                out.c.push(row);
            }
            out.pair_labels.extend_from_slice(&batch.pair_labels);
            out.pair_applies.extend_from_slice(&batch.pair_applies);
        }
    }
    out
}
