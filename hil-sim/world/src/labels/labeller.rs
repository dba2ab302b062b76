//! The relation labeller: for an ordered pair (target j, referent i) and each concept
//! group, the label that holds, or unknown, by the rules of docs/method.md section 3 with
//! thresholds from one TOML file (`config/labels.toml`). It is the one definition of
//! each relation: the training labels and the demonstrations' ground truth are both read
//! with it, so an unknown margin, where the file sets one, applies to both alike.

use crate::error::WorldError;
use crate::geometry::scene::Geometry as _;
use std::path::Path;

use serde::Deserialize;
use shared::{ConceptGroup, Relation, RelationSet, Shape};

use crate::geometry::scene::{Domain, Scene, SceneObject};
use crate::sensing::camera::{Camera, V3};

/// The thresholds of one domain.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thresholds {
    /// left/right, front/behind: offset along the direction must exceed this.
    pub eps: f32,
    /// above/below: vertical offset must exceed this.
    pub eps_vertical: f32,
    /// close/far boundary distance.
    pub close: f32,
    /// Unknown band either side of `close`.
    pub close_band: f32,
    /// Resting contact tolerance.
    pub rest_tolerance: f32,
    /// in: |dx|, |dy| from the container centre below this.
    pub in_half: f32,
    /// out: outside the container footprint by this.
    pub out_margin: f32,
    /// out: raised above resting by this.
    pub raised: f32,
    /// facing: opening within this angle of the direction to the referent (deg).
    pub facing_deg: f32,
    /// not facing: opening beyond this angle (deg).
    pub not_facing_deg: f32,
}

/// The thresholds file: one table per domain.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelConfig {
    /// BlocksWorld.
    pub blocksworld: Thresholds,
    /// Robot tasks.
    pub robot: Thresholds,
}

/// The shipped thresholds.
pub const DEFAULT_LABEL_CONFIG: &str = include_str!("../../config/labels.toml");

impl Default for LabelConfig {
    fn default() -> Self {
        LabelConfig::parse(DEFAULT_LABEL_CONFIG).expect("the shipped thresholds parse")
    }
}

impl LabelConfig {
    /// Parses a thresholds file's text.
    pub fn parse(text: &str) -> Result<LabelConfig, WorldError> {
        toml::from_str(text).map_err(|source| WorldError::Labels { path: None, source })
    }

    /// Reads a thresholds file.
    pub fn load(path: &Path) -> Result<LabelConfig, WorldError> {
        let text = std::fs::read_to_string(path).map_err(WorldError::io(path))?;
        toml::from_str(&text).map_err(|source| WorldError::Labels { path: Some(path.to_path_buf()), source })
    }

    /// The thresholds of a domain.
    pub fn for_domain(&self, domain: Domain) -> &Thresholds {
        match domain {
            Domain::BlocksWorld => &self.blocksworld,
            Domain::Robot => &self.robot,
        }
    }
}

/// Labels pairs of a scene.
#[derive(Clone, Debug)]
pub struct Labeller {
    t: Thresholds,
    domain: Domain,
    right: V3,
    behind: V3,
}

fn directional(offset: f32, eps: f32, negative: Relation, positive: Relation) -> Option<Relation> {
    if offset > eps {
        Some(positive)
    } else if offset < -eps {
        Some(negative)
    } else {
        None
    }
}

impl Labeller {
    /// A labeller for a domain; directions come from the domain's camera.
    pub fn new(config: &LabelConfig, domain: Domain) -> Labeller {
        let camera = Camera::for_domain(domain, 128, 128);
        Labeller {
            t: *config.for_domain(domain),
            domain,
            right: camera.right_on_table(),
            behind: camera.behind_on_table(),
        }
    }

    /// Every group's label for target `j` with respect to referent `i`.
    pub fn label(&self, j: &SceneObject, i: &SceneObject) -> RelationSet {
        let mut set = RelationSet::EMPTY;
        for &g in ConceptGroup::ALL {
            set.set(g, self.group(g, j, i));
        }
        set
    }

