//! The live explanation: per (target, referent) pair whether the target moves and its
//! current symbols, the plan found so far, and why the last refused task request was
//! refused (the operator's answer to "why not?").

use super::{MAX_PAIRS, MAX_PLAN_STEPS, Message, MessageError, NONE_CODE, Stamp};
use crate::concept::Relation;
use crate::spec::MAX_GROUPS;

/// One ordered pair's state in the current frame.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct PairExplanation {
    /// Target instance id.
    pub target: u8,
    /// Referent instance id.
    pub referent: u8,
    /// 1 when the movement test says the pair's relations are changing, else 0.
    pub moving: u8,
    _reserved: u8,
    /// One `Relation` code per `c` dimension, [`NONE_CODE`] where unknown.
    pub symbols: [u8; MAX_GROUPS],
    _reserved2: [u8; 2],
    /// The relational latent `c`, one value per group (0 beyond the model's groups):
    /// what the symbols were decided from, for plots.
    pub c: [f32; MAX_GROUPS],
}

impl PairExplanation {
    /// A pair's state; `symbols[g]` is the label of the model's `c` dimension `g`.
    pub fn new(target: u8, referent: u8, moving: bool, symbols: &[Option<Relation>]) -> PairExplanation {
        let mut codes = [NONE_CODE; MAX_GROUPS];
        for (c, s) in codes.iter_mut().zip(symbols) {
            *c = s.map_or(NONE_CODE, Relation::code);
        }
        PairExplanation {
            target,
            referent,
            moving: u8::from(moving),
            _reserved: 0,
            symbols: codes,
            _reserved2: [0; 2],
            c: [0.0; MAX_GROUPS],
        }
    }

    /// The pair with its latent `c` (the first `MAX_GROUPS` values).
    pub fn with_c(mut self, c: &[f32]) -> PairExplanation {
        for (slot, v) in self.c.iter_mut().zip(c) {
            *slot = *v;
        }
        self
    }
}

/// A change of symbol while moving: the target went from `from` to `to` with respect to
/// the referent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C)]
pub struct PlanStep {
    /// Sequence number of the frame the change was seen in.
    pub frame_sequence: u64,
    /// Target instance id.
    pub target: u8,
    /// Referent instance id.
    pub referent: u8,
    /// Previous label's `Relation` code, [`NONE_CODE`] if it was unknown.
    pub from: u8,
    /// New label's `Relation` code.
    pub to: u8,
    _reserved: [u8; 4],
}

impl PlanStep {
    /// A step.
    pub fn new(frame_sequence: u64, target: u8, referent: u8, from: Option<Relation>, to: Relation) -> PlanStep {
        PlanStep {
            frame_sequence,
            target,
            referent,
            from: from.map_or(NONE_CODE, Relation::code),
            to: to.code(),
            _reserved: [0; 4],
        }
    }
}

/// Bytes of a refusal's text (UTF-8, cut at a character boundary when longer).
pub const REFUSAL_CAPACITY: usize = 496;

/// Why a task request was refused, in words ("the target: the description matches no
/// object in view: object 2 (red 0.80, cube 0.89)"), with the request's stamp so that its
/// sender knows it is about its own request.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Refusal {
    /// The refused request's stamp; zero when none was refused yet.
    pub request: Stamp,
    len: u16,
    _reserved: [u8; 6],
    text: [u8; REFUSAL_CAPACITY],
}

impl Default for Refusal {
    fn default() -> Self {
        Refusal { request: Stamp::default(), len: 0, _reserved: [0; 6], text: [0; REFUSAL_CAPACITY] }
    }
}

impl Refusal {
    /// The refusal of `request` for the reason `why` says, written without allocating;
    /// a longer text is cut at a character boundary.
    pub fn new(request: Stamp, why: &dyn core::fmt::Display) -> Refusal {
        let mut r = Refusal { request, ..Refusal::default() };
        let mut w = Cut { buf: &mut r.text, len: 0 };
        // `Cut` never fails: it drops what does not fit.
        let _ = core::fmt::write(&mut w, format_args!("{why}"));
        r.len = w.len as u16;
        r
    }

    /// The reason, or `None` when no request was refused yet; an error when the text is
    /// not what [`Refusal::new`] writes.
    pub fn reason(&self) -> Result<Option<&str>, MessageError> {
        let n = usize::from(self.len);
        if n > REFUSAL_CAPACITY {
            return Err(MessageError::CountExceeded { field: "refusal.len", count: n, capacity: REFUSAL_CAPACITY });
        }
        if self.request == Stamp::default() {
            return Ok(None);
        }
        core::str::from_utf8(&self.text[..n]).map(Some).map_err(|e| MessageError::NotUtf8 { offset: e.valid_up_to() })
    }
}

/// A `fmt::Write` into a fixed buffer that keeps what fits, whole characters only.
struct Cut<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl core::fmt::Write for Cut<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let room = self.buf.len() - self.len;
        let mut n = s.len().min(room);
        while !s.is_char_boundary(n) {
            n -= 1;
        }
        self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}

const EMPTY_PAIR: PairExplanation = PairExplanation {
    target: 0,
    referent: 0,
    moving: 0,
    _reserved: 0,
    symbols: [NONE_CODE; MAX_GROUPS],
    _reserved2: [0; 2],
    c: [0.0; MAX_GROUPS],
};
const EMPTY_STEP: PlanStep =
    PlanStep { frame_sequence: 0, target: 0, referent: 0, from: NONE_CODE, to: NONE_CODE, _reserved: [0; 4] };

