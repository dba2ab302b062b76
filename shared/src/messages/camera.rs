//! The camera frame: RGB, depth in metres, the instance-id image and the table of the
//! objects in view, at a resolution fixed by const generics.

use core::fmt;

use super::{BACKGROUND_ID, MAX_OBJECTS, Message, MessageError, NONE_CODE, Stamp};
use crate::attribute::{Attributes, Colour, Material, Shape, Size};

/// Pinhole intrinsics in pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Intrinsics {
    /// Focal length along x.
    pub fx: f32,
    /// Focal length along y.
    pub fy: f32,
    /// Principal point x.
    pub cx: f32,
    /// Principal point y.
    pub cy: f32,
}

/// One object in view: its instance id and attribute codes ([`NONE_CODE`] = unknown).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C)]
pub struct ObjectEntry {
    /// Instance id, 1..=254, as in the instance image.
    pub id: u8,
    /// `Colour` code.
    pub colour: u8,
    /// `Shape` code.
    pub shape: u8,
    /// `Size` code.
    pub size: u8,
    /// `Material` code.
    pub material: u8,
    _reserved: [u8; 3],
}

impl ObjectEntry {
    /// An entry with the given id and attributes.
    pub fn new(id: u8, a: &Attributes) -> ObjectEntry {
        ObjectEntry {
            id,
            colour: a.colour.map_or(NONE_CODE, Colour::code),
            shape: a.shape.map_or(NONE_CODE, Shape::code),
            size: a.size.map_or(NONE_CODE, Size::code),
            material: a.material.map_or(NONE_CODE, Material::code),
            _reserved: [0; 3],
        }
    }

    /// The attributes, or `None` if a code is out of range.
    pub fn attributes(&self) -> Option<Attributes> {
        fn decode<T>(code: u8, f: fn(u8) -> Option<T>) -> Option<Option<T>> {
            if code == NONE_CODE { Some(None) } else { f(code).map(Some) }
        }
        Some(Attributes {
            colour: decode(self.colour, Colour::from_code)?,
            shape: decode(self.shape, Shape::from_code)?,
            size: decode(self.size, Size::from_code)?,
            material: decode(self.material, Material::from_code)?,
        })
    }
}

const EMPTY_ENTRY: ObjectEntry =
    ObjectEntry { id: 0, colour: NONE_CODE, shape: NONE_CODE, size: NONE_CODE, material: NONE_CODE, _reserved: [0; 3] };

/// The objects in view; the first `count` entries are used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C)]
pub struct ObjectTable {
    /// Entries in use.
    pub count: u8,
    _reserved: [u8; 7],
    /// The entries.
    pub entries: [ObjectEntry; MAX_OBJECTS],
}

impl Default for ObjectTable {
    fn default() -> Self {
        ObjectTable { count: 0, _reserved: [0; 7], entries: [EMPTY_ENTRY; MAX_OBJECTS] }
    }
}

impl ObjectTable {
    /// Appends an entry; `Err` when the table is full.
    pub fn push(&mut self, entry: ObjectEntry) -> Result<(), MessageError> {
        let n = usize::from(self.count);
        if n >= MAX_OBJECTS {
            return Err(MessageError::CountExceeded { field: "objects.count", count: n + 1, capacity: MAX_OBJECTS });
        }
        self.entries[n] = entry;
        self.count += 1;
        Ok(())
    }

    /// The entries in use (all of them if `count` is corrupt; `validate` refuses that).
    pub fn as_slice(&self) -> &[ObjectEntry] {
        &self.entries[..usize::from(self.count).min(MAX_OBJECTS)]
    }

    /// The index of the entry with this id.
    pub fn index_of(&self, id: u8) -> Option<usize> {
        self.as_slice().iter().position(|e| e.id == id)
    }
}

/// One RGB-D frame with instance masks, `W` x `H` pixels, row-major.
#[derive(Clone, PartialEq)]
#[repr(C)]
pub struct CameraFrame<const W: usize, const H: usize> {
    /// Sequence and capture time.
    pub stamp: Stamp,
    /// Camera intrinsics.
    pub intrinsics: Intrinsics,
    /// The objects in view.
    pub objects: ObjectTable,
    /// Depth along the optical axis in metres, finite and >= 0.
    pub depth: [[f32; W]; H],
    /// sRGB colour.
    pub rgb: [[[u8; 3]; W]; H],
    /// Instance id per pixel, [`BACKGROUND_ID`] where no object is.
    pub instance: [[u8; W]; H],
}

