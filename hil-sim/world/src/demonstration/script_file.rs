//! Demonstration scripts as data: the JSON file `hil-sim demos chained --scripts FILE`
//! reads (format in docs/world.md, "Scripts of your own"), checked field by field, and
//! the typed script ([`DemoSpec`]) that both such a file and the natural generator
//! (`natural.rs`) give the recorder.
//!
//! A malformed file is refused with the field that is wrong, as a path from the file's
//! root (`demos[2].path[0].to: ...`); nothing of a refused file is recorded.

use std::path::Path;

use serde::{Deserialize, Serialize};
use shared::dataset::{Behaviour, SetKind};
use shared::{Colour, ConceptGroup, Material, Relation, Shape, Size};

use crate::demonstration::script::{Motion, Timing};
use crate::geometry::scene::{Domain, Geometry as _, SceneObject};
use crate::sensing::camera::V3;

/// Most objects a scripted demo may hold (a camera frame's object table holds more;
/// this keeps a scene a table top).
pub const MAX_OBJECTS: usize = 6;
/// Most path segments of a scripted demo.
pub const MAX_SEGMENTS: usize = 16;
/// Most frames one segment may take, and most frames of a hold.
pub const MAX_FRAMES: usize = 200;

/// A file of scripts: `{"demos": [...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptFile {
    /// The demonstrations, recorded in this order.
    pub demos: Vec<DemoJson>,
}

/// One demonstration as the file writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoJson {
    /// A chained behaviour: "c-shape", "off-on-off" or "jump-over" (what it is scored as).
    pub behaviour: String,
    /// The objects at the start.
    pub objects: Vec<ObjectJson>,
    /// The id of the object that moves.
    pub mover: u8,
    /// The id of the object the plan is about.
    pub referent: u8,
    /// The mover's path from its start, one segment after another.
    pub path: Vec<SegmentJson>,
    /// How the mover runs along each segment.
    pub timing: TimingJson,
    /// Frames held still before the first segment, between segments and after the last.
    #[serde(default = "default_hold")]
    pub hold: usize,
    /// The designed plan: the relations of the mover to the referent, in the order the
    /// demonstrator was asked to reach them ("behind", "right", "front").
    pub plan: Vec<String>,
    /// Whether something hides the mover for part of the path (reported, not checked).
    #[serde(default)]
    pub occluded: bool,
}

fn default_hold() -> usize {
    5
}

/// An object: `at` is `[x, y]` (resting on the table) or `[x, y, z]` (its centre).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectJson {
    /// Instance id, 1 to 255, unique in the demo.
    pub id: u8,
    /// cube, sphere, cylinder or tray.
    pub shape: String,
    /// small or large.
    pub size: String,
    /// red, blue, green, yellow, gray or purple.
    pub colour: String,
    /// rubber (the default) or metal.
    #[serde(default = "default_material")]
    pub material: String,
    /// Position, world units.
    pub at: Vec<f32>,
}

fn default_material() -> String {
    "rubber".into()
}

/// A path segment to a point (`[x, y]` resting on the table, or `[x, y, z]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SegmentJson {
    /// A straight line.
    Line {
        /// The end point.
        to: Vec<f32>,
    },
    /// A quadratic Bezier arc whose control point is `lift` above the higher end.
    Arc {
        /// The end point.
        to: Vec<f32>,
        /// Height of the control point over the higher end, world units.
        lift: f32,
    },
}

/// The timing law of every segment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TimingJson {
    /// Constant speed, in world units per frame (10 frames a second).
    Constant {
        /// Units per frame.
        speed: f32,
    },
    /// Minimum jerk, each segment in this many frames.
    MinJerk {
        /// Frames per segment.
        frames: usize,
    },
}