/// The explanation published once per perception cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Explanation {
    /// Sequence and publish time.
    pub stamp: Stamp,
    /// Sequence number of the camera frame explained.
    pub frame_sequence: u64,
    /// Pairs in use.
    pub pair_count: u8,
    /// Plan steps in use.
    pub plan_len: u8,
    _reserved: [u8; 6],
    /// Per pair.
    pub pairs: [PairExplanation; MAX_PAIRS],
    /// The plan so far, oldest first.
    pub plan: [PlanStep; MAX_PLAN_STEPS],
    /// Why the last refused task request was refused.
    pub last_refusal: Refusal,
}

impl Default for Explanation {
    fn default() -> Self {
        Explanation {
            stamp: Stamp::default(),
            frame_sequence: 0,
            pair_count: 0,
            plan_len: 0,
            _reserved: [0; 6],
            pairs: [EMPTY_PAIR; MAX_PAIRS],
            plan: [EMPTY_STEP; MAX_PLAN_STEPS],
            last_refusal: Refusal::default(),
        }
    }
}

fn ids_ok(target: u8, referent: u8) -> bool {
    let valid = |id: u8| id != 0 && id != NONE_CODE;
    valid(target) && valid(referent) && target != referent
}

impl Explanation {
    /// The pairs in use.
    pub fn pairs(&self) -> &[PairExplanation] {
        &self.pairs[..usize::from(self.pair_count).min(MAX_PAIRS)]
    }

    /// The plan steps in use.
    pub fn plan(&self) -> &[PlanStep] {
        &self.plan[..usize::from(self.plan_len).min(MAX_PLAN_STEPS)]
    }
}

impl Message for Explanation {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        self.last_refusal.reason()?;
        let n = usize::from(self.pair_count);
        if n > MAX_PAIRS {
            return Err(MessageError::CountExceeded { field: "pair_count", count: n, capacity: MAX_PAIRS });
        }
        let m = usize::from(self.plan_len);
        if m > MAX_PLAN_STEPS {
            return Err(MessageError::CountExceeded { field: "plan_len", count: m, capacity: MAX_PLAN_STEPS });
        }
        for (index, p) in self.pairs().iter().enumerate() {
            if !ids_ok(p.target, p.referent) {
                return Err(MessageError::Inconsistent { field: "pairs.ids", index });
            }
            if p.moving > 1 {
                return Err(MessageError::OutOfRange { field: "pairs.moving", index });
            }
            if !p.c.iter().all(|v| v.is_finite()) {
                return Err(MessageError::NonFinite { field: "pairs.c", index });
            }
            let mut groups = [false; crate::concept::ConceptGroup::COUNT];
            for &code in &p.symbols {
                if code == NONE_CODE {
                    continue;
                }
                let Some(r) = Relation::from_code(code) else {
                    return Err(MessageError::OutOfRange { field: "pairs.symbols", index });
                };
                if core::mem::replace(&mut groups[r.group() as usize], true) {
                    return Err(MessageError::Inconsistent { field: "pairs.symbols", index });
                }
            }
        }
        let mut last_frame = 0;
        for (index, s) in self.plan().iter().enumerate() {
            if !ids_ok(s.target, s.referent) {
                return Err(MessageError::Inconsistent { field: "plan.ids", index });
            }
            let Some(to) = Relation::from_code(s.to) else {
                return Err(MessageError::OutOfRange { field: "plan.to", index });
            };
            if s.from != NONE_CODE {
                let Some(from) = Relation::from_code(s.from) else {
                    return Err(MessageError::OutOfRange { field: "plan.from", index });
                };
                if from.group() != to.group() || from == to {
                    return Err(MessageError::Inconsistent { field: "plan.from", index });
                }
            }
            if s.frame_sequence < last_frame || s.frame_sequence > self.frame_sequence {
                return Err(MessageError::Inconsistent { field: "plan.frame_sequence", index });
            }
            last_frame = s.frame_sequence;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_carries_its_reason_cut_at_a_character_and_a_bad_one_is_refused() {
        assert_eq!(Explanation::default().last_refusal.reason(), Ok(None));
        let r = Refusal::new(Stamp::new(3, 9), &"the target: matches no object in view");
        assert_eq!(r.request, Stamp::new(3, 9));
        assert_eq!(r.reason(), Ok(Some("the target: matches no object in view")));
        // 'é' is two bytes: a text one byte too long for the last one ends before it.
        let long = "a".repeat(REFUSAL_CAPACITY - 1) + "é";
        let cut = Refusal::new(Stamp::new(1, 1), &long);
        assert_eq!(cut.reason(), Ok(Some("a".repeat(REFUSAL_CAPACITY - 1).as_str())));
        let mut e = Explanation { stamp: Stamp::new(1, 1), last_refusal: r, ..Explanation::default() };
        assert_eq!(e.validate(None), Ok(()));
        e.last_refusal.text[0] = 0xff;
        assert_eq!(e.validate(None), Err(MessageError::NotUtf8 { offset: 0 }));
        e.last_refusal.len = REFUSAL_CAPACITY as u16 + 1;
        assert!(matches!(e.validate(None), Err(MessageError::CountExceeded { field: "refusal.len", .. })));
    }
}
