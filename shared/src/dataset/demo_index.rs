//! A demo set's index (`demos.json`), typed: which set, each demo's behaviour, split and
//! ground-truth plan, with the words the JSON has always used. [`DemoSet`] reads the
//! index and its frames and checks that they agree.

use std::path::{Path, PathBuf};
use std::string::String;
use std::vec::Vec;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{Frames, FramesError};
use crate::concept::{BLOCKSWORLD_GROUPS, ConceptGroup, ROBOT_GROUPS, Relation, RelationSet};

/// Least fraction of a mover's unoccluded mask that must be in view for the ground
/// truth to judge its relations on a frame.
pub const VISIBLE_ENOUGH: f32 = 0.5;

/// Fewest frames (seen ones) a label must hold to count in the ground truth: at 10
/// frames/s, a relation held for less than 0.3 s is passed through, not reached.
pub const MIN_HOLD: usize = 3;

/// A word that names no variant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownWord {
    /// The enum it was read as.
    pub kind: &'static str,
    /// The word.
    pub word: String,
}

impl core::fmt::Display for UnknownWord {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "unknown {} \"{}\"", self.kind, self.word)
    }
}

impl std::error::Error for UnknownWord {}

crate::vocab_enum::vocab_enum! {
    words
    /// Which demo set.
    pub enum SetKind {
        /// Six single-group behaviours.
        Repetitive = "repetitive",
        /// Three multi-step behaviours.
        Chained = "chained",
        /// The three robot tasks.
        Robot = "robot",
    }
}

impl SetKind {
    /// The concept groups its plans are written in.
    pub fn groups(self) -> &'static [ConceptGroup] {
        if self == SetKind::Robot { &ROBOT_GROUPS } else { &BLOCKSWORLD_GROUPS }
    }
}

crate::vocab_enum::vocab_enum! {
    words
    /// Which half of a set a demo belongs to.
    pub enum Split {
        /// Fitted on.
        Train = "train",
        /// Held out.
        Test = "test",
    }
}

crate::vocab_enum::vocab_enum! {
    words
    /// A task the robot repeats: one relational goal between a held object and a
    /// referent.
    pub enum RobotTask {
        /// Put the cube on the cup.
        On = "on",
        /// Turn the cup to face the other cup.
        Facing = "facing",
        /// Put the cube in the bowl.
        In = "in",
    }
}

impl RobotTask {
    /// The goal relation the task reaches.
    pub const fn goal(self) -> Relation {
        match self {
            RobotTask::On => Relation::On,
            RobotTask::Facing => Relation::Facing,
            RobotTask::In => Relation::In,
        }
    }
}

crate::vocab_enum::vocab_enum! {
    words
    /// What a demo shows: a repetitive behaviour (named after its group), a chained
    /// behaviour, or a robot task.
    pub enum Behaviour {
        /// Left to right and back.
        LeftRight = "left-right",
        /// Front to behind and back.
        FrontBehind = "front-behind",
        /// Below to above and back.
        BelowAbove = "below-above",
        /// Far to close and back.
        FarClose = "far-close",
        /// Off to on and back.
        OffOn = "off-on",
        /// Out to in and back.
        OutIn = "out-in",
        /// Around the referent in a C.
        CShape = "c-shape",
        /// Over the referent.
        JumpOver = "jump-over",
        /// Onto the referent and off again.
        OffOnOff = "off-on-off",
        /// The robot task "on".
        On = "on",
        /// The robot task "facing".
        Facing = "facing",
        /// The robot task "in".
        In = "in",
    }
}

impl Behaviour {
    /// The set a behaviour's demos are in.
    pub const fn set(self) -> SetKind {
        use Behaviour::*;
        match self {
            LeftRight | FrontBehind | BelowAbove | FarClose | OffOn | OutIn => SetKind::Repetitive,
            CShape | JumpOver | OffOnOff => SetKind::Chained,
            On | Facing | In => SetKind::Robot,
        }
    }

    /// The robot task, for a robot behaviour.
    pub const fn task(self) -> Option<RobotTask> {
        match self {
            Behaviour::On => Some(RobotTask::On),
            Behaviour::Facing => Some(RobotTask::Facing),
            Behaviour::In => Some(RobotTask::In),
            _ => None,
        }
    }

    /// The behaviours of a set, in the set's order.
    pub fn of(set: SetKind) -> impl Iterator<Item = Behaviour> {
        Behaviour::ALL.iter().copied().filter(move |b| b.set() == set)
    }
}

impl From<RobotTask> for Behaviour {
    fn from(t: RobotTask) -> Behaviour {
        match t {
            RobotTask::On => Behaviour::On,
            RobotTask::Facing => Behaviour::Facing,
            RobotTask::In => Behaviour::In,
        }
    }
}

/// Concept groups in JSON by their words ("left-right").
mod group_words {
    use super::*;

