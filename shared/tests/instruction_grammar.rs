//! The instruction grammar: accepted sentence forms, rejected ones with their error kind
//! and byte offset, and `Display` round trips.

use shared::{Attributes, Colour, Instruction, Material, Relation, Shape, Size};
use shared::{Expected, Mood, ParseErrorKind, Verb};

fn obj(colour: Option<Colour>, size: Option<Size>, material: Option<Material>, shape: Option<Shape>) -> Attributes {
    Attributes { colour, shape, size, material }
}

fn cs(c: Colour, s: Shape) -> Attributes {
    obj(Some(c), None, None, Some(s))
}

/// (sentence, mood, target, relations, referent)
fn accepted() -> Vec<(&'static str, Mood, Attributes, Vec<Relation>, Attributes)> {
    use Colour::*;
    use Relation::*;
    use Shape::*;
    let st = Mood::Statement;
    vec![
        (
            "the yellow cube is left of and in front of the blue cube",
            st,
            cs(Yellow, Cube),
            vec![Left, Front],
            cs(Blue, Cube),
        ),
        ("put the red cube on the purple cup", Mood::Command(Verb::Put), cs(Red, Cube), vec![On], cs(Purple, Cup)),
        (
            "move the small metal sphere far from and behind the tray",
            Mood::Command(Verb::Move),
            obj(None, Some(Size::Small), Some(Material::Metal), Some(Sphere)),
            vec![Far, Behind],
            obj(None, None, None, Some(Tray)),
        ),
        ("the red sphere is right of the green cylinder", st, cs(Red, Sphere), vec![Right], cs(Green, Cylinder)),
        (
            "the red sphere is to the right of the green cylinder.",
            st,
            cs(Red, Sphere),
            vec![Right],
            cs(Green, Cylinder),
        ),
        ("the blue cube is to the left of the red ball", st, cs(Blue, Cube), vec![Left], cs(Red, Sphere)),
        ("the green cylinder is behind the yellow sphere", st, cs(Green, Cylinder), vec![Behind], cs(Yellow, Sphere)),
        (
            "the large blue cube is above the small red cube",
            st,
            obj(Some(Blue), Some(Size::Large), None, Some(Cube)),
            vec![Above],
            obj(Some(Red), Some(Size::Small), None, Some(Cube)),
        ),
        ("the red cube is below the blue cube", st, cs(Red, Cube), vec![Below], cs(Blue, Cube)),
        ("the red cube is under the blue cube", st, cs(Red, Cube), vec![Below], cs(Blue, Cube)),
        ("the red cube is close to the blue sphere", st, cs(Red, Cube), vec![Close], cs(Blue, Sphere)),
        ("the red cube is near the blue sphere", st, cs(Red, Cube), vec![Close], cs(Blue, Sphere)),
        ("the red cube is next to the blue sphere", st, cs(Red, Cube), vec![Close], cs(Blue, Sphere)),
        ("the red cube is far away from the blue sphere", st, cs(Red, Cube), vec![Far], cs(Blue, Sphere)),
        ("the yellow cube is on top of the green cylinder", st, cs(Yellow, Cube), vec![On], cs(Green, Cylinder)),
        ("the yellow cube is off the green cylinder", st, cs(Yellow, Cube), vec![Off], cs(Green, Cylinder)),
        (
            "take the yellow cube off of the green cylinder",
            Mood::Command(Verb::Take),
            cs(Yellow, Cube),
            vec![Off],
            cs(Green, Cylinder),
        ),
        (
            "the small rubber sphere is in the gray tray",
            st,
            obj(None, Some(Size::Small), Some(Material::Rubber), Some(Sphere)),
            vec![In],
            cs(Gray, Tray),
        ),
        (
            "the small sphere is inside the tray",
            st,
            obj(None, Some(Size::Small), None, Some(Sphere)),
            vec![In],
            obj(None, None, None, Some(Tray)),
        ),
        (
            "put the yellow cube into the purple bowl",
            Mood::Command(Verb::Put),
            cs(Yellow, Cube),
            vec![In],
            cs(Purple, Bowl),
        ),
        ("the blue sphere is out of the grey tray", st, cs(Blue, Sphere), vec![Out], cs(Gray, Tray)),
        ("the blue sphere is outside the tray", st, cs(Blue, Sphere), vec![Out], obj(None, None, None, Some(Tray))),
        ("the blue cup is facing the purple cup", st, cs(Blue, Cup), vec![Facing], cs(Purple, Cup)),
        ("the blue cup is not facing the purple cup", st, cs(Blue, Cup), vec![NotFacing], cs(Purple, Cup)),
        (
            "turn the blue cup to face the purple cup",
            Mood::Command(Verb::Turn),
            cs(Blue, Cup),
            vec![Facing],
            cs(Purple, Cup),
        ),
        (
            "make the blue mug face the purple cup",
            Mood::Command(Verb::Make),
            cs(Blue, Cup),
            vec![Facing],
            cs(Purple, Cup),
        ),
        (
            "place the red block onto the purple cup!",
            Mood::Command(Verb::Place),
            cs(Red, Cube),
            vec![On],
            cs(Purple, Cup),
        ),
        ("The Red Cube IS Left Of The Blue Cube", st, cs(Red, Cube), vec![Left], cs(Blue, Cube)),
        ("a red cube is left of an object", st, cs(Red, Cube), vec![Left], Attributes::default()),
        (
            "the red thing is right of, in front of and above the blue cube",
            st,
            obj(Some(Red), None, None, None),
            vec![Right, Front, Above],
            cs(Blue, Cube),
        ),
        (
            "the red cube is left of, behind, close to, on and out of the tray",
            st,
            cs(Red, Cube),
            vec![Left, Behind, Close, On, Out],
            obj(None, None, None, Some(Tray)),
        ),
        ("  red   cube  is  left of  blue cube  ", st, cs(Red, Cube), vec![Left], cs(Blue, Cube)),
        (
            "the shiny big ball is over the matte little cylinder",
            st,
            obj(None, Some(Size::Large), Some(Material::Metal), Some(Sphere)),
            vec![Above],
            obj(None, Some(Size::Small), Some(Material::Rubber), Some(Cylinder)),
        ),
    ]
}