    /// All ordered pairs of a scene, (target id, referent id, labels).
    pub fn label_scene(&self, scene: &Scene) -> Vec<(u8, u8, RelationSet)> {
        let mut out = Vec::new();
        for j in &scene.objects {
            for i in &scene.objects {
                if i.id != j.id {
                    out.push((j.id, i.id, self.label(j, i)));
                }
            }
        }
        out
    }

    /// One group's label.
    pub fn group(&self, g: ConceptGroup, j: &SceneObject, i: &SceneObject) -> Option<Relation> {
        if !g.applies(j.shape, i.shape) {
            return None;
        }
        let t = &self.t;
        let d = V3::from(j.centre) - V3::from(i.centre);
        match g {
            ConceptGroup::LeftRight => directional(d.dot(&self.right), t.eps, Relation::Left, Relation::Right),
            ConceptGroup::FrontBehind => directional(d.dot(&self.behind), t.eps, Relation::Front, Relation::Behind),
            ConceptGroup::BelowAbove => directional(d.z, t.eps_vertical, Relation::Below, Relation::Above),
            ConceptGroup::FarClose => {
                let dist = d.norm();
                if dist < t.close - t.close_band {
                    Some(Relation::Close)
                } else if dist > t.close + t.close_band {
                    Some(Relation::Far)
                } else {
                    None
                }
            }
            ConceptGroup::OffOn => self.on_off(j, i, &d),
            ConceptGroup::OutIn => self.in_out(j, i, &d),
            ConceptGroup::Facing => self.facing(j, i, &d),
        }
    }

    /// on/off: between two non-container objects only (a container holds things, it
    /// does not carry them on top; a container as target is never on anything). On
    /// when within the referent's footprint and resting on its top; otherwise off.
    fn on_off(&self, j: &SceneObject, i: &SceneObject, d: &V3) -> Option<Relation> {
        let within = d.x.abs() < i.radius && d.y.abs() < i.radius;
        let surface = i.centre[2] + i.top_above_centre(self.domain);
        let rests = (j.bottom(self.domain) - surface).abs() <= self.t.rest_tolerance;
        Some(if within && rests { Relation::On } else { Relation::Off })
    }

    /// in/out: only with a container as referent (and a non-container target). In when
    /// within `in_half` of its centre and resting in it; out when outside its footprint
    /// by `out_margin` or raised by `raised`; else unknown.
    fn in_out(&self, j: &SceneObject, i: &SceneObject, d: &V3) -> Option<Relation> {
        let t = &self.t;
        let floor = match i.shape {
            Shape::Bowl => i.centre[2] - i.radius,
            _ => i.centre[2] + i.top_above_centre(self.domain),
        };
        let lift = j.bottom(self.domain) - floor;
        let (ax, ay) = (d.x.abs(), d.y.abs());
        let footprint = i.radius;
        let outside =
            if i.shape == Shape::Bowl { (d.x * d.x + d.y * d.y).sqrt() - footprint } else { ax.max(ay) - footprint };
        // A bowl's floor is curved: resting in it means bottom below the rim, close to
        // the floor.
        let rests = match i.shape {
            Shape::Bowl => j.bottom(self.domain) < i.centre[2] && lift >= -t.rest_tolerance,
            _ => lift.abs() <= t.rest_tolerance,
        };
        if ax < t.in_half && ay < t.in_half && rests {
            Some(Relation::In)
        } else if outside > t.out_margin || lift > t.raised + t.rest_tolerance {
            Some(Relation::Out)
        } else {
            None
        }
    }

    /// facing: only for a cup as target. The angle between its opening and the
    /// horizontal direction to the referent.
    fn facing(&self, j: &SceneObject, _i: &SceneObject, d: &V3) -> Option<Relation> {
        let to_ref = -V3::new(d.x, d.y, 0.0);
        if to_ref.norm() < 1e-6 {
            return None;
        }
        let a = V3::from(j.facing).normalize();
        let angle = a.dot(&to_ref.normalize()).clamp(-1.0, 1.0).acos().to_degrees();
        if angle < self.t.facing_deg {
            Some(Relation::Facing)
        } else if angle > self.t.not_facing_deg {
            Some(Relation::NotFacing)
        } else {
            None
        }
    }
}
