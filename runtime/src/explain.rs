//! Online explanation (METHOD.md section 5): per (target, referent) pair and per cycle,
//! the movement likelihood-ratio test, the symbol of every group from K, and plan steps
//! (a change to a known symbol while moving). Capacities are const generics; exceeding
//! one is a typed error, never an allocation.

use shared::Relation;

use crate::model::Model;

/// A bounded capacity was exceeded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CapacityError {
    /// More pairs than the explainer holds.
    Pairs(usize),
    /// More plan steps than the explainer holds.
    PlanSteps(usize),
}

impl std::fmt::Display for CapacityError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CapacityError::Pairs(n) => write!(f, "more than {n} (target, referent) pairs"),
            CapacityError::PlanSteps(n) => write!(f, "plan longer than {n} steps"),
        }
    }
}

impl std::error::Error for CapacityError {}

/// One plan step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    /// Frame (sequence) the change was seen in.
    pub frame: u64,
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// The previous symbol (`None` = unknown).
    pub from: Option<Relation>,
    /// The new symbol.
    pub to: Relation,
}

/// The state of one pair after a cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairState<const G: usize> {
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// The relational latent.
    pub c: [f32; G],
    /// Whether the movement test says the pair is changing.
    pub moving: bool,
    /// The symbol per group.
    pub symbols: [Option<Relation>; G],
}

/// Tracks up to `P` pairs and a plan of up to `S` steps.
pub struct Explainer<const P: usize, const S: usize, const G: usize> {
    pairs: heapless::Vec<PairState<G>, P>,
    primed: heapless::Vec<bool, P>,
    plan: heapless::Vec<Step, S>,
}

impl<const P: usize, const S: usize, const G: usize> Default for Explainer<P, S, G> {
    fn default() -> Self {
        Explainer { pairs: heapless::Vec::new(), primed: heapless::Vec::new(), plan: heapless::Vec::new() }
    }
}

impl<const P: usize, const S: usize, const G: usize> Explainer<P, S, G> {
    /// Forgets every pair and the plan (a new demonstration).
    pub fn reset(&mut self) {
        self.pairs.clear();
        self.primed.clear();
        self.plan.clear();
    }

    /// The plan so far.
    pub fn plan(&self) -> &[Step] {
        &self.plan
    }

    /// The pairs' latest states.
    pub fn pairs(&self) -> &[PairState<G>] {
        &self.pairs
    }

    /// Feeds one pair's `c` for frame `frame`; returns its new state.
    pub fn update<const SIDE: usize>(
        &mut self,
        model: &Model<SIDE, G>,
        frame: u64,
        target: u8,
        referent: u8,
        c: [f32; G],
    ) -> Result<PairState<G>, CapacityError> {
        let i = match self.pairs.iter().position(|p| p.target == target && p.referent == referent) {
            Some(i) => i,
            None => {
                let blank = PairState { target, referent, c, moving: false, symbols: [None; G] };
                self.pairs.push(blank).map_err(|_| CapacityError::Pairs(P))?;
                self.primed.push(false).map_err(|_| CapacityError::Pairs(P))?;
                self.pairs.len() - 1
            }
        };
        let before = self.pairs[i];
        let moving = self.primed[i] && model.moving(&before.c, &c);
        let symbols: [Option<Relation>; G] = std::array::from_fn(|g| model.symbol(g, c[g]));
        if moving {
            for (now, was) in symbols.iter().zip(before.symbols.iter()) {
                if let Some(to) = *now
                    && *was != Some(to)
                {
                    let step = Step { frame, target, referent, from: *was, to };
                    self.plan.push(step).map_err(|_| CapacityError::PlanSteps(S))?;
                }
            }
        }
        let state = PairState { target, referent, c, moving, symbols };
        self.pairs[i] = state;
        self.primed[i] = true;
        Ok(state)
    }
}
