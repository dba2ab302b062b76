//! K's decision: which label (or unknown) a value of `c` in one group stands for, on
//! the artifact's own type, so the runtime's model and the trainer's fit and evaluation
//! all use this one rule.
//!
//! Beyond a label's mean (on the side away from the other label) the value is that
//! label, whatever the components' widths: an unknown component never claims a label's
//! confident tail. Between the two means the weighted component likeliest at `c` wins
//! (weights are the priors: label frequencies where K was fitted); an unknown component
//! winning there reads as unknown.

use super::{GroupGaussians, Normal};

fn log_weighted(c: f32, n: &Normal) -> f32 {
    let z = (c - n.mean) / n.std;
    -0.5 * z * z - n.std.ln() + n.weight.ln()
}

impl GroupGaussians {
    /// The label index (0 or 1, in `ConceptGroup::labels` order) K gives `c`, `None`
    /// for unknown (or a non-finite `c`).
    pub fn decide(&self, c: f32) -> Option<usize> {
        decide(self, c)
    }
}

fn decide(k: &GroupGaussians, c: f32) -> Option<usize> {
    if !c.is_finite() {
        return None;
    }
    let [a, b] = &k.labels;
    let (lo, hi) = if a.mean <= b.mean { (0, 1) } else { (1, 0) };
    if c <= k.labels[lo].mean {
        return Some(lo);
    }
    if c >= k.labels[hi].mean {
        return Some(hi);
    }
    let (la, lb) = (log_weighted(c, a), log_weighted(c, b));
    let (label, best) = if lb > la { (1, lb) } else { (0, la) };
    if k.unknown.iter().any(|n| log_weighted(c, n) > best) { None } else { Some(label) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k(unknown_std: f32, unknown_weight: f32) -> GroupGaussians {
        GroupGaussians {
            labels: [Normal { mean: -1.0, std: 0.2, weight: 0.4 }, Normal { mean: 1.0, std: 0.5, weight: 0.4 }],
            unknown: [Normal { mean: 0.0, std: unknown_std, weight: unknown_weight }].into_iter().collect(),
        }
    }

    #[test]
    fn tails_belong_to_their_label_even_under_a_wide_unknown_component() {
        let k = k(3.0, 0.2);
        assert_eq!(decide(&k, -5.0), Some(0));
        assert_eq!(decide(&k, 9.0), Some(1));
        assert_eq!(decide(&k, -0.95), Some(0));
        assert_eq!(decide(&k, f32::NAN), None);
    }

    #[test]
    fn between_the_labels_the_weights_decide() {
        assert_eq!(decide(&k(1.0, 0.5), 0.0), None, "a likely unknown component claims the middle");
        assert_eq!(decide(&k(1.0, 1e-6), 0.0), Some(1), "an unlikely one does not; the wider label does");
    }
}
