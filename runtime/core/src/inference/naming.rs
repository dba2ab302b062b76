//! Naming objects from the model's own object heads, and finding the object a
//! description means among them (#26): on a robot there is no object table, so "the
//! purple cup" is resolved against what the heads read from each object's `z`.
//!
//! Each object keeps every head's distribution, not only its likeliest label, because
//! a description is resolved by how likely each object is to fit it: an object fits
//! with the product of the heads' probabilities of the described labels. "The" says
//! one object fits, so the one meant is the one whose fitting, with the others not
//! fitting, is likeliest; it is taken when that is [`SURE`] of the alternatives and the
//! heads give each described label more than a guess would (one over its label count).
//! A yellow cube the colour head reads as red 0.46, yellow 0.3, beside a purple bowl, is
//! the yellow cube; two
//! objects that fit alike, or none above a guess, are refused with the
//! candidates (each with what the heads read and how sure they are), so that an
//! operator can say which. Masks and labels from an external segmenter are sure, and
//! the rule is then exact matching. No allocation.

use core::fmt;

use heapless::Vec as HVec;
use shared::messages::MAX_OBJECTS;
use shared::spec::Z_DIM;
use shared::{Attribute, Attributes, Colour, Material, Shape, Size};

use crate::inference::model::Model;

/// Most labels an object head predicts.
pub const MAX_LABELS: usize = 8;
const _: () = assert!(
    Colour::COUNT <= MAX_LABELS
        && Shape::COUNT <= MAX_LABELS
        && Size::COUNT <= MAX_LABELS
        && Material::COUNT <= MAX_LABELS
);

/// How sure grounding must be that the object it takes is the one meant (of every
/// object fitting alone). Fixed before any figure was seen: the usual 0.9.
pub const SURE: f32 = 0.9;

/// The attributes in the order of [`Named::confidence`] and [`Named::probabilities`].
const ORDER: [Attribute; 4] = [Attribute::Colour, Attribute::Shape, Attribute::Size, Attribute::Material];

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
    /// Each head's distribution over its labels (by code), in the same order; uniform
    /// where there is no head (nothing is known).
    pub probabilities: [[f32; MAX_LABELS]; 4],
}

impl Named {
    /// An object an external segmenter labelled: its labels, each sure.
    pub fn given(id: u8, attributes: Attributes) -> Named {
        let mut named = Named::unknown(id);
        for (slot, attr) in ORDER.into_iter().enumerate() {
            if let Some(code) = attributes.label_code(attr) {
                named.probabilities[slot] = [0.0; MAX_LABELS];
                named.probabilities[slot][usize::from(code)] = 1.0;
                named.confidence[slot] = 1.0;
            }
        }
        named.attributes = attributes;
        named
    }

    /// An object of which nothing is known.
    fn unknown(id: u8) -> Named {
        let uniform = |attr: Attribute| {
            let n = attr.label_count();
            core::array::from_fn(|i| if i < n { 1.0 / n as f32 } else { 0.0 })
        };
        Named { id, attributes: Attributes::default(), confidence: [f32::NAN; 4], probabilities: ORDER.map(uniform) }
    }

    /// What the heads of `model` read from `z`.
    pub fn read<const S: usize, const G: usize>(model: &Model<S, G>, id: u8, z: &[f32; Z_DIM]) -> Named {
        let mut named = Named::unknown(id);
        for k in 0..model.object_heads() {
            let attr = model.object_head(k);
            let slot = ORDER.iter().position(|&a| a == attr).unwrap_or(0);
            let n = attr.label_count();
            let probs = &mut named.probabilities[slot];
            model.object_probs(k, z, &mut probs[..n]);
            let (best, p) = probs[..n]
                .iter()
                .enumerate()
                .fold((0, f32::NEG_INFINITY), |b, (i, &p)| if p > b.1 { (i, p) } else { b });
            let code = best as u8;
            match attr {
                Attribute::Colour => named.attributes.colour = Colour::from_code(code),
                Attribute::Shape => named.attributes.shape = Shape::from_code(code),
                Attribute::Size => named.attributes.size = Size::from_code(code),
                Attribute::Material => named.attributes.material = Material::from_code(code),
            }
            named.confidence[slot] = p;
        }
        named
    }