#[test]
fn accepts_at_least_25_forms_with_the_right_value() {
    let cases = accepted();
    assert!(cases.len() >= 25, "only {} forms", cases.len());
    for (text, mood, target, rels, referent) in cases {
        let i = Instruction::parse(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
        assert_eq!(i.mood, mood, "{text:?}");
        assert_eq!(i.target, target, "{text:?}");
        assert_eq!(i.referent, referent, "{text:?}");
        let mut want = shared::RelationSet::EMPTY;
        for r in rels {
            want.insert(r).unwrap();
        }
        assert_eq!(i.relations, want, "{text:?}");
    }
}

#[test]
fn display_parses_back_to_the_same_value() {
    for (text, ..) in accepted() {
        let i = Instruction::parse(text).unwrap();
        let shown = i.to_string();
        let again = Instruction::parse(&shown).unwrap_or_else(|e| panic!("{shown:?} (from {text:?}): {e}"));
        assert_eq!(again, i, "{text:?} -> {shown:?}");
    }
}

#[test]
fn every_relation_and_attribute_word_round_trips() {
    for r in Relation::ALL {
        for &c in Colour::ALL {
            for &s in Shape::ALL {
                let mut i = Instruction::parse("the red cube is left of the blue cube").unwrap();
                i.relations = Default::default();
                i.relations.insert(r).unwrap();
                i.target.colour = Some(c);
                i.referent.shape = Some(s);
                assert_eq!(Instruction::parse(&i.to_string()).unwrap(), i, "{i}");
            }
        }
    }
}

#[test]
fn rejects_malformed_sentences_with_kind_and_offset() {
    use ParseErrorKind::*;
    let dup = |existing, refused| DuplicateGroup { existing, refused };
    let cases: Vec<(&str, ParseErrorKind, usize, &str)> = vec![
        ("", Empty, 0, ""),
        ("   ", Empty, 0, ""),
        ("the yellow cube is left of and right of the blue cube", dup(Relation::Left, Relation::Right), 31, "right"),
        ("the cube is on and on the tray", dup(Relation::On, Relation::On), 19, "on"),
        ("the purple dog is left of the cube", UnexpectedWord(Expected::Noun), 11, "dog"),
        ("dog is left of the cube", UnexpectedWord(Expected::Object), 0, "dog"),
        ("the red cube left of the blue cube", UnexpectedWord(Expected::Copula), 13, "left"),
        ("the red cube is sideways of the blue cube", UnexpectedWord(Expected::Relation), 16, "sideways"),
        ("the red cube is left of", UnexpectedEnd(Expected::Object), 23, ""),
        ("the red cube is left of the", UnexpectedEnd(Expected::Noun), 27, ""),
        ("the red cube is left of the blue cube please", UnexpectedWord(Expected::End), 38, "please"),
        ("the red blue cube is left of the cube", RepeatedAttribute, 8, "blue"),
        ("the large small cube is left of the cube", RepeatedAttribute, 10, "small"),
        ("put the red cube", UnexpectedEnd(Expected::Relation), 16, ""),
        ("the red cube is left of and the blue cube", UnexpectedWord(Expected::Relation), 28, "the"),
        ("the red cube is left of blue the cube", UnexpectedWord(Expected::Noun), 29, "the"),
        ("the red cube is left of gently the cube", UnexpectedWord(Expected::ConjunctionOrReferent), 24, "gently"),
        ("the red cube is. left of the cube", UnexpectedWord(Expected::Relation), 15, "."),
    ];
    assert!(cases.len() >= 12);
    for (text, kind, offset, word) in cases {
        let e = Instruction::parse(text).expect_err(text);
        assert_eq!((e.kind, e.offset, e.word), (kind, offset, word), "{text:?}: {e}");
        assert_eq!(&text[e.offset..e.offset + e.word.len()], e.word, "offset points at the word");
        let msg = e.to_string();
        assert!(kind == Empty || msg.contains(&e.offset.to_string()), "message {msg:?} names the offset");
    }
}

#[test]
fn non_ascii_input_is_an_error_not_a_panic() {
    let e = Instruction::parse("the red cube is left of the bleu cubé").unwrap_err();
    assert_eq!(e.kind, ParseErrorKind::UnexpectedWord(Expected::Noun));
    assert_eq!(e.word, "bleu");
    let e = Instruction::parse("the red cube is left of the blue cubé").unwrap_err();
    assert_eq!(e.word, "cubé");
}
