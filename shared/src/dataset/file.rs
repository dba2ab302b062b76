//! `frames.bin` on disk: read once into memory and checked ([`Frames`]), or written from
//! owned frames ([`write_frames`]). Every error names the file.

use std::path::{Path, PathBuf};
use std::vec::Vec;

use super::frame::EncodeError;
use super::{Frame, FramesView, HEADER_LEN, Header, HeaderError, Kind, Record, record_len};

/// Why a frames file was refused or not written; every variant names the file.
#[derive(Debug)]
pub enum FramesError {
    /// Reading or writing failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The bytes are not a valid frames file.
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: HeaderError,
    },
    /// A frame could not be encoded.
    Encode {
        /// The file.
        path: PathBuf,
        /// The frame.
        index: usize,
        /// What is wrong.
        source: EncodeError,
    },
}

impl FramesError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            FramesError::Io { path, .. } | FramesError::Invalid { path, .. } | FramesError::Encode { path, .. } => path,
        }
    }
}

impl core::fmt::Display for FramesError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FramesError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            FramesError::Invalid { path, source } => write!(f, "{}: {source}", path.display()),
            FramesError::Encode { path, index, source } => write!(f, "{}: frame {index}: {source}", path.display()),
        }
    }
}

impl std::error::Error for FramesError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            FramesError::Io { source, .. } => Some(source),
            FramesError::Invalid { source, .. } => Some(source),
            FramesError::Encode { source, .. } => Some(source),
        }
    }
}

/// A frames file, read once into memory and checked.
#[derive(Clone, Debug)]
pub struct Frames {
    /// Where it was read from.
    pub path: PathBuf,
    /// Image side.
    pub side: usize,
    /// Dataset or demos.
    pub kind: Kind,
    /// The seed it was made with.
    pub seed: u64,
    bytes: Vec<u8>,
    count: usize,
}

impl Frames {
    /// Reads and checks a frames file: header, length, every record.
    pub fn open(path: &Path) -> Result<Frames, FramesError> {
        let bytes = std::fs::read(path).map_err(|source| FramesError::Io { path: path.into(), source })?;
        Frames::from_bytes(path, bytes)
    }

    /// Checks bytes read from `path`.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Frames, FramesError> {
        let h = FramesView::new(&bytes).map_err(|source| FramesError::Invalid { path: path.into(), source })?.header();
        Ok(Frames { path: path.into(), side: h.side, kind: h.kind, seed: h.seed, bytes, count: h.count })
    }

    /// The checked view of the bytes.
    pub fn view(&self) -> FramesView<'_> {
        // The bytes were checked when `self` was made and are never changed.
        FramesView::trusted(
            Header { side: self.side, kind: self.kind, count: self.count, seed: self.seed },
            &self.bytes,
        )
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when there are no frames.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The checked record of frame `i` (panics past the end, like slice indexing).
    pub fn record(&self, i: usize) -> Record<'_> {
        assert!(i < self.count, "frame {i} of {}", self.count);
        let rlen = record_len(self.side);
        let bytes = &self.bytes[HEADER_LEN + i * rlen..][..rlen];
        // Checked at open; checking a record's CRC again on every read would cost an
        // epoch of training its whole input bandwidth once more.
        Record::trusted(self.side, bytes)
    }

    /// Frame `i`, decoded.
    pub fn frame(&self, i: usize) -> Frame {
        Frame::decode(self.side, &self.record(i))
    }
}

/// Writes frames to `path` (header, then records); nothing is written if a frame does
/// not encode.
pub fn write_frames(path: &Path, side: usize, kind: Kind, seed: u64, frames: &[Frame]) -> Result<(), FramesError> {
    let mut out = Vec::with_capacity(HEADER_LEN + frames.len() * record_len(side));
    out.extend_from_slice(&Header { side, kind, count: frames.len(), seed }.encode());
    for (index, f) in frames.iter().enumerate() {
        f.encode(side, &mut out).map_err(|source| FramesError::Encode { path: path.into(), index, source })?;
    }
    std::fs::write(path, out).map_err(|source| FramesError::Io { path: path.into(), source })
}
