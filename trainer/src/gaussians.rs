//! Fitting K (METHOD.md section 5): per concept group, one 1-D normal per label on `c`
//! of the labelled held-out pairs, plus "unknown" components: one between the labels
//! (fitted on the pairs whose label is unknown, kept between the two label means) and
//! one beyond each label, so values far outside what training produced read as unknown.
//! The decision rule is the runtime's (`runtime::Model::symbol`): the most likely label,
//! unless an unknown component is likelier still.

use shared::artifact::{GroupGaussians, Normal};

use crate::data::UNKNOWN;

/// Smallest standard deviation a component may have.
pub const MIN_STD: f32 = 1e-3;

/// Fewest unknown-labelled values for the between component to be fitted from data.
pub const MIN_UNKNOWN: usize = 10;

/// Why K could not be fitted for a group.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingLabel {
    /// The label index (0 or 1) with fewer than two values.
    pub label: usize,
}

fn normal_of(v: &[f32]) -> Normal {
    let n = v.len() as f64;
    let mean = v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let var = v.iter().map(|&x| (f64::from(x) - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Normal { mean: mean as f32, std: (var.sqrt() as f32).max(MIN_STD) }
}

/// Fits one group's K from `c` values and their labels (0, 1 or [`UNKNOWN`]).
pub fn fit(c: &[f32], labels: &[i8]) -> Result<GroupGaussians, MissingLabel> {
    let of = |l: i8| -> Vec<f32> { c.iter().zip(labels).filter(|(_, x)| **x == l).map(|(v, _)| *v).collect() };
    let (v0, v1, vu) = (of(0), of(1), of(UNKNOWN));
    for (label, v) in [(0, &v0), (1, &v1)] {
        if v.len() < 2 {
            return Err(MissingLabel { label });
        }
    }
    let (n0, n1) = (normal_of(&v0), normal_of(&v1));
    let (lo, hi) = if n0.mean <= n1.mean { (n0, n1) } else { (n1, n0) };
    let gap = hi.mean - lo.mean;
    let mut unknown = heapless::Vec::new();
    let between = if vu.len() >= MIN_UNKNOWN && gap > 0.0 {
        let u = normal_of(&vu);
        Normal { mean: u.mean.clamp(lo.mean, hi.mean), std: u.std.min(0.5 * gap).max(MIN_STD) }
    } else {
        Normal { mean: 0.5 * (lo.mean + hi.mean), std: (0.25 * gap).max(MIN_STD) }
    };
    let _ = unknown.push(between);
    let _ = unknown.push(Normal { mean: lo.mean - 5.0 * lo.std, std: 2.0 * lo.std });
    let _ = unknown.push(Normal { mean: hi.mean + 5.0 * hi.std, std: 2.0 * hi.std });
    Ok(GroupGaussians { labels: [n0, n1], unknown })
}

fn log_normal(x: f32, n: &Normal) -> f32 {
    let d = (x - n.mean) / n.std;
    -0.5 * d * d - n.std.ln()
}

/// The label K gives `c` (index 0 or 1), `None` for unknown.
pub fn decide(k: &GroupGaussians, c: f32) -> Option<usize> {
    let l0 = log_normal(c, &k.labels[0]);
    let l1 = log_normal(c, &k.labels[1]);
    let (label, best) = if l1 > l0 { (1, l1) } else { (0, l0) };
    if k.unknown.iter().any(|n| log_normal(c, n) > best) { None } else { Some(label) }
}

/// Fraction of the labelled values K decides right (unknown counts as wrong); NaN when
/// none is labelled.
pub fn accuracy(k: &GroupGaussians, c: &[f32], labels: &[i8]) -> f32 {
    let (mut right, mut known) = (0usize, 0usize);
    for (&v, &l) in c.iter().zip(labels) {
        if l != UNKNOWN {
            known += 1;
            right += usize::from(decide(k, v) == Some(l as usize));
        }
    }
    if known == 0 { f32::NAN } else { right as f32 / known as f32 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separated_labels_are_decided_and_the_middle_is_unknown() {
        let mut c = Vec::new();
        let mut l = Vec::new();
        for i in 0..50 {
            let e = (i as f32 / 50.0 - 0.5) * 0.4;
            c.extend([-2.0 + e, 2.0 + e, e * 0.5]);
            l.extend([0, 1, UNKNOWN]);
        }
        let k = fit(&c, &l).unwrap();
        assert!((k.labels[0].mean + 2.0).abs() < 0.05 && (k.labels[1].mean - 2.0).abs() < 0.05);
        assert_eq!(decide(&k, -2.1), Some(0));
        assert_eq!(decide(&k, 1.9), Some(1));
        assert_eq!(decide(&k, 0.0), None);
        assert_eq!(decide(&k, 40.0), None, "far beyond every label reads as unknown");
        assert_eq!(accuracy(&k, &c, &l), 1.0);
    }

    #[test]
    fn a_missing_label_is_an_error() {
        assert_eq!(fit(&[0.0, 1.0, 2.0], &[0, 0, 0]), Err(MissingLabel { label: 1 }));
    }
}