    pub(super) fn serialize<S: Serializer>(g: &ConceptGroup, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(g.word())
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ConceptGroup, D::Error> {
        let w = String::deserialize(d)?;
        ConceptGroup::from_word(&w)
            .ok_or_else(|| serde::de::Error::custom(UnknownWord { kind: "ConceptGroup", word: w }))
    }

    pub(super) mod many {
        use super::*;

        pub(crate) fn serialize<S: Serializer>(gs: &[ConceptGroup], s: S) -> Result<S::Ok, S::Error> {
            s.collect_seq(gs.iter().map(|g| g.word()))
        }

        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ConceptGroup>, D::Error> {
            let ws = Vec::<String>::deserialize(d)?;
            ws.into_iter()
                .map(|w| {
                    ConceptGroup::from_word(&w)
                        .ok_or_else(|| serde::de::Error::custom(UnknownWord { kind: "ConceptGroup", word: w }))
                })
                .collect()
        }
    }
}

fn relation_named(w: String) -> Result<Relation, UnknownWord> {
    Relation::ALL.into_iter().find(|r| r.name() == w).ok_or(UnknownWord { kind: "Relation", word: w })
}

/// Relations in JSON by their short names ("not-facing").
mod relation_names {
    use super::*;

    pub(super) fn serialize<S: Serializer>(r: &Relation, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(r.name())
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Relation, D::Error> {
        relation_named(String::deserialize(d)?).map_err(serde::de::Error::custom)
    }

    pub(super) mod optional {
        use super::*;

        pub(crate) fn serialize<S: Serializer>(r: &Option<Relation>, s: S) -> Result<S::Ok, S::Error> {
            match r {
                Some(r) => s.serialize_some(r.name()),
                None => s.serialize_none(),
            }
        }

        pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Relation>, D::Error> {
            Option::<String>::deserialize(d)?.map(relation_named).transpose().map_err(serde::de::Error::custom)
        }
    }
}

/// Strict labels in JSON: per frame one line of space-separated pairs in hex, instead
/// of one number per line.
mod pair_hex {
    use super::*;
    use core::fmt::Write as _;

    type Pair = [u8; 2 + ConceptGroup::COUNT];

    pub(super) fn serialize<S: Serializer>(frames: &[Vec<Pair>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(frames.iter().map(|pairs| {
            let mut line = String::with_capacity(pairs.len() * 19);
            for (k, p) in pairs.iter().enumerate() {
                if k > 0 {
                    line.push(' ');
                }
                for b in p {
                    let _ = write!(line, "{b:02x}");
                }
            }
            line
        }))
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<Pair>>, D::Error> {
        let lines = Vec::<String>::deserialize(d)?;
        lines
            .iter()
            .map(|line| {
                line.split_whitespace()
                    .map(|w| {
                        let mut p = [0u8; 2 + ConceptGroup::COUNT];
                        let ok = w.len() == 2 * p.len()
                            && p.iter_mut().enumerate().all(|(i, b)| {
                                u8::from_str_radix(w.get(2 * i..2 * i + 2).unwrap_or("zz"), 16).map(|v| *b = v).is_ok()
                            });
                        if ok { Ok(p) } else { Err(serde::de::Error::custom(std::format!("bad label pair \"{w}\""))) }
                    })
                    .collect()
            })
            .collect()
    }
}

/// One plan step: at `frame` (within the demo), `target` went from `from` to `to` in
/// `group` with respect to `referent`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanStep {
    /// Frame index within the demo.
    pub frame: usize,
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// The group.
    #[serde(with = "group_words")]
    pub group: ConceptGroup,
    /// Previous label, `None` if unknown.
    #[serde(with = "relation_names::optional")]
    pub from: Option<Relation>,
    /// New label.
    #[serde(with = "relation_names")]
    pub to: Relation,
}

/// One demo in `demos.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoInfo {
    /// Unique name.
    pub name: String,
    /// Behaviour or task.
    pub behaviour: Behaviour,
    /// Train or test.
    pub split: Split,
    /// Index of its first frame in `frames.bin`.
    pub start: usize,
    /// Number of frames.
    pub frames: usize,
    /// The demo's main target id (the object that moves; the first mover).
    pub target: u8,
    /// The demo's referent id.
    pub referent: u8,
    /// Whether an occluder hides the mover for a moment.
    pub occluded: bool,
    /// The instruction a user would give for the task.
    pub instruction: String,
    /// The plan Y.
    pub plan: Vec<PlanStep>,
    /// Per frame, per object (in the frame's order): the visible fraction of its
    /// unoccluded mask, what the ground truth judges visibility by.
    #[serde(default)]
    pub visible: Vec<Vec<f32>>,
    /// Per frame, the labels the plan was read from (the labeller's rules with
    /// every threshold moved a margin away from its boundary): one entry per ordered
    /// pair, (target, referent, one relation code per group, 0xFF unknown), as a record
    /// stores its pairs; in JSON one string per frame, each pair as 18 hex digits).
    /// Empty in sets written before it was recorded.
    #[serde(default, skip_serializing_if = "Vec::is_empty", with = "pair_hex")]
    pub truth_labels: Vec<Vec<[u8; 2 + ConceptGroup::COUNT]>>,
}

impl DemoInfo {
    /// The label of (target, referent) in `group` at frame `t` of the demo.
    pub fn truth_label(&self, t: usize, target: u8, referent: u8, group: ConceptGroup) -> Option<Relation> {
        let p = self.truth_labels.get(t)?.iter().find(|p| p[0] == target && p[1] == referent)?;
        Relation::from_code(p[2 + usize::from(group.code())]).filter(|r| r.group() == group)
    }