/// The paper's resolution.
pub type Frame128 = CameraFrame<128, 128>;
/// The cpu profile's resolution.
pub type Frame64 = CameraFrame<64, 64>;

impl<const W: usize, const H: usize> CameraFrame<W, H> {
    /// Image width.
    pub const WIDTH: usize = W;
    /// Image height.
    pub const HEIGHT: usize = H;

    /// An all-zero frame (no objects, zero depth).
    pub fn zeroed() -> Self {
        CameraFrame {
            stamp: Stamp::default(),
            intrinsics: Intrinsics::default(),
            objects: ObjectTable::default(),
            depth: [[0.0; W]; H],
            rgb: [[[0; 3]; W]; H],
            instance: [[BACKGROUND_ID; W]; H],
        }
    }

    /// Writes an all-zero frame in place, for buffers too large to build on the stack
    /// (a loaned shared-memory sample, a boxed frame).
    pub fn reset(&mut self) {
        self.stamp = Stamp::default();
        self.intrinsics = Intrinsics::default();
        self.objects = ObjectTable::default();
        for row in self.depth.iter_mut() {
            row.fill(0.0);
        }
        for row in self.rgb.iter_mut() {
            row.fill([0; 3]);
        }
        for row in self.instance.iter_mut() {
            row.fill(BACKGROUND_ID);
        }
    }
}

impl<const W: usize, const H: usize> Message for CameraFrame<W, H> {
    fn stamp(&self) -> Stamp {
        self.stamp
    }

    fn validate(&self, previous: Option<Stamp>) -> Result<(), MessageError> {
        self.stamp.check_after(previous)?;
        let k = &self.intrinsics;
        for (index, v) in [k.fx, k.fy, k.cx, k.cy].into_iter().enumerate() {
            if !v.is_finite() {
                return Err(MessageError::NonFinite { field: "intrinsics", index });
            }
        }
        if k.fx <= 0.0 || k.fy <= 0.0 {
            return Err(MessageError::OutOfRange { field: "intrinsics", index: usize::from(k.fx > 0.0) });
        }
        let n = usize::from(self.objects.count);
        if n > MAX_OBJECTS {
            return Err(MessageError::CountExceeded { field: "objects.count", count: n, capacity: MAX_OBJECTS });
        }
        // Which ids the table lists, for the per-pixel check.
        let mut listed = [false; 256];
        for (i, e) in self.objects.as_slice().iter().enumerate() {
            if e.id == BACKGROUND_ID || e.id == NONE_CODE {
                return Err(MessageError::OutOfRange { field: "objects.id", index: i });
            }
            if listed[usize::from(e.id)] {
                return Err(MessageError::DuplicateObjectId { id: e.id });
            }
            listed[usize::from(e.id)] = true;
            if e.attributes().is_none() {
                return Err(MessageError::OutOfRange { field: "objects.attributes", index: i });
            }
        }
        for (index, &d) in self.depth.iter().flatten().enumerate() {
            if !d.is_finite() {
                return Err(MessageError::NonFinite { field: "depth", index });
            }
            if d < 0.0 {
                return Err(MessageError::OutOfRange { field: "depth", index });
            }
        }
        let mut pixels = [0u32; 256];
        for (pixel, &id) in self.instance.iter().flatten().enumerate() {
            if id != BACKGROUND_ID && !listed[usize::from(id)] {
                return Err(MessageError::UnknownObjectId { id, pixel });
            }
            pixels[usize::from(id)] += 1;
        }
        for e in self.objects.as_slice() {
            if pixels[usize::from(e.id)] == 0 {
                return Err(MessageError::EmptyMask { id: e.id });
            }
        }
        Ok(())
    }
}

impl<const W: usize, const H: usize> fmt::Debug for CameraFrame<W, H> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CameraFrame")
            .field("size", &(W, H))
            .field("stamp", &self.stamp)
            .field("intrinsics", &self.intrinsics)
            .field("objects", &self.objects.as_slice())
            .finish_non_exhaustive()
    }
}
