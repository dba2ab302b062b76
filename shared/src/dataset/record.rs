//! Borrowing, validating views of `frames.bin`: the header, one record, a whole file.
//! no_std and allocation-free, so any reader (the trainer, a tool, a test) checks the
//! same things in the same order and reads the layout from one place.

use core::fmt;

use super::{
    DESCRIPTION_LEN, HEADER_LEN, Kind, Layout, MAGIC, MAX_FRAME_OBJECTS, OBJECT_LEN, PAIR_LEN, PAIRS, VERSION, f32_at,
    record_len, u32_at,
};
use crate::artifact::crc32;
use crate::attribute::{Attributes, Colour, Material, Shape, Size};
use crate::concept::{ConceptGroup, Relation, RelationSet};

/// The fields of a checked header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    /// Image side in pixels.
    pub side: usize,
    /// Dataset or demos.
    pub kind: Kind,
    /// Number of records.
    pub count: usize,
    /// The seed the file was made with.
    pub seed: u64,
}

/// Why a header or a file's length was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeaderError {
    /// Not a frames file.
    BadMagic,
    /// Another format version.
    UnsupportedVersion(u16),
    /// The header's checksum or fields do not hold.
    BadHeader,
    /// Fewer or more bytes than the header declares.
    Truncated {
        /// Bytes the header implies.
        expected: u64,
        /// Bytes present.
        found: u64,
    },
    /// A record failed its checks.
    Record {
        /// The record.
        index: usize,
        /// What is wrong with it.
        error: RecordError,
    },
}

impl fmt::Display for HeaderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HeaderError::BadMagic => f.write_str("not a frames file (bad magic)"),
            HeaderError::UnsupportedVersion(v) => write!(f, "format version {v}, this build reads {VERSION}"),
            HeaderError::BadHeader => f.write_str("header checksum or fields invalid"),
            HeaderError::Truncated { expected, found } => {
                write!(f, "{found} bytes, the header implies {expected} (truncated or extended)")
            }
            HeaderError::Record { index, error } => write!(f, "record {index}: {error}"),
        }
    }
}

/// Why one record was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordError {
    /// Not [`record_len`] bytes.
    Length {
        /// Bytes the side implies.
        expected: usize,
        /// Bytes given.
        found: usize,
    },
    /// The record's checksum does not match (corrupt).
    Checksum,
    /// More objects than a record holds.
    TooManyObjects(usize),
    /// An object's attribute code this build cannot decode (a writer bug or a newer
    /// vocabulary).
    BadCode {
        /// The object's slot.
        object: usize,
        /// "shape", "colour", "size" or "material".
        attribute: &'static str,
        /// The code found.
        code: u8,
    },
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordError::Length { expected, found } => write!(f, "{found} bytes, a record is {expected}"),
            RecordError::Checksum => f.write_str("fails its checksum (corrupt)"),
            RecordError::TooManyObjects(n) => write!(f, "{n} objects (at most {MAX_FRAME_OBJECTS})"),
            RecordError::BadCode { object, attribute, code } => write!(f, "object {object}: {attribute} code {code}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for HeaderError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            HeaderError::Record { error, .. } => Some(error),
            _ => None,
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RecordError {}

impl Header {
    /// The header's 64 bytes for `count` records.
    pub fn encode(&self) -> [u8; HEADER_LEN] {
        let mut h = [0u8; HEADER_LEN];
        h[..8].copy_from_slice(&MAGIC);
        h[8..10].copy_from_slice(&VERSION.to_le_bytes());
        h[10..12].copy_from_slice(&(self.side as u16).to_le_bytes());
        h[12] = MAX_FRAME_OBJECTS as u8;
        h[13] = PAIRS as u8;
        h[14] = ConceptGroup::COUNT as u8;
        h[15] = self.kind as u8;
        h[16..20].copy_from_slice(&(self.count as u32).to_le_bytes());
        h[20..24].copy_from_slice(&(record_len(self.side) as u32).to_le_bytes());
        h[24..32].copy_from_slice(&self.seed.to_le_bytes());
        let crc = crc32(&h[..60]);
        h[60..64].copy_from_slice(&crc.to_le_bytes());
        h
    }

    /// Checks the first bytes of a file: magic, version, checksum, fields.
    pub fn parse(bytes: &[u8]) -> Result<Header, HeaderError> {
        if bytes.len() < HEADER_LEN {
            if bytes.len() >= 8 && bytes[..8] != MAGIC {
                return Err(HeaderError::BadMagic);
            }
            return Err(HeaderError::Truncated { expected: HEADER_LEN as u64, found: bytes.len() as u64 });
        }
        let h = &bytes[..HEADER_LEN];
        if h[..8] != MAGIC {
            return Err(HeaderError::BadMagic);
        }
        let version = u16::from_le_bytes([h[8], h[9]]);
        if version != VERSION {
            return Err(HeaderError::UnsupportedVersion(version));
        }
        if u32_at(h, 60) != crc32(&h[..60]) {
            return Err(HeaderError::BadHeader);
        }
        let side = usize::from(u16::from_le_bytes([h[10], h[11]]));
        let kind = match h[15] {
            1 => Kind::Dataset,
            2 => Kind::Demos,
            _ => return Err(HeaderError::BadHeader),
        };
        let fields_ok = u32_at(h, 20) as usize == record_len(side)
            && usize::from(h[12]) == MAX_FRAME_OBJECTS
            && usize::from(h[13]) == PAIRS
            && usize::from(h[14]) == ConceptGroup::COUNT;
        if !fields_ok || side == 0 {
            return Err(HeaderError::BadHeader);
        }
        let mut seed = [0u8; 8];
        seed.copy_from_slice(&h[24..32]);
        Ok(Header { side, kind, count: u32_at(h, 16) as usize, seed: u64::from_le_bytes(seed) })
    }
}

/// One object as a record stores it (and as the simulated world holds it).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectRecord {
    /// Instance id (the value of its pixels in the instance image).
    pub id: u8,
    /// Shape.
    pub shape: Shape,
    /// Colour.
    pub colour: Colour,
    /// Size.
    pub size: Size,
    /// Material.
    pub material: Material,
    /// Centre in the domain's frame.
    pub centre: [f32; 3],
    /// Radius (half the footprint's width).
    pub radius: f32,
    /// Rotation about the vertical (rad).
    pub yaw: f32,
    /// A cup's opening direction (unit).
    pub facing: [f32; 3],
}

