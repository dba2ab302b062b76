//! The instruction grammar of the paper, `[target relations referent]`, parsed without
//! a heap: "the yellow cube is left of and in front of the blue cube", "put the red
//! cube on the purple cup", "move the small metal sphere far from and behind the tray".
//!
//! ```text
//! sentence  := statement | command
//! statement := object ("is" | "are") relations object [terminator]
//! command   := verb object relations object [terminator]
//! relations := relation (("and" | "," ["and"]) relation)*
//! object    := ["the" | "a" | "an"] adjective* noun
//! adjective := colour | size | material       (each at most once)
//! noun      := shape | "object" | "thing"
//! ```
//!
//! Words are ASCII-case-insensitive; `,` `.` `!` and `?` are tokens of their own. A
//! relation may be said with several phrases ("to the left of", "on top of", "inside");
//! `Display` writes the canonical phrase of each label, in group order, so a displayed
//! instruction parses back to the same value.

use core::fmt;

use crate::attribute::{Attributes, Colour, Material, Shape, Size};
use crate::concept::{Relation, RelationSet};
use crate::vocab_enum::vocab_enum;

vocab_enum! {
    /// The verb that opens a command.
    pub enum Verb {
        Put = "put",
        Move = "move",
        Place = "place",
        Make = "make",
        Turn = "turn",
        Take = "take",
    }
}

/// Whether the sentence states a relation or asks for one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mood {
    /// "the yellow cube is left of the blue cube".
    Statement,
    /// "put the red cube on the purple cup".
    Command(Verb),
}

/// A parsed instruction: who moves (target), relative to whom (referent), into which
/// relations (at most one label per group).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Instruction {
    /// Statement or command.
    pub mood: Mood,
    /// The object the relations are about.
    pub target: Attributes,
    /// The relations the sentence names; never empty.
    pub relations: RelationSet,
    /// The object the relations are measured from.
    pub referent: Attributes,
}

/// What the parser expected where it found something else.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expected {
    /// An object description (article, adjective or noun).
    Object,
    /// The noun of a description (a shape, "object" or "thing").
    Noun,
    /// "is" or "are" after the target of a statement.
    Copula,
    /// A relation phrase ("left of", "on", ...).
    Relation,
    /// "and", "," or the referent after a relation.
    ConjunctionOrReferent,
    /// The end of the sentence.
    End,
}

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Expected::Object => "an object description",
            Expected::Noun => "a shape noun, \"object\" or \"thing\"",
            Expected::Copula => "\"is\" or \"are\"",
            Expected::Relation => "a relation such as \"left of\" or \"on\"",
            Expected::ConjunctionOrReferent => "\"and\" or the referent",
            Expected::End => "the end of the sentence",
        })
    }
}

/// The class of a parse error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParseErrorKind {
    /// The input holds no words.
    Empty,
    /// A word that does not fit here.
    UnexpectedWord(Expected),
    /// The sentence stopped early.
    UnexpectedEnd(Expected),
    /// Two labels of one concept group ("left of and right of", or one label twice).
    DuplicateGroup {
        /// The label named first.
        existing: Relation,
        /// The label named second.
        refused: Relation,
    },
    /// Two adjectives of one attribute in one description ("red blue cube").
    RepeatedAttribute,
}

/// A parse error, pointing at the offending word by its byte offset in the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParseError<'a> {
    /// What went wrong.
    pub kind: ParseErrorKind,
    /// Byte offset of `word` in the input (the input's length at its end).
    pub offset: usize,
    /// The offending word (empty at the end of input).
    pub word: &'a str,
}

impl fmt::Display for ParseError<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.kind {
            ParseErrorKind::Empty => write!(f, "empty instruction"),
            ParseErrorKind::UnexpectedWord(e) => {
                write!(f, "unexpected word {:?} at byte {}: expected {e}", self.word, self.offset)
            }
            ParseErrorKind::UnexpectedEnd(e) => {
                write!(f, "instruction ends at byte {}: expected {e}", self.offset)
            }
            ParseErrorKind::DuplicateGroup { existing, refused } => write!(
                f,
                "{:?} at byte {} names \"{refused}\" but \"{existing}\" was already given for group {}",
                self.word,
                self.offset,
                existing.group()
            ),
            ParseErrorKind::RepeatedAttribute => {
                write!(f, "{:?} at byte {} repeats an attribute the description already has", self.word, self.offset)
            }
        }
    }
}

impl core::error::Error for ParseError<'_> {}

/// One word of the input and where it starts.
#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    text: &'a str,
    offset: usize,
}

