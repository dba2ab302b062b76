//! The on-disk frame format shared by datasets and demo sets (format version 1).
//!
//! `frames.bin` is a 64-byte header followed by fixed-size records, so a reader can
//! map or read it once and index any frame without decoding the others:
//!
//! ```text
//! header: magic b"XNRFRAME" | version u16 | side u16 | max objects u8 | pairs u8 |
//!         groups u8 | kind u8 | frames u32 | record length u32 | seed u64 |
//!         reserved (26 bytes, zero) | CRC-32 of bytes 0..60 (u32)
//! record: rgb (side*side*3 u8) | depth (side*side f32, m) | instance (side*side u8) |
//!         objects u8 | moving bitmask u8 | flags u8 | reserved u8 |
//!         4 objects x 40 bytes | 12 pairs x 9 bytes + 4 reserved | pose 6 x f32 |
//!         12 descriptions x 160 bytes (UTF-8, zero padded) | CRC-32 of the record (u32)
//! object: id, shape, colour, size, material (u8 codes), 3 reserved, centre 3 x f32,
//!         radius f32, yaw f32, facing 3 x f32
//! pair:   target id u8, referent id u8, one relation code per concept group (7 x u8,
//!         0xFF = unknown)
//! ```
//!
//! All numbers little-endian. Per-object masks are the instance image compared with the
//! object's id (exact, and a quarter of the size of four mask planes).

use std::path::{Path, PathBuf};

use shared::messages::{INSTRUCTION_CAPACITY, NONE_CODE};
use shared::{ConceptGroup, Relation, RelationSet};

use crate::renderer::Image;
use crate::scene::SceneObject;

/// The first bytes of `frames.bin`.
pub const MAGIC: [u8; 8] = *b"XNRFRAME";
/// The format version written and read.
pub const VERSION: u16 = 1;
/// Header length.
pub const HEADER_LEN: usize = 64;
/// Most objects a frame records.
pub const MAX_FRAME_OBJECTS: usize = 4;
/// Ordered pairs a frame records.
pub const PAIRS: usize = MAX_FRAME_OBJECTS * (MAX_FRAME_OBJECTS - 1);
const OBJECT_LEN: usize = 40;
const PAIR_LEN: usize = 2 + ConceptGroup::COUNT;
const DESCRIPTION_LEN: usize = INSTRUCTION_CAPACITY;

/// What a frames file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Independent scenes (a dataset).
    Dataset = 1,
    /// Frames of demonstrations (see the set's `demos.json`).
    Demos = 2,
}

/// Why a frames file was refused; every variant names the file.
#[derive(Clone, Debug, PartialEq)]
pub enum FramesError {
    /// Reading or writing failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// Not a frames file.
    BadMagic {
        /// The file.
        path: PathBuf,
    },
    /// Another format version.
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u16,
    },
    /// The header's checksum or fields do not hold.
    BadHeader {
        /// The file.
        path: PathBuf,
    },
    /// Fewer or more bytes than the header declares.
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes the header implies.
        expected: u64,
        /// Bytes present.
        found: u64,
    },
    /// A record's checksum does not match.
    CorruptRecord {
        /// The file.
        path: PathBuf,
        /// The record.
        index: usize,
    },
    /// A record passes its checksum but holds a value this build cannot decode (a
    /// writer bug or a newer vocabulary).
    BadRecord {
        /// The file.
        path: PathBuf,
        /// The record.
        index: usize,
        /// What is wrong ("object 2: shape code 200").
        what: String,
    },
}

impl std::fmt::Display for FramesError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FramesError::Io { path, message } => write!(f, "{}: {message}", path.display()),
            FramesError::BadMagic { path } => write!(f, "{}: not a frames file (bad magic)", path.display()),
            FramesError::UnsupportedVersion { path, found } => {
                write!(f, "{}: format version {found}, this build reads {VERSION}", path.display())
            }
            FramesError::BadHeader { path } => write!(f, "{}: header checksum or fields invalid", path.display()),
            FramesError::Truncated { path, expected, found } => {
                write!(f, "{}: {found} bytes, the header implies {expected} (truncated or extended)", path.display())
            }
            FramesError::CorruptRecord { path, index } => {
                write!(f, "{}: record {index} fails its checksum (corrupt)", path.display())
            }
            FramesError::BadRecord { path, index, what } => {
                write!(f, "{}: record {index}: {what}", path.display())
            }
        }
    }
}