    /// The compact form of one frame's labels, for [`DemoInfo::truth_labels`].
    pub fn pack_labels(labels: &[(u8, u8, RelationSet)]) -> Vec<[u8; 2 + ConceptGroup::COUNT]> {
        labels
            .iter()
            .map(|(t, r, set)| {
                let mut p = [crate::messages::NONE_CODE; 2 + ConceptGroup::COUNT];
                p[0] = *t;
                p[1] = *r;
                for &g in ConceptGroup::ALL {
                    if let Some(x) = set.get(g) {
                        p[2 + usize::from(g.code())] = x.code();
                    }
                }
                p
            })
            .collect()
    }
}

/// `demos.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoIndex {
    /// Which set.
    pub kind: SetKind,
    /// Seed.
    pub seed: u64,
    /// Image side.
    pub side: usize,
    /// Frames per second of the recording.
    pub fps: u32,
    /// The concept groups of the plans.
    #[serde(with = "group_words::many")]
    pub groups: Vec<ConceptGroup>,
    /// The demos.
    pub demos: Vec<DemoInfo>,
}

/// Why a demo set was refused; every variant names its file.
#[derive(Debug)]
pub enum DemoSetError {
    /// `demos.json` could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// `demos.json` is not a demo index.
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        source: serde_json::Error,
    },
    /// `frames.bin` was refused.
    Frames(FramesError),
    /// The index and the frames do not agree.
    Mismatch {
        /// The index.
        path: PathBuf,
        /// What disagrees.
        what: String,
    },
}

impl core::fmt::Display for DemoSetError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DemoSetError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            DemoSetError::Json { path, source } => write!(f, "{}: {source}", path.display()),
            DemoSetError::Frames(e) => write!(f, "{e}"),
            DemoSetError::Mismatch { path, what } => write!(f, "{}: {what}", path.display()),
        }
    }
}

impl std::error::Error for DemoSetError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DemoSetError::Io { source, .. } => Some(source),
            DemoSetError::Json { source, .. } => Some(source),
            DemoSetError::Frames(e) => Some(e),
            DemoSetError::Mismatch { .. } => None,
        }
    }
}

/// A demo set read back: its index and frames.
#[derive(Debug)]
pub struct DemoSet {
    /// `demos.json`.
    pub index: DemoIndex,
    /// `frames.bin`.
    pub frames: Frames,
}

impl DemoSet {
    /// Reads and checks a set: the index parses, the frames pass their checks, and every
    /// demo's frames lie in the file, one after another, at the index's side.
    pub fn open(dir: &Path) -> Result<DemoSet, DemoSetError> {
        let path = dir.join("demos.json");
        let text = std::fs::read_to_string(&path).map_err(|source| DemoSetError::Io { path: path.clone(), source })?;
        let index: DemoIndex =
            serde_json::from_str(&text).map_err(|source| DemoSetError::Json { path: path.clone(), source })?;
        let frames = Frames::open(&dir.join("frames.bin")).map_err(DemoSetError::Frames)?;
        let mismatch = |what: String| Err(DemoSetError::Mismatch { path: path.clone(), what });
        if frames.side != index.side {
            return mismatch(std::format!("side {}, frames.bin has side {}", index.side, frames.side));
        }
        let mut next = 0;
        for d in &index.demos {
            if d.start != next || d.start.checked_add(d.frames).is_none_or(|end| end > frames.len()) {
                return mismatch(std::format!(
                    "demo {} lists frames {}..{}+{}, expected to start at {next} within {} frames",
                    d.name,
                    d.start,
                    d.start,
                    d.frames,
                    frames.len()
                ));
            }
            if !d.visible.is_empty() && d.visible.len() != d.frames
                || !d.truth_labels.is_empty() && d.truth_labels.len() != d.frames
            {
                return mismatch(std::format!("demo {}: per-frame lists are not {} long", d.name, d.frames));
            }
            next += d.frames;
        }
        if next != frames.len() {
            return mismatch(std::format!("index lists {next} frames, frames.bin holds {}", frames.len()));
        }
        Ok(DemoSet { index, frames })
    }

    /// The demos of one split.
    pub fn split(&self, split: Split) -> impl Iterator<Item = &DemoInfo> {
        self.index.demos.iter().filter(move |d| d.split == split)
    }
}
