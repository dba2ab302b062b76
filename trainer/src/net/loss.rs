//! The loss of docs/method.md section 2: alpha R + beta KL + gamma_obj Q_obj + gamma_rel Q_rel.
//!
//! - R: Bernoulli NLL (binary cross-entropy on logits) of RGB-D inside the object's mask
//!   plus that of the mask over the whole image, summed per image, over images.
//! - KL of z (over images) and of c (over pairs) to N(0, I).
//! - Q: softmax cross-entropy per head over the known labels only, divided by their
//!   count; a head with no known label in the batch is skipped (contributes nothing).

use burn::prelude::*;
use burn::tensor::activation::log_softmax;
use shared::artifact::Ablation;

use crate::net::model::Forward;
use crate::training::data::{Batch, UNKNOWN};

/// The loss weights.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// Reconstruction weight.
    pub alpha: f32,
    /// KL weight.
    pub beta: f32,
    /// Object-label weight.
    pub gamma_obj: f32,
    /// Relation-label weight.
    pub gamma_rel: f32,
}

impl Weights {
    /// The paper's values (alpha 1, beta 10, gamma 50000), for its 128 x 128 model.
    pub const PAPER: Weights = Weights { alpha: 1.0, beta: 10.0, gamma_obj: 50_000.0, gamma_rel: 50_000.0 };

    /// The cpu profile's (64 x 64 input reconstructed at 64 x 64), chosen by the
    /// paper's rule (every weighted term within a factor of ten of the largest over
    /// the second half of training); the measured shares are in `docs/trainer.md`.
    /// Against the paper's: R is larger per image than at 32 x 32 but was still 0.1 %
    /// of the loss at alpha 1, so alpha 16; the object heads (shape cannot be learned
    /// from a few pixels) took 82 % at 50000, so 4000; relations 30000.
    pub const CPU: Weights = Weights { alpha: 16.0, beta: 10.0, gamma_obj: 4_000.0, gamma_rel: 30_000.0 };

    /// The paper's values with an ablation's terms off.
    pub fn paper(ablation: Ablation) -> Weights {
        Weights::PAPER.ablated(ablation)
    }

    /// These weights with an ablation's terms (R, Q_obj) set to zero.
    pub fn ablated(self, ablation: Ablation) -> Weights {
        let (r, q) = match ablation {
            Ablation::Full => (true, true),
            Ablation::NoR => (false, true),
            Ablation::NoQObj => (true, false),
            Ablation::NoRNoQObj => (false, false),
        };
        Weights { alpha: if r { self.alpha } else { 0.0 }, gamma_obj: if q { self.gamma_obj } else { 0.0 }, ..self }
    }
}

impl From<Weights> for shared::artifact::LossWeights {
    fn from(w: Weights) -> Self {
        shared::artifact::LossWeights { alpha: w.alpha, beta: w.beta, gamma_obj: w.gamma_obj, gamma_rel: w.gamma_rel }
    }
}

/// The terms of one batch's loss (each as a scalar tensor, unweighted) and the total.
pub struct Terms {
    /// Weighted sum: what `backward` is called on.
    pub total: Tensor<1>,
    /// R (zero tensor when the decoder did not run).
    pub r: Tensor<1>,
    /// KL of z.
    pub kl_z: Tensor<1>,
    /// KL of c.
    pub kl_c: Tensor<1>,
    /// Q_obj (sum over object heads).
    pub q_obj: Tensor<1>,
    /// Q_rel (sum over group heads).
    pub q_rel: Tensor<1>,
}

/// Host values of [`Terms`], for logs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TermValues {
    /// Total.
    pub total: f32,
    /// R.
    pub r: f32,
    /// KL of z.
    pub kl_z: f32,
    /// KL of c.
    pub kl_c: f32,
    /// Q_obj.
    pub q_obj: f32,
    /// Q_rel.
    pub q_rel: f32,
}

impl Terms {
    /// Host values.
    pub fn values(&self) -> TermValues {
        let v = |t: &Tensor<1>| t.clone().into_scalar::<f32>();
        TermValues {
            total: v(&self.total),
            r: v(&self.r),
            kl_z: v(&self.kl_z),
            kl_c: v(&self.kl_c),
            q_obj: v(&self.q_obj),
            q_rel: v(&self.q_rel),
        }
    }
}

/// The names of the weighted terms, in [`TermValues::shares`] order.
pub(crate) const SHARE_NAMES: [&str; 5] = ["r", "kl_z", "kl_c", "q_obj", "q_rel"];

