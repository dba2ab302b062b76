//! The model artifact: what the trainer exports and the runtime loads once.
//!
//! Byte layout (all integers little-endian):
//!
//! ```text
//! offset  size  field
//! 0       8     magic  b"XNRMODEL"
//! 8       2     format version (FORMAT_VERSION)
//! 10      4     payload length P
//! 14      P     payload: `Artifact`, postcard-encoded
//! 14+P    4     CRC-32 of bytes 0 .. 14+P
//! ```
//!
//! Decoding checks, in this order and each with its own error: length, magic, version,
//! declared length, checksum, postcard structure, shapes against the declared spec,
//! finite weights, positive scales. It never panics and borrows the weights in place.

mod checksum;
#[cfg(feature = "std")]
mod decision;
mod error;
mod f32s;
#[cfg(feature = "std")]
mod legacy;
mod model;
#[cfg(feature = "std")]
mod owned;
mod validate;

pub use checksum::crc32;
pub use error::{ArtifactError, Layer, Param, TensorId};
#[cfg(feature = "std")]
pub use f32s::to_le_bytes;
pub use f32s::{F32s, LengthMismatch};
#[cfg(feature = "std")]
pub use legacy::{upgrade, upgrade_v2, upgrade_v3};
pub use model::*;
#[cfg(feature = "std")]
pub use owned::{OwnedArtifact, OwnedLayer, OwnedMetadata, OwnedPose};

/// The first eight bytes of every artifact.
pub const MAGIC: [u8; 8] = *b"XNRMODEL";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u16 = 4;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 14;
/// Bytes after the payload.
pub const TRAILER_LEN: usize = 4;

impl<'a> Artifact<'a> {
    /// Decodes and validates an artifact, borrowing its weights from `bytes`.
    pub fn decode(bytes: &'a [u8]) -> Result<Artifact<'a>, ArtifactError> {
        let body = payload(bytes, FORMAT_VERSION)?;
        let (artifact, rest) = postcard::take_from_bytes::<Artifact<'a>>(body).map_err(ArtifactError::Malformed)?;
        if !rest.is_empty() {
            return Err(ArtifactError::Malformed(postcard::Error::DeserializeBadEncoding));
        }
        artifact.validate()?;
        Ok(artifact)
    }

    /// Validates, then encodes into `buf`; returns the number of bytes written.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, ArtifactError> {
        self.validate()?;
        if buf.len() < HEADER_LEN + TRAILER_LEN {
            return Err(ArtifactError::BufferTooSmall);
        }
        let cap = buf.len() - TRAILER_LEN;
        let payload_len =
            postcard::to_slice(self, &mut buf[HEADER_LEN..cap]).map_err(|_| ArtifactError::BufferTooSmall)?.len();
        Ok(seal(buf, payload_len))
    }

    /// Validates, then encodes into a new vector.
    #[cfg(feature = "std")]
    pub fn encode_to_vec(&self) -> Result<std::vec::Vec<u8>, ArtifactError> {
        self.validate()?;
        let payload = postcard::to_allocvec(self).map_err(|_| ArtifactError::BufferTooSmall)?;
        let mut out = std::vec![0u8; HEADER_LEN + payload.len() + TRAILER_LEN];
        out[HEADER_LEN..HEADER_LEN + payload.len()].copy_from_slice(&payload);
        let n = seal(&mut out, payload.len());
        debug_assert_eq!(n, out.len());
        Ok(out)
    }

    /// Refuses an artifact trained for other shapes than `Spec<SIDE, GROUPS>`.
    pub fn check_spec<const SIDE: usize, const GROUPS: usize>(&self) -> Result<(), ArtifactError> {
        let expected = crate::spec::Spec::<SIDE, GROUPS>::SHAPE;
        if self.shape != expected {
            return Err(ArtifactError::SpecMismatch { expected, found: self.shape });
        }
        Ok(())
    }
}

/// The payload of an artifact of format `version`, after the length, magic, version,
/// declared length and checksum checks (in that order, each with its own error).
fn payload(bytes: &[u8], version: u16) -> Result<&[u8], ArtifactError> {
    let min = HEADER_LEN + TRAILER_LEN;
    if bytes.len() < min {
        // A short prefix of the magic is still worth telling apart from garbage.
        let n = bytes.len().min(MAGIC.len());
        if bytes[..n] != MAGIC[..n] {
            return Err(ArtifactError::BadMagic);
        }
        return Err(ArtifactError::Truncated { needed: min, len: bytes.len() });
    }
    if bytes[..8] != MAGIC {
        return Err(ArtifactError::BadMagic);
    }
    let found = u16::from_le_bytes([bytes[8], bytes[9]]);
    if found != version {
        return Err(ArtifactError::UnsupportedVersion { found, supported: version });
    }
    let payload_len = u32::from_le_bytes([bytes[10], bytes[11], bytes[12], bytes[13]]) as usize;
    let total = HEADER_LEN.saturating_add(payload_len).saturating_add(TRAILER_LEN);
    if bytes.len() < total {
        return Err(ArtifactError::Truncated { needed: total, len: bytes.len() });
    }
    if bytes.len() > total {
        return Err(ArtifactError::TrailingBytes { declared: total, len: bytes.len() });
    }
    let body_end = HEADER_LEN + payload_len;
    let s = &bytes[body_end..];
    let stored = u32::from_le_bytes([s[0], s[1], s[2], s[3]]);
    let computed = crc32(&bytes[..body_end]);
    if stored != computed {
        return Err(ArtifactError::ChecksumMismatch { stored, computed });
    }
    Ok(&bytes[HEADER_LEN..body_end])
}

/// Writes the header and checksum around a payload already at `buf[HEADER_LEN..]`.
fn seal(buf: &mut [u8], payload_len: usize) -> usize {
    buf[..8].copy_from_slice(&MAGIC);
    buf[8..10].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    // The payload length fits in u32: the artifact is a few megabytes, and `decode`
    // reads this field as the bound of everything that follows.
    buf[10..14].copy_from_slice(&(payload_len as u32).to_le_bytes());
    let body_end = HEADER_LEN + payload_len;
    let crc = crc32(&buf[..body_end]);
    buf[body_end..body_end + TRAILER_LEN].copy_from_slice(&crc.to_le_bytes());
    body_end + TRAILER_LEN
}