impl std::error::Error for FramesError {}

/// The object count and every object's attribute codes of a raw record decode, so
/// [`Frame::decode`] never has to guess.
fn check_codes(b: &[u8], side: usize) -> Result<(), String> {
    let at = 8 * side * side;
    let count = usize::from(b[at]);
    if count > MAX_FRAME_OBJECTS {
        return Err(format!("{count} objects (at most {MAX_FRAME_OBJECTS})"));
    }
    for k in 0..count {
        let o = &b[at + 4 + k * OBJECT_LEN..at + 4 + (k + 1) * OBJECT_LEN];
        let bad = |what: &str, code: u8| Err(format!("object {k}: {what} code {code}"));
        if shared::Shape::from_code(o[1]).is_none() {
            return bad("shape", o[1]);
        }
        if shared::Colour::from_code(o[2]).is_none() {
            return bad("colour", o[2]);
        }
        if shared::Size::from_code(o[3]).is_none() {
            return bad("size", o[3]);
        }
        if shared::Material::from_code(o[4]).is_none() {
            return bad("material", o[4]);
        }
    }
    Ok(())
}

/// Bytes of one record at a side.
pub const fn record_len(side: usize) -> usize {
    let n = side * side;
    n * 3 + n * 4 + n + 4 + MAX_FRAME_OBJECTS * OBJECT_LEN + PAIRS * PAIR_LEN + 4 + 24 + PAIRS * DESCRIPTION_LEN + 4
}

/// Everything one frame stores.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The rendered image.
    pub image: Image,
    /// The objects (at most [`MAX_FRAME_OBJECTS`]).
    pub objects: Vec<SceneObject>,
    /// Bit k set when object k (table order) moves between this frame and the next.
    pub moving: u8,
    /// Whether the frame's relations are labelled (a robot demo's middle is not).
    pub labelled: bool,
    /// (target, referent, labels) for each ordered pair.
    pub pairs: Vec<(u8, u8, RelationSet)>,
    /// The gripper's 6-DoF pose (x, y, z, roll, pitch, yaw) in `base_link`, if recorded.
    pub pose: [f32; 6],
    /// The sentence for each pair (empty where no label is known).
    pub descriptions: Vec<String>,
}