impl TermValues {
    /// The five terms, in the order of the metrics CSV and of [`TermValues::shares`]:
    /// R, KL of z, KL of c, Q_obj, Q_rel.
    pub fn terms(&self) -> [f32; 5] {
        [self.r, self.kl_z, self.kl_c, self.q_obj, self.q_rel]
    }

    /// Each weighted term's share of the total (R, KL z, KL c, Q_obj, Q_rel under
    /// `w`; R counts only when it was computed): the paper chose its weights so that
    /// these are of similar magnitude.
    pub fn shares(&self, w: &Weights) -> [f32; 5] {
        let [r, kl_z, kl_c, q_obj, q_rel] = self.terms();
        let weighted = [w.alpha * r, w.beta * kl_z, w.beta * kl_c, w.gamma_obj * q_obj, w.gamma_rel * q_rel];
        let sum: f32 = weighted.iter().map(|x| x.max(0.0)).sum();
        if sum > 0.0 && sum.is_finite() { weighted.map(|x| x.max(0.0) / sum) } else { [0.0; 5] }
    }
}

/// Numerically stable `softplus(l) - x * l` (Bernoulli NLL of `x` under logit `l`).
pub(crate) fn bce_with_logits<const D: usize>(logits: Tensor<D>, x: Tensor<D>) -> Tensor<D> {
    logits.clone().clamp_min(0.0) - x * logits.clone() + logits.abs().neg().exp().log1p()
}

/// R for logits and targets `[n, 5, s, s]` (channel 4 is the mask, weighting RGB-D).
pub(crate) fn reconstruction(logits: Tensor<4>, target: Tensor<4>) -> Tensor<1> {
    let [n, c, h, w] = logits.dims();
    let bce = bce_with_logits(logits, target.clone());
    let mask = target.narrow(1, c - 1, 1);
    let inside = (bce.clone().narrow(1, 0, c - 1) * mask.expand([n, c - 1, h, w])).sum();
    let mask_term = bce.narrow(1, c - 1, 1).sum();
    (inside + mask_term) / n as f32
}

/// KL(N(mu, exp(ln_var)) || N(0, I)), summed over dimensions, averaged over rows.
pub(crate) fn kl_standard(mu: Tensor<2>, ln_var: Tensor<2>) -> Tensor<1> {
    let rows = mu.dims()[0].max(1);
    let kl = (ln_var.clone() + 1.0 - mu.powi_scalar(2) - ln_var.exp()).sum() * -0.5;
    kl / rows as f32
}

/// Softmax cross-entropy of `logits` `[rows, k]` against `labels` (one per row,
/// [`UNKNOWN`] skipped), averaged over the known ones; `None` when none is known.
pub(crate) fn masked_cross_entropy(logits: Tensor<2>, labels: &[i8]) -> Option<Tensor<1>> {
    let [rows, k] = logits.dims();
    assert_eq!(rows, labels.len(), "one label per row");
    let known = labels.iter().filter(|&&l| l != UNKNOWN).count();
    if known == 0 {
        return None;
    }
    let mut onehot = vec![0.0f32; rows * k];
    for (r, &l) in labels.iter().enumerate() {
        if l != UNKNOWN {
            assert!((l as usize) < k, "label {l} outside a {k}-way head");
            onehot[r * k + l as usize] = 1.0;
        }
    }
    let target: Tensor<2> = Tensor::from_data(TensorData::new(onehot, [rows, k]), &logits.device());
    Some((log_softmax(logits, 1) * target).sum() * (-1.0 / known as f32))
}

