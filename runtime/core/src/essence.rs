//! The task essence over N demonstrations: the plan steps all of them share, in order
//! (a longest common subsequence, folded demo by demo), on (target, referent, new
//! symbol), with bounded capacities.
//!
//! A fold can choose between common subsequences of one length, and a wrong choice is
//! lost for good: [behind, right, above, front] and [behind, above, right, front] share
//! [behind, right, front] and [behind, above, front], and if a third demonstration has
//! no "above", only the first survives it. So where the choice is open, the fold keeps
//! the step more of all the demonstrations have (its *support*), which makes the
//! essence the same whatever order the demonstrations come in, for such cases.

use shared::Relation;

use crate::{CapacityError, Step};

/// What makes two steps of different demos the same step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepKey {
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// The new symbol.
    pub to: Relation,
}

impl From<&Step> for StepKey {
    fn from(s: &Step) -> Self {
        StepKey { target: s.target, referent: s.referent, to: s.to }
    }
}

/// The longest common subsequence of `a` and `b` (each at most `N` long) into `out`;
/// between subsequences of one length, the one whose steps have more `support`.
fn lcs<const N: usize>(
    a: &[StepKey],
    b: &[StepKey],
    support: impl Fn(&StepKey) -> usize,
    out: &mut heapless::Vec<StepKey, N>,
) -> Result<(), CapacityError> {
    if a.len() > N || b.len() > N {
        return Err(CapacityError::PlanSteps(N));
    }
    // The table lives on the stack: (N + 1)^2 bytes of lengths (N <= 255).
    let mut t = [[0u8; 256]; 256];
    for i in (0..a.len()).rev() {
        for j in (0..b.len()).rev() {
            t[i][j] = if a[i] == b[j] { t[i + 1][j + 1] + 1 } else { t[i + 1][j].max(t[i][j + 1]) };
        }
    }
    out.clear();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i] == b[j] {
            out.push(a[i]).map_err(|_| CapacityError::PlanSteps(N))?;
            i += 1;
            j += 1;
        } else if t[i + 1][j] > t[i][j + 1] || (t[i + 1][j] == t[i][j + 1] && support(&a[i]) <= support(&b[j])) {
            // Skip a[i]: the longer rest is without it, or both are as long and b[j] is
            // the step more demonstrations share.
            i += 1;
        } else {
            j += 1;
        }
    }
    Ok(())
}

/// The steps common to every plan, in order.
pub fn essence<const N: usize>(plans: &[&[Step]], out: &mut heapless::Vec<StepKey, N>) -> Result<(), CapacityError> {
    const { assert!(N <= 255, "essence capacity") };
    out.clear();
    let Some(first) = plans.first() else { return Ok(()) };
    for s in first.iter() {
        out.push(StepKey::from(s)).map_err(|_| CapacityError::PlanSteps(N))?;
    }
    let mut next: heapless::Vec<StepKey, N> = heapless::Vec::new();
    let mut keys: heapless::Vec<StepKey, N> = heapless::Vec::new();
    let support = |k: &StepKey| plans.iter().filter(|p| p.iter().any(|s| StepKey::from(s) == *k)).count();
    for plan in &plans[1..] {
        keys.clear();
        for s in plan.iter() {
            keys.push(StepKey::from(s)).map_err(|_| CapacityError::PlanSteps(N))?;
        }
        lcs(out, &keys, support, &mut next)?;
        std::mem::swap(out, &mut next);
    }
    Ok(())
}

/// Paper eq. 3: the fraction of positions where two plans differ (over the longer).
pub fn edit_fraction(a: &[StepKey], b: &[StepKey]) -> f32 {
    let n = a.len().max(b.len());
    if n == 0 {
        return 0.0;
    }
    let same = a.iter().zip(b).filter(|(x, y)| x == y).count();
    (n - same) as f32 / n as f32
}