impl ObjectRecord {
    /// The attributes a description of this object may name.
    pub fn attributes(&self) -> Attributes {
        Attributes {
            colour: Some(self.colour),
            shape: Some(self.shape),
            size: Some(self.size),
            material: Some(self.material),
        }
    }

    /// The 40 bytes of the object's slot.
    pub fn encode(&self) -> [u8; OBJECT_LEN] {
        let mut b = [0u8; OBJECT_LEN];
        b[..5].copy_from_slice(&[
            self.id,
            self.shape.code(),
            self.colour.code(),
            self.size.code(),
            self.material.code(),
        ]);
        let floats = [
            self.centre[0],
            self.centre[1],
            self.centre[2],
            self.radius,
            self.yaw,
            self.facing[0],
            self.facing[1],
            self.facing[2],
        ];
        for (k, x) in floats.iter().enumerate() {
            b[8 + 4 * k..12 + 4 * k].copy_from_slice(&x.to_le_bytes());
        }
        b
    }

    /// Decodes a slot whose codes [`Record::new`] checked.
    fn decode(o: &[u8]) -> Option<ObjectRecord> {
        Some(ObjectRecord {
            id: o[0],
            shape: Shape::from_code(o[1])?,
            colour: Colour::from_code(o[2])?,
            size: Size::from_code(o[3])?,
            material: Material::from_code(o[4])?,
            centre: [f32_at(o, 8), f32_at(o, 12), f32_at(o, 16)],
            radius: f32_at(o, 20),
            yaw: f32_at(o, 24),
            facing: [f32_at(o, 28), f32_at(o, 32), f32_at(o, 36)],
        })
    }

    fn check(o: &[u8], object: usize) -> Result<(), RecordError> {
        let bad = |attribute, code| Err(RecordError::BadCode { object, attribute, code });
        if Shape::from_code(o[1]).is_none() {
            return bad("shape", o[1]);
        }
        if Colour::from_code(o[2]).is_none() {
            return bad("colour", o[2]);
        }
        if Size::from_code(o[3]).is_none() {
            return bad("size", o[3]);
        }
        if Material::from_code(o[4]).is_none() {
            return bad("material", o[4]);
        }
        Ok(())
    }
}

/// One checked record, borrowed: every accessor reads the bytes in place.
#[derive(Clone, Copy, Debug)]
pub struct Record<'a> {
    bytes: &'a [u8],
    layout: Layout,
}

impl<'a> Record<'a> {
    /// Checks one record of a file at `side`: its length, checksum, object count and
    /// every object's attribute codes.
    pub fn new(side: usize, bytes: &'a [u8]) -> Result<Record<'a>, RecordError> {
        let expected = record_len(side);
        if bytes.len() != expected {
            return Err(RecordError::Length { expected, found: bytes.len() });
        }
        let layout = Layout::at(side);
        if u32_at(bytes, layout.crc) != crc32(&bytes[..layout.crc]) {
            return Err(RecordError::Checksum);
        }
        let count = usize::from(bytes[layout.counts]);
        if count > MAX_FRAME_OBJECTS {
            return Err(RecordError::TooManyObjects(count));
        }
        for k in 0..count {
            ObjectRecord::check(&bytes[layout.objects + k * OBJECT_LEN..][..OBJECT_LEN], k)?;
        }
        Ok(Record { bytes, layout })
    }

    /// A record [`Record::new`] already accepted.
    pub(crate) fn trusted(side: usize, bytes: &'a [u8]) -> Record<'a> {
        Record { bytes, layout: Layout::at(side) }
    }

    /// The record's bytes.
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// Pixels per image plane.
    pub fn pixels(&self) -> usize {
        self.layout.n
    }

    /// sRGB colour, 3 bytes per pixel, row-major.
    pub fn rgb(&self) -> &'a [u8] {
        &self.bytes[..self.layout.depth]
    }

    /// Depth of pixel `i` along the optical axis (m).
    pub fn depth(&self, i: usize) -> f32 {
        f32_at(self.bytes, self.layout.depth + 4 * i)
    }

    /// Instance ids, one byte per pixel (0 where no object is).
    pub fn instance(&self) -> &'a [u8] {
        &self.bytes[self.layout.instance..self.layout.counts]
    }

