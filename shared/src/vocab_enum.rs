//! The one macro that declares a closed vocabulary enum, in two forms: a coded
//! vocabulary (the concepts: stable wire codes, canonical words, accepted synonyms) and a
//! file vocabulary (`words`: the demo sets' JSON words, one exact word per variant, which
//! serde and `FromStr` read and write).

/// Declares a `#[repr(u8)]` enum whose variants carry a stable code (used on the wire
/// and in artifacts), a canonical word (used by `Display`) and synonyms the parser
/// accepts. Codes start at 0 and follow declaration order.
macro_rules! vocab_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident = $word:literal $(| $syn:literal)* ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
        #[repr(u8)]
        $vis enum $name {
            $( $(#[$vmeta])* #[doc = concat!("The word \"", $word, "\".")] $variant ),+
        }

        impl $name {
            /// Every variant, in code order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];
            /// Number of variants.
            pub const COUNT: usize = $name::ALL.len();

            /// The stable code of this variant (its index in [`Self::ALL`]).
            pub const fn code(self) -> u8 {
                self as u8
            }

            /// The variant with this code, if any.
            pub fn from_code(code: u8) -> Option<Self> {
                Self::ALL.get(usize::from(code)).copied()
            }

            /// The canonical word for this variant.
            pub const fn word(self) -> &'static str {
                match self { $($name::$variant => $word),+ }
            }

            /// The variant a word names (canonical word or synonym), ASCII case-insensitive.
            pub fn from_word(word: &str) -> Option<Self> {
                $(
                    if word.eq_ignore_ascii_case($word) $(|| word.eq_ignore_ascii_case($syn))* {
                        return Some($name::$variant);
                    }
                )+
                None
            }
        }

        impl core::fmt::Display for $name {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str(self.word())
            }
        }
    };
    (
        words
        $(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $word:literal),+ $(,)? }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum $name { $($(#[$vmeta])* $variant),+ }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The word `demos.json` and the command line use.
            pub const fn word(self) -> &'static str {
                match self { $($name::$variant => $word),+ }
            }

            /// The variant a word names.
            pub fn from_word(word: &str) -> Option<$name> {
                $name::ALL.iter().copied().find(|v| v.word() == word)
            }
        }

        impl core::fmt::Display for $name {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.pad(self.word())
            }
        }

        impl core::str::FromStr for $name {
            type Err = UnknownWord;
            fn from_str(s: &str) -> Result<$name, UnknownWord> {
                $name::from_word(s).ok_or(UnknownWord { kind: stringify!($name), word: s.into() })
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.word())
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<$name, D::Error> {
                let w = String::deserialize(d)?;
                $name::from_word(&w).ok_or_else(|| serde::de::Error::custom(UnknownWord { kind: stringify!($name), word: w }))
            }
        }
    };
}

pub(crate) use vocab_enum;