/// A checked demonstration script, ready to record (from [`parse`], [`load`] or the
/// natural generator).
#[derive(Clone, Debug, PartialEq)]
pub struct DemoSpec {
    /// What it is scored as.
    pub(crate) behaviour: Behaviour,
    /// The objects at the start.
    pub(crate) objects: Vec<SceneObject>,
    /// Index of the mover in `objects`.
    pub(crate) mover: usize,
    /// Referent id.
    pub(crate) referent: u8,
    /// The path's segments.
    pub(crate) path: Vec<Motion>,
    /// Frames of each segment, in path order (from `timing`).
    pub(crate) frames: Vec<usize>,
    /// The timing law of every segment.
    pub(crate) timing: TimingJson,
    /// Frames held before, between and after the segments.
    pub(crate) hold: usize,
    /// The designed plan Y.
    pub(crate) plan: Vec<Relation>,
    /// Something hides the mover for part of the path.
    pub(crate) occluded: bool,
}

/// A script refused: the field, as a path from the file's root, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptError {
    /// `demos[2].path[0].to`, or the file for a JSON syntax error.
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

impl std::fmt::Display for ScriptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.problem)
    }
}

impl std::error::Error for ScriptError {}

fn refuse(field: impl Into<String>, problem: impl Into<String>) -> ScriptError {
    ScriptError { field: field.into(), problem: problem.into() }
}

fn word<T: Copy>(field: &str, w: &str, from: fn(&str) -> Option<T>, all: &[&str]) -> Result<T, ScriptError> {
    from(w).ok_or_else(|| refuse(field, format!("{w:?} is not one of {}", all.join(", "))))
}

/// Reads and checks a scripts file.
pub fn load(path: &Path) -> Result<Vec<DemoSpec>, ScriptError> {
    let text = std::fs::read_to_string(path).map_err(|e| refuse(path.display().to_string(), e.to_string()))?;
    parse(&text).map_err(|e| if e.field.is_empty() { refuse(path.display().to_string(), e.problem) } else { e })
}

/// Parses and checks a scripts file's text (a JSON error has an empty `field`).
pub fn parse(text: &str) -> Result<Vec<DemoSpec>, ScriptError> {
    let file: ScriptFile = serde_json::from_str(text).map_err(|e| refuse("", e.to_string()))?;
    if file.demos.is_empty() {
        return Err(refuse("demos", "no demonstrations"));
    }
    file.demos.iter().enumerate().map(|(i, d)| check(d, &format!("demos[{i}]"))).collect()
}

fn point(field: &str, v: &[f32], resting: Option<&SceneObject>) -> Result<V3, ScriptError> {
    if v.iter().any(|x| !x.is_finite() || x.abs() > 20.0) {
        return Err(refuse(field, format!("{v:?}: coordinates must be finite and within 20 units")));
    }
    match (v, resting) {
        ([x, y], Some(o)) => Ok(V3::new(*x, *y, Domain::BlocksWorld.table_z() + o.below_centre(Domain::BlocksWorld))),
        ([x, y, z], _) => Ok(V3::new(*x, *y, *z)),
        _ => Err(refuse(field, format!("{v:?}: expected [x, y] (resting on the table) or [x, y, z] (the centre)"))),
    }
}

fn object(o: &ObjectJson, field: &str) -> Result<SceneObject, ScriptError> {
    let shape = word(&format!("{field}.shape"), &o.shape, Shape::from_word, &["cube", "sphere", "cylinder", "tray"])?;
    if matches!(shape, Shape::Cup | Shape::Bowl) {
        return Err(refuse(format!("{field}.shape"), "cups and bowls are robot objects, not BlocksWorld ones"));
    }
    let size = word(&format!("{field}.size"), &o.size, Size::from_word, &["small", "large"])?;
    let colours = ["red", "blue", "green", "yellow", "gray", "purple"];
    let colour = word(&format!("{field}.colour"), &o.colour, Colour::from_word, &colours)?;
    let material = word(&format!("{field}.material"), &o.material, Material::from_word, &["rubber", "metal"])?;
    if o.id == 0 {
        return Err(refuse(format!("{field}.id"), "0 is the background; ids are 1 to 255"));
    }
    let mut s = crate::geometry::scene::placed(Domain::BlocksWorld, o.id, shape, colour, size, material, 0.0, 0.0);
    let at = point(&format!("{field}.at"), &o.at, Some(&s))?;
    s.centre = [at.x, at.y, at.z];
    if s.bottom(Domain::BlocksWorld) < Domain::BlocksWorld.table_z() - 1e-3 {
        return Err(refuse(format!("{field}.at"), format!("{:?}: the object would sink into the table", o.at)));
    }
    Ok(s)
}