    /// How likely this object is to fit `description`: the product, over the attributes
    /// it names, of the probability of the named label.
    pub fn fit(&self, description: &Attributes) -> f32 {
        ORDER
            .into_iter()
            .enumerate()
            .filter_map(|(slot, attr)| description.label_code(attr).map(|c| self.probabilities[slot][usize::from(c)]))
            .product()
    }

    /// Whether every label `description` names is likelier for this object than a guess
    /// (one over the attribute's label count): the heads lean toward the description.
    pub fn plausible(&self, description: &Attributes) -> bool {
        ORDER.into_iter().enumerate().all(|(slot, attr)| {
            description
                .label_code(attr)
                .is_none_or(|c| self.probabilities[slot][usize::from(c)] > 1.0 / attr.label_count() as f32)
        })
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
    /// One object fits better than a guess, but not surely enough to act on.
    Unsure {
        /// That object.
        candidate: Named,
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
            GroundError::Ambiguous { candidates } => ("matches more than one object", candidates.as_slice()),
            GroundError::Unsure { candidate } => {
                ("matches one object too weakly to act on", core::slice::from_ref(candidate))
            }
            GroundError::Unmatched { candidates } => ("matches no object in view", candidates.as_slice()),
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

/// The one object of `objects` that `description` means (see the module doc): of the
/// outcomes "this object fits and no other does", the likeliest, when it is at least
/// [`SURE`] of them all and the object is [`Named::plausible`].
// The refusal carries its candidates by value (a few kilobytes) rather than boxed: the
// robot side does not allocate, and a refusal is once per request.
#[allow(clippy::result_large_err)]
pub fn ground(description: &Attributes, objects: &[Named]) -> Result<u8, GroundError> {
    let objects = &objects[..objects.len().min(MAX_OBJECTS)];
    let mut fit = [0.0f32; MAX_OBJECTS];
    for (f, o) in fit.iter_mut().zip(objects) {
        *f = o.fit(description);
    }
    let fit = &fit[..objects.len()];
    // P(o fits and no other does), for each o.
    let mut alone = [0.0f32; MAX_OBJECTS];
    for (k, a) in alone.iter_mut().enumerate().take(objects.len()) {
        *a = fit[k] * fit.iter().enumerate().filter(|&(j, _)| j != k).map(|(_, f)| 1.0 - f).product::<f32>();
    }
    let alone = &alone[..objects.len()];
    let total: f32 = alone.iter().sum();
    let plausible: HVec<Named, MAX_OBJECTS> = objects.iter().filter(|o| o.plausible(description)).copied().collect();
    let best = (0..objects.len()).fold(0, |b, k| if alone[k] > alone[b] { k } else { b });
    match plausible.len() {
        0 => Err(GroundError::Unmatched { candidates: objects.iter().copied().collect() }),
        _ if total > 0.0 && objects[best].plausible(description) && alone[best] >= SURE * total => Ok(objects[best].id),
        1 => Err(GroundError::Unsure { candidate: plausible[0] }),
        // Several fit alike, or surely (then each excludes the others: `total` is 0).
        _ => Err(GroundError::Ambiguous { candidates: plausible }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An object read as `colour` and `shape`, each with probability `p`, the rest of
    /// each head's mass spread over its other labels.
    fn named(id: u8, colour: Colour, shape: Shape, p: f32) -> Named {
        let spread = |code: u8, n: usize| -> [f32; MAX_LABELS] {
            core::array::from_fn(|i| match i {
                _ if i >= n => 0.0,
                _ if i == usize::from(code) => p,
                _ => (1.0 - p) / (n - 1) as f32,
            })
        };
        let mut o = Named::unknown(id);
        o.attributes = Attributes { colour: Some(colour), shape: Some(shape), size: None, material: None };
        o.confidence = [p, p, f32::NAN, f32::NAN];
        o.probabilities[0] = spread(colour.code(), Colour::COUNT);
        o.probabilities[1] = spread(shape.code(), Shape::COUNT);
        o
    }

    fn want(colour: Option<Colour>, shape: Option<Shape>) -> Attributes {
        Attributes { colour, shape, size: None, material: None }
    }

    #[test]
    fn one_match_is_the_object_and_the_others_are_refused_with_the_candidates() {
        let objects = [
            named(3, Colour::Purple, Shape::Cup, 0.9),
            named(5, Colour::Red, Shape::Cube, 0.8),
            named(7, Colour::Red, Shape::Cup, 0.6),
        ];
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

    #[test]
    fn a_misread_colour_still_singles_out_the_one_object_that_fits() {
        // The colour head reads the yellow cube as red 0.46 (yellow 0.30); the bowl is
        // surely purple. Argmax matching would find no yellow cube.
        let mut cube = named(2, Colour::Red, Shape::Cube, 0.89);
        // red, blue, green, yellow, gray, purple
        cube.probabilities[0] = [0.46, 0.1, 0.04, 0.30, 0.06, 0.04, 0.0, 0.0];
        let bowl = named(1, Colour::Purple, Shape::Bowl, 0.98);
        assert_eq!(ground(&want(Some(Colour::Yellow), Some(Shape::Cube)), &[bowl, cube]), Ok(2));
        // A second cube read the same way makes it ambiguous, with both named.
        let twin = Named { id: 3, ..cube };
        let e = ground(&want(Some(Colour::Yellow), Some(Shape::Cube)), &[bowl, cube, twin]).unwrap_err();
        assert!(matches!(&e, GroundError::Ambiguous { candidates } if candidates.len() == 2), "{e}");
        // Green is below a guess (1/6) for the cube, as for the bowl.
        let e = ground(&want(Some(Colour::Green), Some(Shape::Cube)), &[bowl, cube]).unwrap_err();
        assert!(matches!(&e, GroundError::Unmatched { .. }), "{e}");
    }

    /// An object that fits "the blue cube" with probability `f` (surely a cube).
    fn fits(id: u8, f: f32) -> Named {
        let mut o = named(id, Colour::Blue, Shape::Cube, 1.0);
        o.probabilities[0] = core::array::from_fn(|i| match i {
            1 => f,
            0 => 1.0 - f,
            _ => 0.0,
        });
        o
    }

    #[test]
    fn a_weak_fit_is_taken_only_when_no_rival_could_be_it() {
        let blue_cube = want(Some(Colour::Blue), Some(Shape::Cube));
        // Blue 0.2 is above a guess (1/6); a rival at 0.01 takes 4 % of the outcomes.
        assert!(fits(4, 0.2).plausible(&blue_cube) && !fits(5, 0.15).plausible(&blue_cube));
        assert_eq!(ground(&blue_cube, &[fits(4, 0.2), fits(6, 0.01)]), Ok(4));
        // Four rivals each just under a guess take 74 %: refused, and only the
        // plausible one is named.
        let rivals = [fits(4, 0.2), fits(5, 0.15), fits(6, 0.15), fits(7, 0.15), fits(8, 0.15)];
        let e = ground(&blue_cube, &rivals).unwrap_err();
        assert!(matches!(&e, GroundError::Unsure { candidate } if candidate.id == 4), "{e}");
        assert!(e.to_string().contains("too weakly"), "{e}");
    }

    #[test]
    fn given_labels_are_exact_matching() {
        let red_cube = Attributes { colour: Some(Colour::Red), shape: Some(Shape::Cube), ..Attributes::default() };
        let a = Named::given(1, red_cube);
        let b = Named::given(2, Attributes { colour: Some(Colour::Blue), ..red_cube });
        assert_eq!(ground(&red_cube, &[a, b]), Ok(1));
        let e = ground(&want(None, Some(Shape::Cube)), &[a, b]).unwrap_err();
        assert!(matches!(&e, GroundError::Ambiguous { candidates } if candidates.len() == 2), "{e}");
        assert!(matches!(ground(&want(Some(Colour::Green), None), &[a, b]), Err(GroundError::Unmatched { .. })));
        // An attribute the source did not label cannot be confirmed: refused, as before.
        let big = Attributes { size: Some(Size::Large), ..red_cube };
        assert!(matches!(ground(&big, &[a, b]), Err(GroundError::Unmatched { .. })));
    }
}
