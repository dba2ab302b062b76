//! The task essence over N demonstrations: a consensus of their plans, on (target,
//! referent, new symbol), with bounded capacities.
//!
//! One demonstration's missed or extra step must not decide it (the paper keeps the
//! steps found in *all* demonstrations, so one demo that misses "above" drops it for
//! good, and the essence gets worse with more demonstrations). So:
//!
//! - **Steps by support.** A step is a key with its occurrence number within a plan
//!   (the second "off" of a plan is another step than its first). Its support is the
//!   number of plans that hold it; the essence keeps the steps held by more than half of
//!   the plans (for one plan, all of its steps; for two, those both share).
//! - **Order by alignment.** The kept steps are ordered by how the plans order them:
//!   for each two kept steps, the plans that hold both vote on which comes first, and
//!   the steps are sorted by their wins less their losses (a Copeland ranking); ties go
//!   to the earlier mean relative position, then to the key.
//!
//! Nothing depends on the order the plans come in, so the essence of a set is the same
//! in every order. It is cheap enough to recompute after every demonstration (online).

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

impl StepKey {
    /// A total order for ties: target, referent, then the symbol in code order.
    fn rank(&self) -> (u8, u8, Relation) {
        (self.target, self.referent, self.to)
    }
}

/// A step of the consensus: a key, which of its occurrences in a plan, and its support.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    key: StepKey,
    occurrence: u8,
    support: u8,
    /// Copeland score: pairwise wins minus losses.
    score: i16,
    /// Mean position over the plans that hold it, as a fraction of their lengths.
    mean_position: f32,
}

/// Where the `occurrence`-th `key` sits in `plan`.
fn position(plan: &[Step], key: &StepKey, occurrence: u8) -> Option<usize> {
    plan.iter().enumerate().filter(|(_, s)| StepKey::from(*s) == *key).nth(usize::from(occurrence)).map(|(i, _)| i)
}

/// Every (key, occurrence) any plan holds, with its support and mean position.
fn candidates<const N: usize>(plans: &[&[Step]], out: &mut heapless::Vec<Candidate, N>) -> Result<(), CapacityError> {
    out.clear();
    for plan in plans {
        for (i, s) in plan.iter().enumerate() {
            let key = StepKey::from(s);
            let occurrence = plan[..i].iter().filter(|p| StepKey::from(*p) == key).count();
            let occurrence = u8::try_from(occurrence).map_err(|_| CapacityError::PlanSteps(N))?;
            if out.iter().any(|c| c.key == key && c.occurrence == occurrence) {
                continue;
            }
            let (mut support, mut sum) = (0u8, 0.0f32);
            for p in plans {
                if let Some(at) = position(p, &key, occurrence) {
                    support = support.saturating_add(1);
                    sum += (at as f32 + 0.5) / p.len() as f32;
                }
            }
            let c = Candidate { key, occurrence, support, score: 0, mean_position: sum / f32::from(support) };
            out.push(c).map_err(|_| CapacityError::PlanSteps(N))?;
        }
    }
    Ok(())
}

/// The consensus of the plans: the steps more than half of them hold, in the order they
/// agree on (module doc). `out` holds at most `N` steps, and at most `N` distinct steps
/// may occur over all plans.
pub fn essence<const N: usize>(plans: &[&[Step]], out: &mut heapless::Vec<StepKey, N>) -> Result<(), CapacityError> {
    const { assert!(N <= 255, "essence capacity") };
    out.clear();
    if plans.len() > usize::from(u8::MAX) {
        return Err(CapacityError::PlanSteps(N));
    }
    let mut all: heapless::Vec<Candidate, N> = heapless::Vec::new();
    candidates(plans, &mut all)?;
    all.retain(|c| 2 * usize::from(c.support) > plans.len());
    for a in 0..all.len() {
        let mut score = 0i16;
        for b in (0..all.len()).filter(|&b| b != a) {
            for p in plans {
                let pa = position(p, &all[a].key, all[a].occurrence);
                let pb = position(p, &all[b].key, all[b].occurrence);
                if let (Some(pa), Some(pb)) = (pa, pb) {
                    score += if pa < pb { 1 } else { -1 };
                }
            }
        }
        all[a].score = score;
    }
    all.sort_unstable_by(|x, y| {
        y.score
            .cmp(&x.score)
            .then(x.mean_position.total_cmp(&y.mean_position))
            .then(x.key.rank().cmp(&y.key.rank()))
            .then(x.occurrence.cmp(&y.occurrence))
    });
    for c in &all {
        out.push(c.key).map_err(|_| CapacityError::PlanSteps(N))?;
    }
    Ok(())
}
