//! The macro that declares a closed vocabulary enum: its variants, their stable wire
//! codes, canonical words and accepted synonyms, in one place.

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
}

pub(crate) use vocab_enum;