/// Splits on ASCII whitespace; `,` `.` `!` `?` are tokens of their own.
#[derive(Clone)]
struct Lexer<'a> {
    input: &'a str,
    pos: usize,
}

fn is_punct(b: u8) -> bool {
    matches!(b, b',' | b'.' | b'!' | b'?')
}

impl<'a> Iterator for Lexer<'a> {
    type Item = Token<'a>;
    fn next(&mut self) -> Option<Token<'a>> {
        let bytes = self.input.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if self.pos >= bytes.len() {
            return None;
        }
        let start = self.pos;
        if is_punct(bytes[start]) {
            self.pos += 1;
        } else {
            // Splitting only at ASCII bytes keeps every slice on a char boundary.
            while self.pos < bytes.len() && !bytes[self.pos].is_ascii_whitespace() && !is_punct(bytes[self.pos]) {
                self.pos += 1;
            }
        }
        Some(Token { text: &self.input[start..self.pos], offset: start })
    }
}

/// Every phrase the parser accepts for a relation. Longest match wins, so "in front of"
/// beats "in".
const PHRASES: &[(&[&str], Relation)] = &[
    (&["to", "the", "left", "of"], Relation::Left),
    (&["left", "of"], Relation::Left),
    (&["to", "the", "right", "of"], Relation::Right),
    (&["right", "of"], Relation::Right),
    (&["in", "front", "of"], Relation::Front),
    (&["behind"], Relation::Behind),
    (&["below"], Relation::Below),
    (&["under"], Relation::Below),
    (&["beneath"], Relation::Below),
    (&["above"], Relation::Above),
    (&["over"], Relation::Above),
    (&["far", "away", "from"], Relation::Far),
    (&["far", "from"], Relation::Far),
    (&["close", "to"], Relation::Close),
    (&["next", "to"], Relation::Close),
    (&["near"], Relation::Close),
    (&["off", "of"], Relation::Off),
    (&["off"], Relation::Off),
    (&["on", "top", "of"], Relation::On),
    (&["onto"], Relation::On),
    (&["on"], Relation::On),
    (&["out", "of"], Relation::Out),
    (&["outside", "of"], Relation::Out),
    (&["outside"], Relation::Out),
    (&["inside", "of"], Relation::In),
    (&["inside"], Relation::In),
    (&["into"], Relation::In),
    (&["in"], Relation::In),
    (&["not", "facing"], Relation::NotFacing),
    (&["facing"], Relation::Facing),
    (&["to", "face"], Relation::Facing),
    (&["face"], Relation::Facing),
];

const ARTICLES: [&str; 3] = ["the", "a", "an"];
const GENERIC_NOUNS: [&str; 2] = ["object", "thing"];

struct Parser<'a> {
    input: &'a str,
    lexer: Lexer<'a>,
}