fn segment_length(from: V3, m: &Motion) -> f32 {
    match *m {
        Motion::Line(to) | Motion::Turn(to, _) => (to - from).norm(),
        Motion::Arc(to, lift) => {
            let top = from.z.max(to.z) + lift;
            let c = V3::new((from.x + to.x) / 2.0, (from.y + to.y) / 2.0, top);
            (c - from).norm() + (to - c).norm()
        }
    }
}

/// Frames of each segment under `timing`: at constant speed, the segment's length over
/// the speed (at least 2 frames).
pub(crate) fn segment_frames(start: V3, path: &[Motion], timing: TimingJson) -> Vec<usize> {
    let mut at = start;
    path.iter()
        .map(|m| {
            let n = match timing {
                TimingJson::Constant { speed } => ((segment_length(at, m) / speed).ceil() as usize).max(2),
                TimingJson::MinJerk { frames } => frames,
            };
            at = m.end();
            n
        })
        .collect()
}

fn check(d: &DemoJson, field: &str) -> Result<DemoSpec, ScriptError> {
    let f = |name: &str| format!("{field}.{name}");
    let behaviour = Behaviour::from_word(&d.behaviour).filter(|b| b.set() == SetKind::Chained).ok_or_else(|| {
        refuse(f("behaviour"), format!("{:?} is not one of c-shape, off-on-off, jump-over", d.behaviour))
    })?;
    let objects = check_objects(d, field)?;
    let mover = objects
        .iter()
        .position(|o| o.id == d.mover)
        .ok_or_else(|| refuse(f("mover"), format!("no object has id {}", d.mover)))?;
    let referent = objects
        .iter()
        .find(|o| o.id == d.referent)
        .ok_or_else(|| refuse(f("referent"), format!("no object has id {}", d.referent)))?;
    if d.mover == d.referent {
        return Err(refuse(f("referent"), "the referent is the mover"));
    }
    if d.path.is_empty() || d.path.len() > MAX_SEGMENTS {
        return Err(refuse(f("path"), format!("{} segments: a path has 1 to {MAX_SEGMENTS}", d.path.len())));
    }
    let m = &objects[mover];
    let path = check_path(d, m, field)?;
    check_timing(d.timing, field)?;
    let frames = segment_frames(V3::from(m.centre), &path, d.timing);
    if let Some(i) = frames.iter().position(|&n| n > MAX_FRAMES) {
        return Err(refuse(f(&format!("path[{i}]")), format!("takes {} frames, more than {MAX_FRAMES}", frames[i])));
    }
    if d.hold > MAX_FRAMES {
        return Err(refuse(f("hold"), format!("{}: at most {MAX_FRAMES} frames", d.hold)));
    }
    let plan = check_plan(d, m, referent, field)?;
    if plan.is_empty() {
        return Err(refuse(f("plan"), "a designed plan has at least one step"));
    }
    Ok(DemoSpec {
        behaviour,
        objects,
        mover,
        referent: d.referent,
        path,
        frames,
        timing: d.timing,
        hold: d.hold,
        plan,
        occluded: d.occluded,
    })
}

/// The demo's objects, each checked, and no id twice.
fn check_objects(d: &DemoJson, field: &str) -> Result<Vec<SceneObject>, ScriptError> {
    let f = |name: &str| format!("{field}.{name}");
    if d.objects.len() < 2 || d.objects.len() > MAX_OBJECTS {
        return Err(refuse(f("objects"), format!("{} objects: a demo has 2 to {MAX_OBJECTS}", d.objects.len())));
    }
    let objects = d
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| object(o, &f(&format!("objects[{i}]"))))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, o) in objects.iter().enumerate() {
        if objects[..i].iter().any(|p| p.id == o.id) {
            return Err(refuse(f(&format!("objects[{i}].id")), format!("id {} is used twice", o.id)));
        }
    }
    Ok(objects)
}