/// The loss of one batch.
pub fn loss_terms(f: &Forward, batch: &Batch, targets: Option<Tensor<4>>, w: Weights) -> Terms {
    let device = f.mu_z.device();
    let zero = || Tensor::<1>::zeros([1], &device);
    let r = match (&f.recon, targets) {
        (Some(l), Some(t)) => reconstruction(l.clone(), t),
        _ => zero(),
    };
    let kl_z = kl_standard(f.mu_z.clone(), f.ln_var_z.clone());
    let kl_c = if batch.pairs() > 0 { kl_standard(f.mu_c.clone(), f.ln_var_c.clone()) } else { zero() };
    let mut q_obj = zero();
    for (k, logits) in f.object_logits.iter().enumerate() {
        let labels: Vec<i8> = batch.object_labels.iter().map(|l| l[k]).collect();
        if let Some(q) = masked_cross_entropy(logits.clone(), &labels) {
            q_obj = q_obj + q;
        }
    }
    let mut q_rel = zero();
    if batch.pairs() > 0 {
        for (g, logits) in f.group_logits.iter().enumerate() {
            let labels: Vec<i8> = batch.pair_labels.iter().map(|l| l[g]).collect();
            if let Some(q) = masked_cross_entropy(logits.clone(), &labels) {
                q_rel = q_rel + q;
            }
        }
    }
    let mut total = (kl_z.clone() + kl_c.clone()) * w.beta + q_rel.clone() * w.gamma_rel;
    if w.alpha != 0.0 {
        total = total + r.clone() * w.alpha;
    }
    if w.gamma_obj != 0.0 {
        total = total + q_obj.clone() * w.gamma_obj;
    }
    Terms { total, r, kl_z, kl_c, q_obj, q_rel }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t2(v: Vec<f32>, shape: [usize; 2]) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v, shape), &Device::flex())
    }

    fn close(a: f32, b: f32) {
        assert!((a - b).abs() <= 1e-5 * b.abs().max(1.0), "{a} vs {b}");
    }

    #[test]
    fn bce_matches_the_definition() {
        // -(x ln s(l) + (1 - x) ln(1 - s(l))) for a few logits, by hand.
        let (l, x) = (vec![-3.0f32, -0.5, 0.0, 2.0], vec![0.0f32, 1.0, 0.3, 0.9]);
        let got =
            bce_with_logits(t2(l.clone(), [1, 4]), t2(x.clone(), [1, 4])).into_data().try_to_vec::<f32>().unwrap();
        for i in 0..4 {
            let s = 1.0 / (1.0 + (-l[i]).exp());
            close(got[i], -(x[i] * s.ln() + (1.0 - x[i]) * (1.0 - s).ln()));
        }
    }

    #[test]
    fn reconstruction_counts_rgbd_only_inside_the_mask() {
        // Two 1x1 images, 5 channels: image 0 masked in, image 1 masked out.
        let logits = vec![0.5f32, -1.0, 2.0, 0.0, 1.5, 3.0, 3.0, 3.0, 3.0, -2.0];
        let target = vec![0.2f32, 0.4, 0.9, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let d = Device::flex();
        let lt: Tensor<4> = Tensor::from_data(TensorData::new(logits.clone(), [2, 5, 1, 1]), &d);
        let tt: Tensor<4> = Tensor::from_data(TensorData::new(target.clone(), [2, 5, 1, 1]), &d);
        let got = reconstruction(lt, tt).into_scalar::<f32>();
        let bce = |l: f32, x: f32| l.max(0.0) - x * l + (-l.abs()).exp().ln_1p();
        let img0: f32 = (0..5).map(|c| bce(logits[c], target[c])).sum();
        let img1 = bce(logits[9], 0.0); // the mask term only: RGB-D is outside the mask
        close(got, (img0 + img1) / 2.0);
    }

    #[test]
    fn kl_matches_the_closed_form() {
        let (mu, lv) = (vec![0.5f32, -1.0, 0.0, 2.0], vec![0.0f32, -1.0, 1.0, 0.5]);
        let got = kl_standard(t2(mu.clone(), [2, 2]), t2(lv.clone(), [2, 2])).into_scalar::<f32>();
        let want: f32 = (0..4).map(|i| 0.5 * (mu[i] * mu[i] + lv[i].exp() - 1.0 - lv[i])).sum::<f32>() / 2.0;
        close(got, want);
        // N(0, 1) itself has no divergence.
        close(kl_standard(t2(vec![0.0; 4], [2, 2]), t2(vec![0.0; 4], [2, 2])).into_scalar::<f32>(), 0.0);
    }

    #[test]
    fn cross_entropy_skips_unknown_labels() {
        let logits = vec![2.0f32, 0.0, 0.0, 1.0, 5.0, -5.0];
        let got = masked_cross_entropy(t2(logits, [3, 2]), &[0, UNKNOWN, 1]).unwrap().into_scalar::<f32>();
        let lse = |a: f32, b: f32| (a.exp() + b.exp()).ln();
        let want = ((lse(2.0, 0.0) - 2.0) + (lse(5.0, -5.0) + 5.0)) / 2.0;
        close(got, want);
        assert!(masked_cross_entropy(t2(vec![0.0; 4], [2, 2]), &[UNKNOWN, UNKNOWN]).is_none());
    }

    #[test]
    fn ablations_switch_terms_off() {
        assert_eq!(Weights::paper(Ablation::Full).alpha, 1.0);
        assert_eq!(Weights::paper(Ablation::NoR).alpha, 0.0);
        assert_eq!(Weights::paper(Ablation::NoQObj).gamma_obj, 0.0);
        let w = Weights::paper(Ablation::NoRNoQObj);
        assert_eq!((w.alpha, w.gamma_obj, w.gamma_rel, w.beta), (0.0, 0.0, 50_000.0, 10.0));
    }
}