fn put_f32s(out: &mut Vec<u8>, v: &[f32]) {
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

impl Frame {
    /// Appends this frame's record.
    pub fn encode(&self, side: usize, out: &mut Vec<u8>) {
        assert_eq!((self.image.width, self.image.height), (side, side), "frame side");
        assert!(self.objects.len() <= MAX_FRAME_OBJECTS && self.pairs.len() <= PAIRS);
        let start = out.len();
        out.extend(self.image.rgb.iter().flatten());
        put_f32s(out, &self.image.depth);
        out.extend_from_slice(&self.image.instance);
        out.extend_from_slice(&[self.objects.len() as u8, self.moving, u8::from(self.labelled), 0]);
        for k in 0..MAX_FRAME_OBJECTS {
            match self.objects.get(k) {
                Some(o) => {
                    out.extend_from_slice(&[
                        o.id,
                        o.shape.code(),
                        o.colour.code(),
                        o.size.code(),
                        o.material.code(),
                        0,
                        0,
                        0,
                    ]);
                    put_f32s(out, &o.centre);
                    put_f32s(out, &[o.radius, o.yaw]);
                    put_f32s(out, &o.facing);
                }
                None => out.extend_from_slice(&[0; OBJECT_LEN]),
            }
        }
        for k in 0..PAIRS {
            match self.pairs.get(k) {
                Some((t, r, set)) => {
                    out.extend_from_slice(&[*t, *r]);
                    out.extend(ConceptGroup::ALL.iter().map(|&g| set.get(g).map_or(NONE_CODE, Relation::code)));
                }
                None => out.extend_from_slice(&[0; PAIR_LEN]),
            }
        }
        out.extend_from_slice(&[0; 4]);
        put_f32s(out, &self.pose);
        for k in 0..PAIRS {
            let mut slot = [0u8; DESCRIPTION_LEN];
            if let Some(d) = self.descriptions.get(k) {
                let b = d.as_bytes();
                assert!(b.len() <= DESCRIPTION_LEN, "description longer than its slot: {d}");
                slot[..b.len()].copy_from_slice(b);
            }
            out.extend_from_slice(&slot);
        }
        let crc = shared::artifact::crc32(&out[start..]);
        out.extend_from_slice(&crc.to_le_bytes());
        debug_assert_eq!(out.len() - start, record_len(side));
    }

    /// Decodes a record (its checksum and codes already verified by [`Frames::open`];
    /// the fallbacks below are unreachable for records it accepted).
    pub fn decode(side: usize, b: &[u8]) -> Frame {
        let n = side * side;
        let rgb = b[..3 * n].chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let depth = (0..n).map(|i| f32_at(b, 3 * n + 4 * i)).collect();
        let instance = b[7 * n..8 * n].to_vec();
        let mut at = 8 * n;
        let (count, moving, flags) = (usize::from(b[at]), b[at + 1], b[at + 2]);
        at += 4;
        let mut objects = Vec::new();
        for k in 0..MAX_FRAME_OBJECTS {
            let o = &b[at + k * OBJECT_LEN..at + (k + 1) * OBJECT_LEN];
            if k < count {
                objects.push(SceneObject {
                    id: o[0],
                    shape: shared::Shape::from_code(o[1]).unwrap_or(shared::Shape::Cube),
                    colour: shared::Colour::from_code(o[2]).unwrap_or(shared::Colour::Gray),
                    size: shared::Size::from_code(o[3]).unwrap_or(shared::Size::Large),
                    material: shared::Material::from_code(o[4]).unwrap_or(shared::Material::Rubber),
                    centre: [f32_at(o, 8), f32_at(o, 12), f32_at(o, 16)],
                    radius: f32_at(o, 20),
                    yaw: f32_at(o, 24),
                    facing: [f32_at(o, 28), f32_at(o, 32), f32_at(o, 36)],
                });
            }
        }
        at += MAX_FRAME_OBJECTS * OBJECT_LEN;
        let mut pairs = Vec::new();
        for k in 0..PAIRS {
            let p = &b[at + k * PAIR_LEN..at + (k + 1) * PAIR_LEN];
            if p[0] != 0 {
                let mut set = RelationSet::EMPTY;
                for (g, &code) in ConceptGroup::ALL.iter().zip(&p[2..]) {
                    set.set(*g, Relation::from_code(code).filter(|r| r.group() == *g));
                }
                pairs.push((p[0], p[1], set));
            }
        }
        at += PAIRS * PAIR_LEN + 4;
        let pose = std::array::from_fn(|i| f32_at(b, at + 4 * i));
        at += 24;
        let descriptions = (0..pairs.len())
            .map(|k| {
                let s = &b[at + k * DESCRIPTION_LEN..at + (k + 1) * DESCRIPTION_LEN];
                let end = s.iter().position(|&c| c == 0).unwrap_or(s.len());
                String::from_utf8_lossy(&s[..end]).into_owned()
            })
            .collect();
        Frame {
            image: Image { width: side, height: side, rgb, depth, instance },
            objects,
            moving,
            labelled: flags & 1 != 0,
            pairs,
            pose,
            descriptions,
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

/// Writes a header for `count` records.
pub fn header(side: usize, kind: Kind, count: usize, seed: u64) -> [u8; HEADER_LEN] {
    let mut h = [0u8; HEADER_LEN];
    h[..8].copy_from_slice(&MAGIC);
    h[8..10].copy_from_slice(&VERSION.to_le_bytes());
    h[10..12].copy_from_slice(&(side as u16).to_le_bytes());
    h[12] = MAX_FRAME_OBJECTS as u8;
    h[13] = PAIRS as u8;
    h[14] = ConceptGroup::COUNT as u8;
    h[15] = kind as u8;
    h[16..20].copy_from_slice(&(count as u32).to_le_bytes());
    h[20..24].copy_from_slice(&(record_len(side) as u32).to_le_bytes());
    h[24..32].copy_from_slice(&seed.to_le_bytes());
    let crc = shared::artifact::crc32(&h[..60]);
    h[60..64].copy_from_slice(&crc.to_le_bytes());
    h
}

/// Writes frames to `path` (header, then records).
pub fn write(path: &Path, side: usize, kind: Kind, seed: u64, frames: &[Frame]) -> Result<(), FramesError> {
    let mut out = Vec::with_capacity(HEADER_LEN + frames.len() * record_len(side));
    out.extend_from_slice(&header(side, kind, frames.len(), seed));
    for f in frames {
        f.encode(side, &mut out);
    }
    std::fs::write(path, out).map_err(|e| FramesError::Io { path: path.into(), message: e.to_string() })
}

impl Frames {
    /// Reads and checks a frames file: header, length, every record's checksum.
    pub fn open(path: &Path) -> Result<Frames, FramesError> {
        let bytes = std::fs::read(path).map_err(|e| FramesError::Io { path: path.into(), message: e.to_string() })?;
        Frames::from_bytes(path, bytes)
    }

    /// Checks bytes read from `path`.
    pub fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Frames, FramesError> {
        let p = || path.to_path_buf();
        if bytes.len() < HEADER_LEN {
            if bytes.len() >= 8 && bytes[..8] != MAGIC {
                return Err(FramesError::BadMagic { path: p() });
            }
            return Err(FramesError::Truncated { path: p(), expected: HEADER_LEN as u64, found: bytes.len() as u64 });
        }
        let h = &bytes[..HEADER_LEN];
        if h[..8] != MAGIC {
            return Err(FramesError::BadMagic { path: p() });
        }
        let version = u16::from_le_bytes([h[8], h[9]]);
        if version != VERSION {
            return Err(FramesError::UnsupportedVersion { path: p(), found: version });
        }
        let stored = u32::from_le_bytes([h[60], h[61], h[62], h[63]]);
        if stored != shared::artifact::crc32(&h[..60]) {
            return Err(FramesError::BadHeader { path: p() });
        }
        let side = usize::from(u16::from_le_bytes([h[10], h[11]]));
        let kind = match h[15] {
            1 => Kind::Dataset,
            2 => Kind::Demos,
            _ => return Err(FramesError::BadHeader { path: p() }),
        };
        let count = u32::from_le_bytes([h[16], h[17], h[18], h[19]]) as usize;
        let rlen = u32::from_le_bytes([h[20], h[21], h[22], h[23]]) as usize;
        let fields_ok = rlen == record_len(side)
            && usize::from(h[12]) == MAX_FRAME_OBJECTS
            && usize::from(h[13]) == PAIRS
            && usize::from(h[14]) == ConceptGroup::COUNT;
        if !fields_ok {
            return Err(FramesError::BadHeader { path: p() });
        }
        let expected = (HEADER_LEN + count * rlen) as u64;
        if bytes.len() as u64 != expected {
            return Err(FramesError::Truncated { path: p(), expected, found: bytes.len() as u64 });
        }
        for index in 0..count {
            let r = &bytes[HEADER_LEN + index * rlen..HEADER_LEN + (index + 1) * rlen];
            let stored = u32::from_le_bytes([r[rlen - 4], r[rlen - 3], r[rlen - 2], r[rlen - 1]]);
            if stored != shared::artifact::crc32(&r[..rlen - 4]) {
                return Err(FramesError::CorruptRecord { path: p(), index });
            }
            if let Err(what) = check_codes(r, side) {
                return Err(FramesError::BadRecord { path: p(), index, what });
            }
        }
        let seed = u64::from_le_bytes(h[24..32].try_into().expect("8 bytes"));
        Ok(Frames { path: path.into(), side, kind, seed, bytes, count })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when there are no frames.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The raw record of frame `i` (for zero-copy readers such as the trainer).
    pub fn record(&self, i: usize) -> &[u8] {
        let rlen = record_len(self.side);
        &self.bytes[HEADER_LEN + i * rlen..HEADER_LEN + (i + 1) * rlen]
    }

    /// Frame `i`, decoded.
    pub fn frame(&self, i: usize) -> Frame {
        Frame::decode(self.side, self.record(i))
    }
}
