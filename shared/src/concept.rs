//! Relational concept groups and their mutually exclusive labels.
//!
//! Each group is one dimension of the relational latent `c` and has exactly two labels.
//! "Unknown" is not a label: a pair whose relation in a group is undecided simply has no
//! label there (`Option<Relation>` / [`RelationSet`]).

use core::fmt;

use crate::attribute::Shape;
use crate::vocab_enum::vocab_enum;

vocab_enum! {
    /// A relational concept group. BlocksWorld uses the first six, the robot tasks use
    /// off/on, not facing/facing and out/in.
    pub enum ConceptGroup {
        LeftRight = "left-right",
        FrontBehind = "front-behind",
        BelowAbove = "below-above",
        FarClose = "far-close",
        OffOn = "off-on",
        OutIn = "out-in",
        Facing = "facing",
    }
}

/// The six BlocksWorld groups, in the order of `c`'s dimensions.
pub const BLOCKSWORLD_GROUPS: [ConceptGroup; 6] = [
    ConceptGroup::LeftRight,
    ConceptGroup::FrontBehind,
    ConceptGroup::BelowAbove,
    ConceptGroup::FarClose,
    ConceptGroup::OffOn,
    ConceptGroup::OutIn,
];

/// The three robot-task groups, in the order of `c`'s dimensions.
pub const ROBOT_GROUPS: [ConceptGroup; 3] = [ConceptGroup::OffOn, ConceptGroup::Facing, ConceptGroup::OutIn];

impl ConceptGroup {
    /// Whether the group says anything about a (target, referent) pair of these shapes:
    /// on/off only between two non-containers; out/in only for a non-container target
    /// and a container referent; facing only for a cup as target; the spatial groups
    /// always. The labeller labels, K is fitted and the explainer explains only pairs a
    /// group applies to.
    pub const fn applies(self, target: Shape, referent: Shape) -> bool {
        match self {
            ConceptGroup::OffOn => !target.is_container() && !referent.is_container(),
            ConceptGroup::OutIn => !target.is_container() && referent.is_container(),
            ConceptGroup::Facing => matches!(target, Shape::Cup),
            _ => true,
        }
    }

    /// [`ConceptGroup::applies`] where both shapes are known; a group applies when a
    /// shape is not (K, not the vocabulary, decides then).
    pub const fn applies_to(self, target: Option<Shape>, referent: Option<Shape>) -> bool {
        match (target, referent) {
            (Some(t), Some(r)) => self.applies(t, r),
            _ => true,
        }
    }

    /// The group's two labels; a head's output `k` is `labels()[k]`.
    pub const fn labels(self) -> [Relation; 2] {
        use Relation::*;
        match self {
            ConceptGroup::LeftRight => [Left, Right],
            ConceptGroup::FrontBehind => [Front, Behind],
            ConceptGroup::BelowAbove => [Below, Above],
            ConceptGroup::FarClose => [Far, Close],
            ConceptGroup::OffOn => [Off, On],
            ConceptGroup::OutIn => [Out, In],
            ConceptGroup::Facing => [NotFacing, Facing],
        }
    }
}

/// A relation label: what holds between a target and a referent in one group.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Relation {
    /// Target is left of the referent (about -x).
    Left,
    /// Target is right of the referent (about +x).
    Right,
    /// Target is in front of the referent (about -y, toward the camera).
    Front,
    /// Target is behind the referent (about +y).
    Behind,
    /// Target is below the referent (-z).
    Below,
    /// Target is above the referent (+z).
    Above,
    /// Target is far from the referent.
    Far,
    /// Target is close to the referent.
    Close,
    /// Target is not resting on the referent.
    Off,
    /// Target rests on the referent.
    On,
    /// Target is out of the container referent.
    Out,
    /// Target is in the container referent.
    In,
    /// Target's opening is not turned toward the referent.
    NotFacing,
    /// Target's opening is turned toward the referent.
    Facing,
}

impl Relation {
    /// Every relation, in code order.
    pub const ALL: [Relation; 14] = {
        use Relation::*;
        [Left, Right, Front, Behind, Below, Above, Far, Close, Off, On, Out, In, NotFacing, Facing]
    };

    /// The group this label belongs to.
    pub const fn group(self) -> ConceptGroup {
        ConceptGroup::ALL[self as usize / 2]
    }

