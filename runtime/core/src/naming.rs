//! Naming objects from the model's own object heads, and finding the object a
//! description means among them (#26): on a robot there is no object table, so "the
//! purple cup" is resolved against what the heads read from each object's `z`.
//!
//! An object matches a description when, for every attribute the description names,
//! the head's likeliest label is that label. One match is the object; several, or none,
//! are refused with the candidates (each with what the heads read and how sure they
//! are), so that an operator can say which. No allocation.

use core::fmt;

use heapless::Vec as HVec;
use shared::messages::MAX_OBJECTS;
use shared::spec::Z_DIM;
use shared::{Attribute, Attributes, Colour, Material, Shape, Size};

use crate::model::Model;

/// Most labels an object head predicts.
const MAX_LABELS: usize = 16;

/// One object as the model's heads name it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Named {
    /// The object's id (the tracker's).
    pub id: u8,
    /// Each head's likeliest label; `None` where the model has no head for it.
    pub attributes: Attributes,
    /// Each head's probability of its likeliest label, in the order colour, shape, size,
    /// material; NaN where there is no head.
    pub confidence: [f32; 4],
}

impl Named {
    /// An object an external segmenter labelled: its labels, each sure.
    pub fn given(id: u8, attributes: Attributes) -> Named {
        let sure = |known: bool| if known { 1.0 } else { f32::NAN };
        let a = &attributes;
        let confidence =
            [sure(a.colour.is_some()), sure(a.shape.is_some()), sure(a.size.is_some()), sure(a.material.is_some())];
        Named { id, attributes, confidence }
    }

    /// What the heads of `model` read from `z`.
    pub fn read<const S: usize, const G: usize>(model: &Model<S, G>, id: u8, z: &[f32; Z_DIM]) -> Named {
        let mut named = Named {
            id,
            attributes: Attributes { colour: None, shape: None, size: None, material: None },
            confidence: [f32::NAN; 4],
        };
        let mut probs = [0.0f32; MAX_LABELS];
        for k in 0..model.object_heads() {
            let attr = model.object_head(k);
            let n = attr.label_count().min(MAX_LABELS);
            model.object_probs(k, z, &mut probs[..n]);
            let (best, p) = probs[..n]
                .iter()
                .enumerate()
                .fold((0, f32::NEG_INFINITY), |b, (i, &p)| if p > b.1 { (i, p) } else { b });
            let code = best as u8;
            let slot = match attr {
                Attribute::Colour => {
                    named.attributes.colour = Colour::from_code(code);
                    0
                }
                Attribute::Shape => {
                    named.attributes.shape = Shape::from_code(code);
                    1
                }
                Attribute::Size => {
                    named.attributes.size = Size::from_code(code);
                    2
                }
                Attribute::Material => {
                    named.attributes.material = Material::from_code(code);
                    3
                }
            };
            named.confidence[slot] = p;
        }
        named
    }
}

impl fmt::Display for Named {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "object {} (", self.id)?;
        let a = &self.attributes;
        let words = [
            a.colour.map(|c| c.word()),
            a.shape.map(|s| s.word()),
            a.size.map(|s| s.word()),
            a.material.map(|m| m.word()),
        ];
        let mut first = true;
        for (w, p) in words.iter().zip(self.confidence) {
            if let Some(w) = w {
                write!(f, "{}{w} {p:.2}", if first { "" } else { ", " })?;
                first = false;
            }
        }
        write!(f, ")")
    }
}

/// Why a description was not resolved to one object.
#[derive(Clone, Debug, PartialEq)]
pub enum GroundError {
    /// More than one object matches.
    Ambiguous {
        /// The objects that match.
        candidates: HVec<Named, MAX_OBJECTS>,
    },
    /// No object matches.
    Unmatched {
        /// Every object in view.
        candidates: HVec<Named, MAX_OBJECTS>,
    },
}

impl fmt::Display for GroundError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, candidates) = match self {
            GroundError::Ambiguous { candidates } => ("matches more than one object", candidates),
            GroundError::Unmatched { candidates } => ("matches no object in view", candidates),
        };
        write!(f, "the description {what}:")?;
        for c in candidates {
            write!(f, " {c};")?;
        }
        if candidates.is_empty() {
            write!(f, " none in view")?;
        }
        Ok(())
    }
}

impl std::error::Error for GroundError {}

/// The one object of `objects` that `description` matches.
// The refusal carries its candidates by value (a few hundred bytes) rather than boxed:
// the robot side does not allocate, and a refusal is once per request.
#[allow(clippy::result_large_err)]
pub fn ground(description: &Attributes, objects: &[Named]) -> Result<u8, GroundError> {
    let mut matches: HVec<Named, MAX_OBJECTS> = HVec::new();
    for o in objects.iter().filter(|o| description.matches(&o.attributes)) {
        // More than MAX_OBJECTS matches is already ambiguous; the first ones are named.
        let _ = matches.push(*o);
    }
    match matches.len() {
        1 => Ok(matches[0].id),
        0 => Err(GroundError::Unmatched { candidates: objects.iter().take(MAX_OBJECTS).copied().collect() }),
        _ => Err(GroundError::Ambiguous { candidates: matches }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(id: u8, colour: Colour, shape: Shape, p: f32) -> Named {
        Named {
            id,
            attributes: Attributes { colour: Some(colour), shape: Some(shape), size: None, material: None },
            confidence: [p, p, f32::NAN, f32::NAN],
        }
    }

    #[test]
    fn one_match_is_the_object_and_the_others_are_refused_with_the_candidates() {
        let objects = [
            named(3, Colour::Purple, Shape::Cup, 0.9),
            named(5, Colour::Red, Shape::Cube, 0.8),
            named(7, Colour::Red, Shape::Cup, 0.6),
        ];
        let want = |colour, shape| Attributes { colour, shape, size: None, material: None };
        assert_eq!(ground(&want(Some(Colour::Purple), Some(Shape::Cup)), &objects), Ok(3));
        assert_eq!(ground(&want(Some(Colour::Red), Some(Shape::Cube)), &objects), Ok(5));
        let e = ground(&want(Some(Colour::Red), None), &objects).unwrap_err();
        assert!(
            matches!(&e, GroundError::Ambiguous { candidates } if candidates.iter().map(|c| c.id).eq([5, 7])),
            "{e}"
        );
        let text = e.to_string();
        assert!(
            text.contains("more than one")
                && text.contains("object 5 (red 0.80, cube 0.80)")
                && text.contains("object 7"),
            "{text}"
        );
        let e = ground(&want(Some(Colour::Blue), None), &objects).unwrap_err();
        assert!(matches!(&e, GroundError::Unmatched { candidates } if candidates.len() == 3), "{e}");
        assert!(ground(&want(None, None), &[]).unwrap_err().to_string().contains("none in view"));
    }
}
