//! Object attributes: colour, shape, size and material, and the object-level concepts
//! whose labels the heads on `z` predict.

use crate::vocab_enum::vocab_enum;

vocab_enum! {
    /// Object colour. BlocksWorld uses red, blue, green, yellow and the gray tray; the
    /// robot tasks add purple for the cup and bowl.
    pub enum Colour {
        Red = "red",
        Blue = "blue",
        Green = "green",
        Yellow = "yellow",
        Gray = "gray" | "grey",
        Purple = "purple",
    }
}

vocab_enum! {
    /// Object shape, the noun of a description.
    pub enum Shape {
        Cube = "cube" | "block",
        Sphere = "sphere" | "ball",
        Cylinder = "cylinder",
        Tray = "tray",
        Cup = "cup" | "mug",
        Bowl = "bowl",
    }
}

impl Shape {
    /// A container holds things in it (tray, bowl); it carries nothing on top.
    pub const fn is_container(self) -> bool {
        matches!(self, Shape::Tray | Shape::Bowl)
    }
}

vocab_enum! {
    /// Object size (BlocksWorld: large has radius 0.6, small 0.3).
    pub enum Size {
        Large = "large" | "big",
        Small = "small" | "little",
    }
}

vocab_enum! {
    /// Surface material; metal is rendered with a specular term.
    pub enum Material {
        Rubber = "rubber" | "matte",
        Metal = "metal" | "metallic" | "shiny",
    }
}

vocab_enum! {
    /// An object-level concept, predicted by a head on one dimension of `z`.
    pub enum Attribute {
        Colour = "colour" | "color",
        Shape = "shape",
        Size = "size",
        Material = "material",
    }
}

impl Attribute {
    /// How many labels this attribute's head predicts.
    pub const fn label_count(self) -> usize {
        match self {
            Attribute::Colour => Colour::COUNT,
            Attribute::Shape => Shape::COUNT,
            Attribute::Size => Size::COUNT,
            Attribute::Material => Material::COUNT,
        }
    }
}

/// The attributes of one object as far as they are known. A `None` field is unknown,
/// never a label of its own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Attributes {
    /// Colour, if known.
    pub colour: Option<Colour>,
    /// Shape, if known.
    pub shape: Option<Shape>,
    /// Size, if known.
    pub size: Option<Size>,
    /// Material, if known.
    pub material: Option<Material>,
}

impl Attributes {
    /// The code of the known label of `attribute`, or `None` when it is unknown.
    pub fn label_code(&self, attribute: Attribute) -> Option<u8> {
        match attribute {
            Attribute::Colour => self.colour.map(Colour::code),
            Attribute::Shape => self.shape.map(Shape::code),
            Attribute::Size => self.size.map(Size::code),
            Attribute::Material => self.material.map(Material::code),
        }
    }

    /// True when every attribute known in `self` has the same value in `other`:
    /// "the red cube" matches a large red rubber cube.
    pub fn matches(&self, other: &Attributes) -> bool {
        fn ok<T: PartialEq>(want: Option<T>, have: Option<T>) -> bool {
            want.is_none() || want == have
        }
        ok(self.colour, other.colour)
            && ok(self.shape, other.shape)
            && ok(self.size, other.size)
            && ok(self.material, other.material)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_reject_out_of_range() {
        for &c in Colour::ALL {
            assert_eq!(Colour::from_code(c.code()), Some(c));
        }
        assert_eq!(Colour::from_code(Colour::COUNT as u8), None);
        assert_eq!(Shape::from_code(200), None);
    }

    #[test]
    fn synonyms_and_case() {
        assert_eq!(Colour::from_word("GREY"), Some(Colour::Gray));
        assert_eq!(Shape::from_word("Block"), Some(Shape::Cube));
        assert_eq!(Material::from_word("shiny"), Some(Material::Metal));
        assert_eq!(Size::from_word("huge"), None);
    }

    #[test]
    fn partial_description_matches_full_object() {
        let want = Attributes { colour: Some(Colour::Red), shape: Some(Shape::Cube), ..Default::default() };
        let have = Attributes {
            colour: Some(Colour::Red),
            shape: Some(Shape::Cube),
            size: Some(Size::Large),
            material: Some(Material::Rubber),
        };
        assert!(want.matches(&have));
        assert!(!have.matches(&want));
        let blue = Attributes { colour: Some(Colour::Blue), ..have };
        assert!(!want.matches(&blue));
    }
}