    /// Number of objects.
    pub fn object_count(&self) -> usize {
        usize::from(self.bytes[self.layout.counts])
    }

    /// Bit k set when object k moves between this frame and the next.
    pub fn moving(&self) -> u8 {
        self.bytes[self.layout.counts + 1]
    }

    /// Whether the frame's relations are labelled.
    pub fn labelled(&self) -> bool {
        self.bytes[self.layout.counts + 2] & 1 != 0
    }

    /// Object `k` (table order), if the record has it.
    pub fn object(&self, k: usize) -> Option<ObjectRecord> {
        if k >= self.object_count() {
            return None;
        }
        ObjectRecord::decode(&self.bytes[self.layout.objects + k * OBJECT_LEN..][..OBJECT_LEN])
    }

    /// Every object, in table order.
    pub fn objects(&self) -> impl Iterator<Item = ObjectRecord> + 'a {
        let r = *self;
        (0..r.object_count()).filter_map(move |k| r.object(k))
    }

    /// Pair slot `k`: (target, referent, labels), `None` for an empty slot.
    pub fn pair(&self, k: usize) -> Option<(u8, u8, RelationSet)> {
        let p = self.bytes.get(self.layout.pairs + k * PAIR_LEN..)?.get(..PAIR_LEN)?;
        if k >= PAIRS || p[0] == 0 {
            return None;
        }
        let mut set = RelationSet::EMPTY;
        for (g, &code) in ConceptGroup::ALL.iter().zip(&p[2..]) {
            set.set(*g, Relation::from_code(code).filter(|r| r.group() == *g));
        }
        Some((p[0], p[1], set))
    }

    /// The gripper's pose (x, y, z, roll, pitch, yaw) in `base_link`, zero if none.
    pub fn pose(&self) -> [f32; 6] {
        core::array::from_fn(|i| f32_at(self.bytes, self.layout.pose + 4 * i))
    }

    /// Pair `k`'s sentence, up to its first zero byte (empty where none is known or the
    /// bytes are not UTF-8).
    pub fn description(&self, k: usize) -> &'a str {
        if k >= PAIRS {
            return "";
        }
        let s = &self.bytes[self.layout.descriptions + k * DESCRIPTION_LEN..][..DESCRIPTION_LEN];
        let end = s.iter().position(|&c| c == 0).unwrap_or(s.len());
        core::str::from_utf8(&s[..end]).unwrap_or("")
    }
}

/// A whole `frames.bin`, checked once, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct FramesView<'a> {
    header: Header,
    bytes: &'a [u8],
}

impl<'a> FramesView<'a> {
    /// Checks a file's bytes: header, length, then every record.
    pub fn new(bytes: &'a [u8]) -> Result<FramesView<'a>, HeaderError> {
        let header = Header::parse(bytes)?;
        let rlen = record_len(header.side) as u64;
        let expected = (HEADER_LEN as u64).saturating_add((header.count as u64).saturating_mul(rlen));
        if bytes.len() as u64 != expected {
            return Err(HeaderError::Truncated { expected, found: bytes.len() as u64 });
        }
        let view = FramesView { header, bytes };
        for index in 0..header.count {
            Record::new(header.side, view.raw(index)).map_err(|error| HeaderError::Record { index, error })?;
        }
        Ok(view)
    }

    /// A view [`FramesView::new`] already accepted.
    #[cfg(feature = "std")]
    pub(crate) fn trusted(header: Header, bytes: &'a [u8]) -> FramesView<'a> {
        FramesView { header, bytes }
    }

    /// The header.
    pub fn header(&self) -> Header {
        self.header
    }

    /// Number of records.
    pub fn len(&self) -> usize {
        self.header.count
    }

    /// True when there are no records.
    pub fn is_empty(&self) -> bool {
        self.header.count == 0
    }

    fn raw(&self, i: usize) -> &'a [u8] {
        let rlen = record_len(self.header.side);
        &self.bytes[HEADER_LEN + i * rlen..][..rlen]
    }

    /// Record `i` (checked by [`FramesView::new`]), `None` past the end.
    pub fn record(&self, i: usize) -> Option<Record<'a>> {
        (i < self.header.count).then(|| Record::trusted(self.header.side, self.raw(i)))
    }
}
