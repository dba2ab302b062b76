//! Fitting K: per concept group, one weighted 1-D normal per label on `c` of the
//! labelled pairs, and one "unknown" component fitted on the pairs the group applies to
//! whose label is unknown (the labeller's undecided bands in labelled frames),
//! kept between the two label means and no wider than half the gap, so it never claims
//! a label's confident tail. Pairs the group does not apply to
//! ([`crate::training::data::NOT_APPLICABLE`]) take no part. The weights are the priors: each
//! component's share of the applicable pairs. The decision is the runtime's
//! ([`GroupGaussians::decide`]).

use shared::artifact::{GroupGaussians, Normal};

use crate::training::data::UNKNOWN;

/// Smallest standard deviation a component may have.
pub(crate) const MIN_STD: f32 = 1e-3;

/// Fewest unknown values for the unknown component to be fitted from data; with
/// fewer, a narrow component midway between the labels stands in, with weight
/// [`MIN_WEIGHT`].
pub(crate) const MIN_UNKNOWN: usize = 10;

/// Narrowest a label's normal may be, as a fraction of the gap between the label means.
pub(crate) const LABEL_STD_OF_GAP: f32 = 0.1;

/// Smallest weight a component may have (a label never seen still has a prior).
pub(crate) const MIN_WEIGHT: f32 = 1e-3;

/// Why K could not be fitted for a group.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingLabel {
    /// The label index (0 or 1) with fewer than two values.
    pub label: usize,
}

fn normal_of(v: &[f32], weight: f32) -> Normal {
    let n = v.len() as f64;
    let mean = v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let var = v.iter().map(|&x| (f64::from(x) - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Normal { mean: mean as f32, std: (var.sqrt() as f32).max(MIN_STD), weight: weight.max(MIN_WEIGHT) }
}

/// Fits one group's K from `c` values and their labels (0, 1, `UNKNOWN` or
/// `NOT_APPLICABLE`).
pub fn fit_k(c: &[f32], labels: &[i8]) -> Result<GroupGaussians, MissingLabel> {
    let of = |l: i8| -> Vec<f32> {
        c.iter().zip(labels).filter(|(v, x)| **x == l && v.is_finite()).map(|(v, _)| *v).collect()
    };
    let (v0, v1, vu) = (of(0), of(1), of(UNKNOWN));
    for (label, v) in [(0, &v0), (1, &v1)] {
        if v.len() < 2 {
            return Err(MissingLabel { label });
        }
    }
    let total = (v0.len() + v1.len() + vu.len()) as f32;
    let (n0, n1) = (normal_of(&v0, v0.len() as f32 / total), normal_of(&v1, v1.len() as f32 / total));
    let gap = (n1.mean - n0.mean).abs().max(MIN_STD);
    // A label seen only on near-identical frames (the still ends of clean robot demos)
    // would fit a point; no label is narrower than a tenth of the gap between the two.
    let widen = |n: Normal| Normal { std: n.std.max(LABEL_STD_OF_GAP * gap), ..n };
    let (n0, n1) = (widen(n0), widen(n1));
    let (lo, hi) = if n0.mean <= n1.mean { (n0, n1) } else { (n1, n0) };
    let unknown = if vu.len() >= MIN_UNKNOWN {
        let u = normal_of(&vu, vu.len() as f32 / total);
        Normal {
            mean: u.mean.clamp(lo.mean, hi.mean),
            std: u.std.clamp(MIN_STD, (0.5 * gap).max(MIN_STD)),
            weight: u.weight,
        }
    } else {
        Normal { mean: 0.5 * (lo.mean + hi.mean), std: (0.1 * gap).max(MIN_STD), weight: MIN_WEIGHT }
    };
    Ok(GroupGaussians { labels: [n0, n1], unknown: [unknown].into_iter().collect() })
}

/// K's accuracy on labelled values (unknown counts as wrong) and its unknown rate
/// there (the fraction of labelled values it reads as unknown); NaN when none is
/// labelled. Unknown and not-applicable values are skipped.
pub(crate) fn scores(k: &GroupGaussians, c: &[f32], labels: &[i8]) -> (f32, f32) {
    let (mut right, mut unknown, mut known) = (0usize, 0usize, 0usize);
    for (&v, &l) in c.iter().zip(labels) {
        if l >= 0 {
            known += 1;
            let d = k.decide(v);
            right += usize::from(d == Some(l as usize));
            unknown += usize::from(d.is_none());
        }
    }
    if known == 0 { (f32::NAN, f32::NAN) } else { (right as f32 / known as f32, unknown as f32 / known as f32) }
}

/// Fraction of the labelled values K decides right (unknown counts as wrong); NaN when
/// none is labelled.
pub(crate) fn accuracy(k: &GroupGaussians, c: &[f32], labels: &[i8]) -> f32 {
    scores(k, c, labels).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::training::data::NOT_APPLICABLE;

    #[test]
    fn separated_labels_are_decided_and_the_middle_is_unknown() {
        let mut c = Vec::new();
        let mut l = Vec::new();
        for i in 0..50 {
            let e = (i as f32 / 50.0 - 0.5) * 0.4;
            c.extend([-2.0 + e, 2.0 + e, e * 0.5]);
            l.extend([0, 1, UNKNOWN]);
        }
        let k = fit_k(&c, &l).unwrap();
        assert!((k.labels[0].mean + 2.0).abs() < 0.05 && (k.labels[1].mean - 2.0).abs() < 0.05);
        assert!((k.labels[0].weight - 1.0 / 3.0).abs() < 1e-3, "the weights are the label frequencies");
        assert_eq!(k.decide(-2.1), Some(0));
        assert_eq!(k.decide(1.9), Some(1));
        assert_eq!(k.decide(0.0), None);
        assert_eq!(k.decide(40.0), Some(1), "far beyond a label is that label");
        assert_eq!(scores(&k, &c, &l), (1.0, 0.0));
    }

    #[test]
    fn not_applicable_pairs_take_no_part() {
        let mut c = Vec::new();
        let mut l = Vec::new();
        for i in 0..40 {
            let e = (i as f32 / 40.0 - 0.5) * 0.4;
            c.extend([-1.0 + e, 1.0 + e, 0.5 + e]);
            l.extend([0, 1, NOT_APPLICABLE]);
        }
        let k = fit_k(&c, &l).unwrap();
        assert_eq!(k.unknown[0].weight, MIN_WEIGHT, "no unknown values, only not-applicable ones");
        assert_eq!(scores(&k, &c, &l), (1.0, 0.0));
    }

    #[test]
    fn labels_closer_than_the_smallest_width_still_fit() {
        let c = [0.0, 0.0001, 0.0002, 0.0003, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5];
        let l = [
            0, 0, 1, 1, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN,
            UNKNOWN, UNKNOWN,
        ];
        let k = fit_k(&c, &l).unwrap();
        assert!(k.unknown[0].std >= MIN_STD);
    }

    #[test]
    fn a_missing_label_is_an_error() {
        assert_eq!(fit_k(&[0.0, 1.0, 2.0], &[0, 0, 0]), Err(MissingLabel { label: 1 }));
    }
}