/// The mover's path, each segment's end and lift checked.
fn check_path(d: &DemoJson, m: &SceneObject, field: &str) -> Result<Vec<Motion>, ScriptError> {
    let f = |name: &str| format!("{field}.{name}");
    d.path
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let at = |to: &[f32]| point(&f(&format!("path[{i}].to")), to, Some(m));
            match s {
                SegmentJson::Line { to } => Ok(Motion::Line(at(to)?)),
                SegmentJson::Arc { to, lift } if lift.is_finite() && (0.0..=10.0).contains(lift) => {
                    Ok(Motion::Arc(at(to)?, *lift))
                }
                SegmentJson::Arc { lift, .. } => {
                    Err(refuse(f(&format!("path[{i}].lift")), format!("{lift}: expected 0 to 10 units")))
                }
            }
        })
        .collect::<Result<Vec<_>, _>>()
}

/// The timing law's speed or frames within what a demonstration can take.
fn check_timing(timing: TimingJson, field: &str) -> Result<(), ScriptError> {
    let f = |name: &str| format!("{field}.{name}");
    match timing {
        TimingJson::Constant { speed } if !(speed.is_finite() && (0.01..=2.0).contains(&speed)) => {
            return Err(refuse(f("timing.speed"), format!("{speed}: expected 0.01 to 2 units per frame")));
        }
        TimingJson::MinJerk { frames } if !(2..=MAX_FRAMES).contains(&frames) => {
            return Err(refuse(f("timing.frames"), format!("{frames}: expected 2 to {MAX_FRAMES}")));
        }
        _ => {}
    }
    Ok(())
}

/// The designed plan: relations whose groups apply to this mover and referent.
fn check_plan(
    d: &DemoJson,
    m: &SceneObject,
    referent: &SceneObject,
    field: &str,
) -> Result<Vec<Relation>, ScriptError> {
    let f = |name: &str| format!("{field}.{name}");
    d.plan
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let field = f(&format!("plan[{i}]"));
            let r =
                Relation::ALL.iter().copied().find(|r| r.name() == w).ok_or_else(|| {
                    refuse(&field, format!("{w:?} is not a relation (left, right, front, behind, ...)"))
                })?;
            let g: ConceptGroup = r.group();
            if !shared::dataset::SetKind::Chained.groups().contains(&g) || !g.applies(m.shape, referent.shape) {
                return Err(refuse(&field, format!("{w:?}: its group {g} says nothing of this mover and referent")));
            }
            Ok(r)
        })
        .collect::<Result<Vec<_>, _>>()
}

impl TimingJson {
    /// The law the player runs.
    pub(crate) fn law(self) -> Timing {
        match self {
            TimingJson::Constant { .. } => Timing::Constant,
            TimingJson::MinJerk { .. } => Timing::MinJerk,
        }
    }
}

/// A spec back as the file writes it (what `--write-scripts` saves), with every
/// position as its centre `[x, y, z]`.
pub fn to_json(spec: &DemoSpec) -> DemoJson {
    let v = |p: V3| vec![p.x, p.y, p.z];
    DemoJson {
        behaviour: spec.behaviour.word().into(),
        objects: spec
            .objects
            .iter()
            .map(|o| ObjectJson {
                id: o.id,
                shape: o.shape.word().into(),
                size: o.size.word().into(),
                colour: o.colour.word().into(),
                material: o.material.word().into(),
                at: o.centre.to_vec(),
            })
            .collect(),
        mover: spec.objects[spec.mover].id,
        referent: spec.referent,
        path: spec
            .path
            .iter()
            .map(|m| match *m {
                Motion::Line(to) | Motion::Turn(to, _) => SegmentJson::Line { to: v(to) },
                Motion::Arc(to, lift) => SegmentJson::Arc { to: v(to), lift },
            })
            .collect(),
        timing: spec.timing,
        hold: spec.hold,
        plan: spec.plan.iter().map(|r| r.name().to_string()).collect(),
        occluded: spec.occluded,
    }
}