    /// The label's index within its group's head (0 or 1).
    pub const fn index(self) -> usize {
        self as usize % 2
    }

    /// The other label of the same group.
    pub const fn opposite(self) -> Relation {
        Relation::ALL[(self as usize) ^ 1]
    }

    /// The stable wire code.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The relation with this code, if any.
    pub fn from_code(code: u8) -> Option<Relation> {
        Relation::ALL.get(usize::from(code)).copied()
    }

    /// The canonical phrase used between target and referent ("left of", "in front of").
    pub const fn phrase(self) -> &'static str {
        use Relation::*;
        match self {
            Left => "left of",
            Right => "right of",
            Front => "in front of",
            Behind => "behind",
            Below => "below",
            Above => "above",
            Far => "far from",
            Close => "close to",
            Off => "off",
            On => "on",
            Out => "out of",
            In => "in",
            NotFacing => "not facing",
            Facing => "facing",
        }
    }

    /// A short name for tables and plots ("left", "not-facing").
    pub const fn name(self) -> &'static str {
        use Relation::*;
        match self {
            Left => "left",
            Right => "right",
            Front => "front",
            Behind => "behind",
            Below => "below",
            Above => "above",
            Far => "far",
            Close => "close",
            Off => "off",
            On => "on",
            Out => "out",
            In => "in",
            NotFacing => "not-facing",
            Facing => "facing",
        }
    }
}

impl fmt::Display for Relation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.phrase())
    }
}

/// At most one label per concept group. A group with no label is unknown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct RelationSet {
    labels: [Option<Relation>; ConceptGroup::COUNT],
}

/// A second label for a group that already has one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GroupConflict {
    /// The label already in the set.
    pub existing: Relation,
    /// The label that was refused.
    pub refused: Relation,
}

impl RelationSet {
    /// The empty set: every group unknown.
    pub const EMPTY: RelationSet = RelationSet { labels: [None; ConceptGroup::COUNT] };

    /// Adds a label; refuses a second label for a group (even the same one twice, since
    /// a sentence that says it twice is malformed).
    pub fn insert(&mut self, relation: Relation) -> Result<(), GroupConflict> {
        let slot = &mut self.labels[relation.group() as usize];
        match *slot {
            Some(existing) => Err(GroupConflict { existing, refused: relation }),
            None => {
                *slot = Some(relation);
                Ok(())
            }
        }
    }

    /// Sets a group's label (or clears it with `None`), replacing what was there.
    pub fn set(&mut self, group: ConceptGroup, relation: Option<Relation>) {
        debug_assert!(relation.is_none_or(|r| r.group() == group));
        self.labels[group as usize] = relation;
    }

    /// The label of a group, or `None` when it is unknown.
    pub fn get(&self, group: ConceptGroup) -> Option<Relation> {
        self.labels[group as usize]
    }

    /// The known labels, in group order.
    pub fn iter(&self) -> impl Iterator<Item = Relation> + '_ {
        self.labels.iter().flatten().copied()
    }

    /// How many groups have a label.
    pub fn len(&self) -> usize {
        self.iter().count()
    }

    /// True when no group has a label.
    pub fn is_empty(&self) -> bool {
        self.labels.iter().all(Option::is_none)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_relation_belongs_to_the_group_that_lists_it() {
        for &g in ConceptGroup::ALL {
            for (k, r) in g.labels().into_iter().enumerate() {
                assert_eq!(r.group(), g);
                assert_eq!(r.index(), k);
                assert_eq!(r.opposite().opposite(), r);
                assert_ne!(r.opposite(), r);
                assert_eq!(Relation::from_code(r.code()), Some(r));
            }
        }
        assert_eq!(Relation::from_code(14), None);
    }

    #[test]
    fn set_refuses_second_label_of_a_group() {
        let mut s = RelationSet::EMPTY;
        s.insert(Relation::Left).unwrap();
        s.insert(Relation::Front).unwrap();
        let err = s.insert(Relation::Right).unwrap_err();
        assert_eq!(err, GroupConflict { existing: Relation::Left, refused: Relation::Right });
        assert_eq!(s.len(), 2);
        assert_eq!(s.get(ConceptGroup::LeftRight), Some(Relation::Left));
        assert_eq!(s.get(ConceptGroup::OffOn), None);
    }
}
