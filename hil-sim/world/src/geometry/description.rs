//! The sentence a user would say for a labelled pair: "the large red metal cube is left
//! of and in front of the small blue rubber sphere". Built as a `shared` instruction, so
//! the parser turns it back into exactly the labels it was made from.

use shared::Mood;
use shared::{Attributes, Instruction, RelationSet, Shape};

use crate::geometry::scene::SceneObject;

/// How a description names an object: every attribute, except a tray, which is just
/// "the gray tray".
pub(crate) fn naming(o: &SceneObject) -> Attributes {
    match o.shape {
        Shape::Tray => Attributes { colour: Some(o.colour), shape: Some(o.shape), ..Default::default() },
        _ => o.attributes(),
    }
}

/// The statement for a pair's labels, or `None` when no group is known.
pub(crate) fn describe(target: &SceneObject, referent: &SceneObject, labels: &RelationSet) -> Option<String> {
    if labels.is_empty() {
        return None;
    }
    let i =
        Instruction { mood: Mood::Statement, target: naming(target), relations: *labels, referent: naming(referent) };
    Some(i.to_string())
}
