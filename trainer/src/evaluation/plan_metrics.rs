//! How close an explained plan is to the ground truth, the paper's way (figure 5): the
//! task essence of the first n demonstrations (their consensus, `runtime_core::essence`)
//! filters each demonstration's explained plan; each filtered plan is compared with the
//! ground-truth essence Y by eq. 3 ([`eq3`]: positions i <= |Y| that differ, over |Y|),
//! by the normalised Levenshtein distance ([`levenshtein`]: edits, over |Y|) and by
//! equality ([`exact`]); each is averaged over the demonstrations and over seeded orders
//! of the demonstrations.

use runtime_core::CapacityError;
use runtime_core::Step;
use runtime_core::{StepKey, essence};

/// Most steps a plan may have here (runtime_core::essence's bound).
pub const CAPACITY: usize = 128;

/// Demonstration orders averaged over (the first is the recorded order).
pub const ORDERS: usize = 10;

fn steps(keys: &[StepKey]) -> Vec<Step> {
    keys.iter().map(|k| Step { frame: 0, target: k.target, referent: k.referent, from: None, to: k.to }).collect()
}

/// The steps every plan shares, in order (runtime's `essence`).
pub fn essence_of(plans: &[&[StepKey]]) -> Result<Vec<StepKey>, CapacityError> {
    let owned: Vec<Vec<Step>> = plans.iter().map(|p| steps(p)).collect();
    let refs: Vec<&[Step]> = owned.iter().map(Vec::as_slice).collect();
    let mut out: heapless::Vec<StepKey, CAPACITY> = heapless::Vec::new();
    essence(&refs, &mut out)?;
    Ok(out.to_vec())
}

/// Paper eq. 3 exactly: (1 / |Y|) times the number of positions i <= |Y| where Y^_i
/// differs from Y_i (a position Y^ lacks differs; steps of Y^ beyond |Y| are not
/// counted), so it lies in [0, 1]; 0 for an empty Y.
pub fn eq3(y: &[StepKey], y_hat: &[StepKey]) -> f32 {
    if y.is_empty() {
        return 0.0;
    }
    let differ = (0..y.len()).filter(|&k| y_hat.get(k) != Some(&y[k])).count();
    differ as f32 / y.len() as f32
}

/// Whether the explained plan is the ground truth, step for step.
pub fn exact(y: &[StepKey], y_hat: &[StepKey]) -> bool {
    y == y_hat
}

/// Levenshtein distance (insertions, deletions, substitutions) over |Y|.
pub fn levenshtein(y: &[StepKey], y_hat: &[StepKey]) -> f32 {
    let mut row: Vec<usize> = (0..=y_hat.len()).collect();
    for (i, a) in y.iter().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, b) in y_hat.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = (prev + usize::from(a != b)).min(row[j] + 1).min(here + 1);
            prev = here;
        }
    }
    normalised(row[y_hat.len()], y.len())
}

fn normalised(edits: usize, len: usize) -> f32 {
    match (edits, len) {
        (0, _) => 0.0,
        (_, 0) => 1.0,
        _ => edits as f32 / len as f32,
    }
}

/// A seeded permutation of `0..n` (order 0 is the identity).
pub fn order(n: usize, k: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).collect();
    if k > 0 {
        crate::training::data::shuffle(&mut v, 0x5eed_0000 + k as u64);
    }
    v
}

/// One point of a behaviour's figure-5 curves: after n demonstrations, each metric
/// averaged over the demonstrations and [`ORDERS`] orders.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurvePoint {
    /// [`eq3`].
    pub eq3: f32,
    /// [`levenshtein`].
    pub levenshtein: f32,
    /// The fraction of [`exact`] plans.
    pub exact: f32,
}

/// One behaviour's figure-5 curves: for n = 1..=N demonstrations, each filtered plan
/// against the ground-truth essence of all N demonstrations.
pub fn curves(plans: &[Vec<StepKey>], truths: &[Vec<StepKey>]) -> Result<Vec<CurvePoint>, CapacityError> {
    let n = plans.len();
    let truth_refs: Vec<&[StepKey]> = truths.iter().map(Vec::as_slice).collect();
    let y = essence_of(&truth_refs)?;
    let mut sums = vec![[0.0f64; 3]; n];
    for k in 0..ORDERS {
        let ord = order(n, k);
        for m in 1..=n {
            let first: Vec<&[StepKey]> = ord[..m].iter().map(|&i| plans[i].as_slice()).collect();
            let e = essence_of(&first)?;
            for p in plans {
                let filtered = essence_of(&[p.as_slice(), e.as_slice()])?;
                sums[m - 1][0] += f64::from(eq3(&y, &filtered));
                sums[m - 1][1] += f64::from(levenshtein(&y, &filtered));
                sums[m - 1][2] += f64::from(u8::from(exact(&y, &filtered)));
            }
        }
    }
    let d = (ORDERS * n.max(1)) as f64;
    let mean = |v: f64| (v / d) as f32;
    Ok(sums.into_iter().map(|[a, b, c]| CurvePoint { eq3: mean(a), levenshtein: mean(b), exact: mean(c) }).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared::Relation::{self, *};

    fn keys(r: &[Relation]) -> Vec<StepKey> {
        r.iter().map(|&to| StepKey { target: 2, referent: 1, to }).collect()
    }

    #[test]
    fn eq3_and_levenshtein_are_normalised_by_the_ground_truth() {
        let y = keys(&[Behind, Right, Front]);
        assert_eq!(eq3(&y, &y), 0.0);
        // One step missing at the front shifts every position (eq. 3) but is one edit.
        let short = keys(&[Right, Front]);
        assert_eq!(eq3(&y, &short), 1.0);
        assert!((levenshtein(&y, &short) - 1.0 / 3.0).abs() < 1e-6);
        // Eq. 3 reads positions up to |Y| only: extra steps after them cost nothing
        // there, and however long Y^ is the figure stays at most 1.
        let longer = keys(&[Behind, Right, Front, Left, Far]);
        assert_eq!(eq3(&y, &longer), 0.0);
        assert!(!exact(&y, &longer));
        let wrong = keys(&[Left, Far, Below, Above, Left, Right, Front]);
        assert_eq!(eq3(&y, &wrong), 1.0);
        assert!((eq3(&y, &keys(&[Behind, Left, Front])) - 1.0 / 3.0).abs() < 1e-6);
        assert_eq!(eq3(&[], &[]), 0.0);
        assert_eq!(levenshtein(&[], &short), 1.0);
    }

    #[test]
    fn the_essence_filters_each_plan_and_the_curve_reaches_zero() {
        let truth = keys(&[Behind, Right, Front]);
        let noisy = [keys(&[Behind, Left, Right, Front]), keys(&[Far, Behind, Right, Front]), truth.clone()];
        let truths = vec![truth.clone(); 3];
        let c = curves(&noisy, &truths).unwrap();
        assert_eq!(c.len(), 3);
        assert!(c[0].levenshtein > 0.0, "one demonstration keeps its own extra steps");
        assert!(c[0].exact < 1.0);
        assert_eq!(
            c[2],
            CurvePoint { eq3: 0.0, levenshtein: 0.0, exact: 1.0 },
            "the essence of all three is the truth"
        );
    }

    #[test]
    fn orders_are_permutations() {
        let mut o = order(8, 3);
        assert_ne!(o, order(8, 0));
        o.sort_unstable();
        assert_eq!(o, (0..8).collect::<Vec<_>>());
    }
}
