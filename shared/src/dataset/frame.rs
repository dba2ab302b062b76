//! One frame, owned: what the world renders and records, and what a reader decodes when
//! it wants more than a [`Record`](super::Record)'s borrowed fields.

use std::string::String;
use std::vec;
use std::vec::Vec;

use super::{DESCRIPTION_LEN, MAX_FRAME_OBJECTS, OBJECT_LEN, PAIR_LEN, PAIRS, Record, record_len};
use crate::artifact::crc32;
use crate::concept::{ConceptGroup, Relation, RelationSet};
use crate::messages::NONE_CODE;

use super::ObjectRecord;

/// One camera image, row-major: colour, depth and instance planes.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// sRGB colour.
    pub rgb: Vec<[u8; 3]>,
    /// Depth along the optical axis (m).
    pub depth: Vec<f32>,
    /// Instance id, 0 where no object is.
    pub instance: Vec<u8>,
}

impl Image {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Image {
        let n = width * height;
        Image { width, height, rgb: vec![[0; 3]; n], depth: vec![0.0; n], instance: vec![0; n] }
    }

    /// Pixels of each instance id.
    pub fn pixel_counts(&self) -> [u32; 256] {
        let mut counts = [0u32; 256];
        for &id in &self.instance {
            counts[usize::from(id)] += 1;
        }
        counts
    }
}

/// Everything one frame stores.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The rendered image (square: a record's side).
    pub image: Image,
    /// The objects (at most [`MAX_FRAME_OBJECTS`]).
    pub objects: Vec<ObjectRecord>,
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

/// Why a frame cannot be written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EncodeError {
    /// The image is not `side` x `side`, or its planes are not that long.
    Side {
        /// The file's side.
        side: usize,
    },
    /// More objects or pairs than a record holds.
    TooMany,
    /// A description longer than its slot.
    Description(String),
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            EncodeError::Side { side } => write!(f, "the image is not {side} x {side}"),
            EncodeError::TooMany => {
                write!(f, "more than {MAX_FRAME_OBJECTS} objects or {PAIRS} pairs")
            }
            EncodeError::Description(d) => write!(f, "description longer than {DESCRIPTION_LEN} bytes: {d}"),
        }
    }
}

impl std::error::Error for EncodeError {}

fn put_f32s(out: &mut Vec<u8>, v: &[f32]) {
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

impl Frame {
    /// Appends this frame's record to `out` (nothing on error).
    pub fn encode(&self, side: usize, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let n = side * side;
        let im = &self.image;
        if (im.width, im.height) != (side, side) || im.rgb.len() != n || im.depth.len() != n || im.instance.len() != n {
            return Err(EncodeError::Side { side });
        }
        if self.objects.len() > MAX_FRAME_OBJECTS || self.pairs.len() > PAIRS {
            return Err(EncodeError::TooMany);
        }
        if let Some(d) = self.descriptions.iter().find(|d| d.len() > DESCRIPTION_LEN) {
            return Err(EncodeError::Description(d.clone()));
        }
        let start = out.len();
        out.extend(im.rgb.iter().flatten());
        put_f32s(out, &im.depth);
        out.extend_from_slice(&im.instance);
        out.extend_from_slice(&[self.objects.len() as u8, self.moving, u8::from(self.labelled), 0]);
        for k in 0..MAX_FRAME_OBJECTS {
            out.extend_from_slice(&self.objects.get(k).map_or([0; OBJECT_LEN], ObjectRecord::encode));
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
                slot[..d.len()].copy_from_slice(d.as_bytes());
            }
            out.extend_from_slice(&slot);
        }
        let crc = crc32(&out[start..]);
        out.extend_from_slice(&crc.to_le_bytes());
        debug_assert_eq!(out.len() - start, record_len(side));
        Ok(())
    }

    /// The owned copy of a checked record at `side`.
    pub fn decode(side: usize, r: &Record<'_>) -> Frame {
        let n = side * side;
        let rgb = r.rgb().chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let depth = (0..n).map(|i| r.depth(i)).collect();
        let pairs: Vec<_> = (0..PAIRS).filter_map(|k| r.pair(k)).collect();
        let descriptions = (0..pairs.len()).map(|k| String::from(r.description(k))).collect();
        Frame {
            image: Image { width: side, height: side, rgb, depth, instance: r.instance().to_vec() },
            objects: r.objects().collect(),
            moving: r.moving(),
            labelled: r.labelled(),
            pairs,
            pose: r.pose(),
            descriptions,
        }
    }
}