impl<'a> Parser<'a> {
    fn peek(&self) -> Option<Token<'a>> {
        self.lexer.clone().next()
    }

    fn bump(&mut self) -> Option<Token<'a>> {
        self.lexer.next()
    }

    fn err_here(&self, expected: Expected) -> ParseError<'a> {
        match self.peek() {
            Some(t) => ParseError { kind: ParseErrorKind::UnexpectedWord(expected), offset: t.offset, word: t.text },
            None => ParseError { kind: ParseErrorKind::UnexpectedEnd(expected), offset: self.input.len(), word: "" },
        }
    }

    fn object(&mut self) -> Result<Attributes, ParseError<'a>> {
        let mut attrs = Attributes::default();
        let mut seen_any = false;
        if let Some(t) = self.peek()
            && ARTICLES.iter().any(|a| a.eq_ignore_ascii_case(t.text))
        {
            self.bump();
            seen_any = true;
        }
        loop {
            let Some(t) = self.peek() else {
                return Err(self.err_here(if seen_any { Expected::Noun } else { Expected::Object }));
            };
            let repeated = ParseError { kind: ParseErrorKind::RepeatedAttribute, offset: t.offset, word: t.text };
            if let Some(c) = Colour::from_word(t.text) {
                if attrs.colour.replace(c).is_some() {
                    return Err(repeated);
                }
            } else if let Some(s) = Size::from_word(t.text) {
                if attrs.size.replace(s).is_some() {
                    return Err(repeated);
                }
            } else if let Some(m) = Material::from_word(t.text) {
                if attrs.material.replace(m).is_some() {
                    return Err(repeated);
                }
            } else if let Some(s) = Shape::from_word(t.text) {
                self.bump();
                attrs.shape = Some(s);
                return Ok(attrs);
            } else if GENERIC_NOUNS.iter().any(|n| n.eq_ignore_ascii_case(t.text)) {
                self.bump();
                return Ok(attrs);
            } else {
                return Err(self.err_here(if seen_any { Expected::Noun } else { Expected::Object }));
            }
            self.bump();
            seen_any = true;
        }
    }

    /// The longest relation phrase at the cursor, consumed.
    fn relation(&mut self) -> Result<(Relation, Token<'a>), ParseError<'a>> {
        let Some(first) = self.peek() else {
            return Err(self.err_here(Expected::Relation));
        };
        let mut best: Option<(usize, Relation)> = None;
        for &(words, rel) in PHRASES {
            let mut lx = self.lexer.clone();
            let matched = words.iter().all(|w| lx.next().is_some_and(|t| t.text.eq_ignore_ascii_case(w)));
            if matched && best.is_none_or(|(n, _)| words.len() > n) {
                best = Some((words.len(), rel));
            }
        }
        let Some((n, rel)) = best else {
            return Err(self.err_here(Expected::Relation));
        };
        for _ in 0..n {
            self.bump();
        }
        Ok((rel, first))
    }

    fn relations(&mut self) -> Result<RelationSet, ParseError<'a>> {
        let mut set = RelationSet::EMPTY;
        loop {
            let (rel, at) = self.relation()?;
            set.insert(rel).map_err(|c| ParseError {
                kind: ParseErrorKind::DuplicateGroup { existing: c.existing, refused: c.refused },
                offset: at.offset,
                word: at.text,
            })?;
            let mut joined = false;
            if self.peek().is_some_and(|t| t.text == ",") {
                self.bump();
                joined = true;
            }
            if self.peek().is_some_and(|t| t.text.eq_ignore_ascii_case("and")) {
                self.bump();
                joined = true;
            }
            if !joined {
                return Ok(set);
            }
        }
    }

    fn end(&mut self) -> Result<(), ParseError<'a>> {
        if self.peek().is_some_and(|t| matches!(t.text, "." | "!" | "?")) {
            self.bump();
        }
        match self.peek() {
            None => Ok(()),
            Some(_) => Err(self.err_here(Expected::End)),
        }
    }
}

impl Instruction {
    /// Parses one sentence. Never allocates; errors point at the offending word.
    pub fn parse(input: &str) -> Result<Instruction, ParseError<'_>> {
        let mut p = Parser { input, lexer: Lexer { input, pos: 0 } };
        let Some(first) = p.peek() else {
            return Err(ParseError { kind: ParseErrorKind::Empty, offset: 0, word: "" });
        };
        let mood = match Verb::from_word(first.text) {
            Some(v) => {
                p.bump();
                Mood::Command(v)
            }
            None => Mood::Statement,
        };
        let target = p.object()?;
        if mood == Mood::Statement {
            match p.peek() {
                Some(t) if t.text.eq_ignore_ascii_case("is") || t.text.eq_ignore_ascii_case("are") => {
                    p.bump();
                }
                _ => return Err(p.err_here(Expected::Copula)),
            }
        }
        let relations = p.relations()?;
        // After a relation the only things that may follow are a conjunction (handled
        // in `relations`) or the referent.
        let referent = p.object().map_err(|e| match e.kind {
            ParseErrorKind::UnexpectedWord(Expected::Object) => {
                ParseError { kind: ParseErrorKind::UnexpectedWord(Expected::ConjunctionOrReferent), ..e }
            }
            _ => e,
        })?;
        p.end()?;
        Ok(Instruction { mood, target, relations, referent })
    }
}

/// Writes a description as "the small red metal cube" (size, colour, material, noun).
struct Description<'a>(&'a Attributes);

impl fmt::Display for Description<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("the")?;
        if let Some(s) = self.0.size {
            write!(f, " {s}")?;
        }
        if let Some(c) = self.0.colour {
            write!(f, " {c}")?;
        }
        if let Some(m) = self.0.material {
            write!(f, " {m}")?;
        }
        match self.0.shape {
            Some(s) => write!(f, " {s}"),
            None => f.write_str(" object"),
        }
    }
}

impl fmt::Display for Instruction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.mood {
            Mood::Statement => write!(f, "{} is", Description(&self.target))?,
            Mood::Command(v) => write!(f, "{v} {}", Description(&self.target))?,
        }
        for (i, r) in self.relations.iter().enumerate() {
            if i > 0 {
                f.write_str(" and")?;
            }
            write!(f, " {r}")?;
        }
        write!(f, " {}", Description(&self.referent))
    }
}
