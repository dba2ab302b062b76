//! A borrowed run of little-endian `f32`s inside the artifact's bytes: weights are read
//! in place, never copied into a heap buffer by the decoder.

use core::fmt;

/// Little-endian `f32` values, borrowed from an encoded artifact (or from the
/// trainer's export buffer). A trailing partial value makes [`F32s::len`] round down
/// and the artifact's validation report a shape mismatch.
#[derive(Clone, Copy, PartialEq, Eq, Default)]
pub struct F32s<'a>(&'a [u8]);

impl<'a> F32s<'a> {
    /// Wraps little-endian bytes.
    pub const fn from_le_bytes(bytes: &'a [u8]) -> Self {
        F32s(bytes)
    }

    /// The raw bytes.
    pub const fn as_bytes(&self) -> &'a [u8] {
        self.0
    }

    /// Number of whole values.
    pub const fn len(&self) -> usize {
        self.0.len() / 4
    }

    /// True when there are no values.
    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when the bytes hold a whole number of values.
    pub const fn is_whole(&self) -> bool {
        self.0.len().is_multiple_of(4)
    }

    /// Value `i`.
    pub fn get(&self, i: usize) -> Option<f32> {
        let b = self.0.get(4 * i..4 * i + 4)?;
        Some(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// All values in order.
    pub fn iter(&self) -> impl Iterator<Item = f32> + 'a {
        self.0.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    /// Copies the values into `out`, which must have exactly [`F32s::len`] elements.
    pub fn copy_to(&self, out: &mut [f32]) -> Result<(), LengthMismatch> {
        if out.len() != self.len() || !self.is_whole() {
            return Err(LengthMismatch { expected: out.len(), found: self.len() });
        }
        for (o, v) in out.iter_mut().zip(self.iter()) {
            *o = v;
        }
        Ok(())
    }

    /// The index of the first NaN or infinite value, if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.iter().position(|v| !v.is_finite())
    }
}

/// `copy_to` was given a slice of the wrong length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LengthMismatch {
    /// The slice's length.
    pub expected: usize,
    /// The values available.
    pub found: usize,
}

impl fmt::Debug for F32s<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "F32s[{}]", self.len())
    }
}

impl serde::Serialize for F32s<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(self.0)
    }
}

impl<'de: 'a, 'a> serde::Deserialize<'de> for F32s<'a> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = F32s<'de>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("borrowed little-endian f32 bytes")
            }
            fn visit_borrowed_bytes<E: serde::de::Error>(self, v: &'de [u8]) -> Result<Self::Value, E> {
                Ok(F32s(v))
            }
        }
        d.deserialize_bytes(V)
    }
}

/// Little-endian bytes of `values`, for building an artifact on the offline side.
#[cfg(feature = "std")]
pub fn to_le_bytes(values: &[f32]) -> std::vec::Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}
