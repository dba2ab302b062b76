//! Training data: hil-sim's `frames.bin` (a BlocksWorld dataset or the robot demo set),
//! read once into memory and indexed; each step's batch is built straight from the
//! stored records into reused buffers, so an epoch copies nothing but its batches.
//!
//! An object's input is exactly what the runtime builds from a camera frame (see
//! `runtime_core::input`): RGB / 255 and depth / the frame's largest depth, both times the
//! object's mask, then the mask; here channel-major (NCHW) for burn.

use std::path::{Path, PathBuf};

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use shared::dataset::DemoSet;
use shared::dataset::{DemoSetError, Frame, Frames, FramesError, Kind, Record, Split};
use shared::spec::{CHANNELS, MAX_GROUPS, MAX_OBJECT_HEADS};
use shared::{Attribute, BLOCKSWORLD_GROUPS, ConceptGroup, ROBOT_GROUPS};

/// A label that is not known (skipped by the classification losses).
pub(crate) const UNKNOWN: i8 = -1;
/// Label code of a pair a group does not apply to (K's fit and accuracy skip it; the
/// losses see it as [`UNKNOWN`]).
pub(crate) const NOT_APPLICABLE: i8 = -2;

/// The attributes the object heads predict, in head order (`z[0]`, `z[1]`, `z[2]`).
pub(crate) const OBJECT_HEADS: [Attribute; 3] = [Attribute::Colour, Attribute::Shape, Attribute::Size];

/// Why a dataset could not be read.
#[derive(Debug)]
pub enum DataError {
    /// The frames could not be read or failed their checks.
    Frames(FramesError),
    /// The demo set could not be read or failed its checks.
    DemoSet(DemoSetError),
    /// A demo frames file without its `demos.json`.
    NoIndex(PathBuf),
    /// The data holds no labelled or no usable frames.
    Empty(PathBuf),
    /// The data's image side is not the one the profile trains at.
    Side {
        /// The dataset.
        path: PathBuf,
        /// Its side.
        found: usize,
        /// The profile's.
        expected: usize,
    },
}

impl std::fmt::Display for DataError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DataError::Frames(e) => write!(f, "{e}"),
            DataError::DemoSet(e) => write!(f, "{e}"),
            DataError::NoIndex(dir) => write!(f, "{}: a demo frames file without demos.json", dir.display()),
            DataError::Empty(p) => write!(f, "{}: no usable frames", p.display()),
            DataError::Side { path, found, expected } => write!(
                f,
                "{}: images are {found} x {found}, the profile trains at {expected} x {expected} \
                 (make the data with `hil-sim dataset blocksworld --side {expected}` or pick another profile)",
                path.display()
            ),
        }
    }
}

impl std::error::Error for DataError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DataError::Frames(e) => Some(e),
            DataError::DemoSet(e) => Some(e),
            _ => None,
        }
    }
}

/// One object in one frame.
#[derive(Clone, Copy, Debug)]
pub struct ObjectEntry {
    /// Instance id in the frame.
    pub id: u8,
    /// Label code per object head, `UNKNOWN` if not known.
    pub labels: [i8; MAX_OBJECT_HEADS],
}

/// One ordered pair of one frame.
#[derive(Clone, Copy, Debug)]
pub struct PairEntry {
    /// Index of the target within the frame's objects.
    pub target: u8,
    /// Index of the referent within the frame's objects.
    pub referent: u8,
    /// Label index (0 or 1) per model group, `UNKNOWN` if not known.
    pub labels: [i8; MAX_GROUPS],
    /// Per model group: whether K takes the pair into its fit: the group applies to the
    /// pair's shapes (`ConceptGroup::applies`) and the frame was labelled. An
    /// unlabelled frame (a robot demo's middle) says nothing about whether a relation
    /// is decided, so it must not feed K's unknown component: on the robot model it
    /// made that component half of K's weight and 12 units wide, and a cup turned to
    /// face the other read as unknown.
    pub applies: [bool; MAX_GROUPS],
}

/// One frame: its objects (with visible masks) and pairs.
#[derive(Clone, Debug)]
pub struct FrameEntry {
    /// Record index in `frames.bin`.
    pub record: usize,
    /// Scene (BlocksWorld) or demo (robot) it belongs to: the unit of the split.
    pub scene: usize,
    /// The objects that are visible.
    pub objects: Vec<ObjectEntry>,
    /// The ordered pairs between visible objects.
    pub pairs: Vec<PairEntry>,
}

/// A dataset in memory.
pub struct Dataset {
    /// Where it came from.
    pub path: PathBuf,
    /// The frames file.
    pub frames: Frames,
    /// The concept groups of `c`, in order.
    pub groups: Vec<ConceptGroup>,
    /// Usable frames.
    pub entries: Vec<FrameEntry>,
    /// Number of scenes (split units).
    pub scenes: usize,
    /// Identifier stored in the artifact: directory name, kind and content checksum.
    pub id: String,
}

impl Dataset {
    /// Opens a BlocksWorld dataset directory (`frames.bin`) or a robot demo set
    /// (`frames.bin` + `demos.json`, training demos only).
    pub fn open(dir: &Path) -> Result<Dataset, DataError> {
        let (frames, groups, ranges) = if dir.join("demos.json").exists() {
            let set = DemoSet::open(dir).map_err(DataError::DemoSet)?;
            let ranges: Vec<(usize, usize)> =
                set.index.demos.iter().filter(|d| d.split == Split::Train).map(|d| (d.start, d.frames)).collect();
            let groups = if set.index.kind == shared::dataset::SetKind::Robot {
                ROBOT_GROUPS.to_vec()
            } else {
                BLOCKSWORLD_GROUPS.to_vec()
            };
            (set.frames, groups, ranges)
        } else {
            let frames = Frames::open(&dir.join("frames.bin")).map_err(DataError::Frames)?;
            if frames.kind != Kind::Dataset {
                return Err(DataError::NoIndex(dir.to_path_buf()));
            }
            let ranges = (0..frames.len()).map(|i| (i, 1)).collect();
            (frames, BLOCKSWORLD_GROUPS.to_vec(), ranges)
        };
        let mut entries = Vec::new();
        for (scene, &(start, len)) in ranges.iter().enumerate() {
            for record in start..start + len {
                if let Some(e) = entry_of(&frames.frame(record), record, scene, &groups) {
                    entries.push(e);
                }
            }
        }
        if entries.is_empty() {
            return Err(DataError::Empty(dir.to_path_buf()));
        }
        let mut crc = 0u32;
        for e in entries.iter().take(64) {
            crc ^= shared::artifact::crc32(frames.record(e.record).bytes()).rotate_left(e.record as u32 % 32);
        }
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let id = format!("{name}:{}frames:{crc:08x}", entries.len());
        Ok(Dataset { path: dir.to_path_buf(), frames, groups, entries, scenes: ranges.len(), id })
    }

    /// Per group: how many pairs of `frames` carry label 0 and label 1.
    pub fn label_counts(&self, frames: &[usize]) -> Vec<[usize; 2]> {
        let mut n = vec![[0usize; 2]; self.groups.len()];
        for &f in frames {
            for p in &self.entries[f].pairs {
                for (g, c) in n.iter_mut().enumerate() {
                    if p.labels[g] >= 0 {
                        c[p.labels[g] as usize] += 1;
                    }
                }
            }
        }
        n
    }

    /// Image side.
    pub fn side(&self) -> usize {
        self.frames.side
    }

    /// Fails unless the images are `side` x `side`.
    pub fn require_side(&self, side: usize) -> Result<(), DataError> {
        if self.side() == side {
            Ok(())
        } else {
            Err(DataError::Side { path: self.path.clone(), found: self.side(), expected: side })
        }
    }

    /// Splits the frames by scene: a seeded 80/20 permutation of scene indices; returns
    /// (training, validation) frame indices into [`Dataset::entries`].
    pub fn split(&self, seed: u64) -> (Vec<usize>, Vec<usize>) {
        let mut scenes: Vec<usize> = (0..self.scenes).collect();
        shuffle(&mut scenes, seed ^ 0x5151_7A11);
        let n_val = (self.scenes / 5).max(1).min(self.scenes.saturating_sub(1));
        let mut is_val = vec![false; self.scenes];
        for &s in &scenes[..n_val] {
            is_val[s] = true;
        }
        let (mut train, mut val) = (Vec::new(), Vec::new());
        for (i, e) in self.entries.iter().enumerate() {
            if is_val[e.scene] { val.push(i) } else { train.push(i) }
        }
        (train, val)
    }

    /// Fills `out` (`CHANNELS * side * side`, NCHW) with object `id`'s input from record
    /// `record`; returns its pixel count.
    pub fn fill_input(&self, record: usize, id: u8, out: &mut [f32]) -> usize {
        fill_input(&self.frames.record(record), id, out)
    }
}

/// Builds one object's input (NCHW) from a frames record: what the runtime builds from
/// a camera frame, channel-major.
pub(crate) fn fill_input(record: &Record<'_>, id: u8, out: &mut [f32]) -> usize {
    fill_input_in(record, id, runtime_core::Planes::Chw, out)
}

/// [`fill_input`] in `layout` (the runtime's kernels take HWC).
pub(crate) fn fill_input_in(record: &Record<'_>, id: u8, layout: runtime_core::Planes, out: &mut [f32]) -> usize {
    let n = record.pixels();
    assert_eq!(out.len(), CHANNELS * n, "input buffer");
    let depth = |i: usize| record.depth(i);
    let max_depth = (0..n).map(depth).fold(0.0f32, f32::max);
    let inv = if max_depth > 0.0 { 1.0 / max_depth } else { 0.0 };
    let (instance, rgb) = (record.instance(), record.rgb());
    // The runtime's clean-up of the mask and its input rule, so training sees what the
    // robot encodes (channel-major here).
    let (mut mask, mut scratch) = (vec![false; n], vec![false; n]);
    runtime_core::object_mask(instance, id, n.isqrt(), &mut mask, &mut scratch);
    runtime_core::masked_planes(rgb, depth, &mask, inv, layout, out)
}

/// Box-averages a `CHANNELS x side x side` image down to `CHANNELS x out_side x out_side`.
pub(crate) fn downsample(input: &[f32], side: usize, out_side: usize, out: &mut [f32]) {
    let f = side / out_side;
    assert!(f >= 1 && out_side * f == side, "downsample factor");
    let inv = 1.0 / (f * f) as f32;
    for c in 0..CHANNELS {
        for y in 0..out_side {
            for x in 0..out_side {
                let mut s = 0.0;
                for dy in 0..f {
                    let row = &input[c * side * side + (y * f + dy) * side + x * f..][..f];
                    s += row.iter().sum::<f32>();
                }
                out[c * out_side * out_side + y * out_side + x] = s * inv;
            }
        }
    }
}

fn entry_of(frame: &Frame, record: usize, scene: usize, groups: &[ConceptGroup]) -> Option<FrameEntry> {
    let visible: Vec<&shared::dataset::ObjectRecord> =
        frame.objects.iter().filter(|o| frame.image.instance.contains(&o.id)).collect();
    if visible.is_empty() {
        return None;
    }
    let objects: Vec<ObjectEntry> = visible
        .iter()
        .map(|o| {
            let mut labels = [UNKNOWN; MAX_OBJECT_HEADS];
            let codes = [o.colour.code(), o.shape.code(), o.size.code()];
            for (l, c) in labels.iter_mut().zip(codes) {
                *l = c as i8;
            }
            ObjectEntry { id: o.id, labels }
        })
        .collect();
    let index = |id: u8| objects.iter().position(|o| o.id == id);
    let pairs = frame
        .pairs
        .iter()
        .filter_map(|&(t, r, set)| {
            let (target, referent) = (index(t)?, index(r)?);
            let (ts, rs) = (visible[target].shape, visible[referent].shape);
            let mut applies = [false; MAX_GROUPS];
            for (a, g) in applies.iter_mut().zip(groups) {
                *a = frame.labelled && g.applies(ts, rs);
            }
            let mut labels = [UNKNOWN; MAX_GROUPS];
            if frame.labelled {
                for (l, g) in labels.iter_mut().zip(groups) {
                    *l = set.get(*g).map_or(UNKNOWN, |rel| rel.index() as i8);
                }
            }
            Some(PairEntry { target: target as u8, referent: referent as u8, labels, applies })
        })
        .collect();
    Some(FrameEntry { record, scene, objects, pairs })
}

/// Seeded Fisher-Yates shuffle (ChaCha8, so the order is the same on every machine).
pub(crate) fn shuffle<T>(v: &mut [T], seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in (1..v.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
}

/// What one batch item contributes: a frame, which of its objects, which of its pairs.
#[derive(Clone, Debug)]
pub struct BatchItem {
    /// Index into [`Dataset::entries`].
    pub frame: usize,
    /// Pair indices within the frame; their objects are encoded once each.
    pub pairs: Vec<usize>,
    /// Whether every object of the frame is encoded (scene batching) or only those of
    /// `pairs` (pair batching).
    pub all_objects: bool,
}

/// A batch as host buffers, ready to become tensors.
#[derive(Default)]
pub struct Batch {
    /// Images encoded: `[n][CHANNELS][side][side]`.
    pub images: Vec<f32>,
    /// Reconstruction targets at the decoder's side (the images box-averaged).
    pub targets: Vec<f32>,
    /// Number of images.
    pub n: usize,
    /// Object label codes per image and head.
    pub object_labels: Vec<[i8; MAX_OBJECT_HEADS]>,
    /// Per pair: image index of the target.
    pub target: Vec<i64>,
    /// Per pair: image index of the referent.
    pub referent: Vec<i64>,
    /// Per pair: label index per group.
    pub pair_labels: Vec<[i8; MAX_GROUPS]>,
    /// Per pair: whether each group applies to it.
    pub pair_applies: Vec<[bool; MAX_GROUPS]>,
    scratch: Vec<f32>,
}

impl Batch {
    /// Number of pairs.
    pub fn pairs(&self) -> usize {
        self.target.len()
    }

    /// Refills this batch from `items`.
    pub fn fill(&mut self, ds: &Dataset, items: &[BatchItem], recon_side: usize) {
        let side = ds.side();
        let (len, rlen) = (CHANNELS * side * side, CHANNELS * recon_side * recon_side);
        self.images.clear();
        self.targets.clear();
        self.object_labels.clear();
        self.target.clear();
        self.referent.clear();
        self.pair_labels.clear();
        self.pair_applies.clear();
        self.n = 0;
        for item in items {
            let e = &ds.entries[item.frame];
            let mut slot = [usize::MAX; 4];
            let wanted: Vec<usize> = if item.all_objects {
                (0..e.objects.len()).collect()
            } else {
                let mut w: Vec<usize> = Vec::new();
                for &p in &item.pairs {
                    for o in [e.pairs[p].target as usize, e.pairs[p].referent as usize] {
                        if !w.contains(&o) {
                            w.push(o);
                        }
                    }
                }
                w
            };
            for o in wanted {
                let at = self.images.len();
                self.images.resize(at + len, 0.0);
                ds.fill_input(e.record, e.objects[o].id, &mut self.images[at..]);
                let tat = self.targets.len();
                self.targets.resize(tat + rlen, 0.0);
                if recon_side == side {
                    let (img, tgt) = (&self.images[at..], &mut self.targets[tat..]);
                    tgt.copy_from_slice(img);
                } else {
                    self.scratch.clear();
                    self.scratch.extend_from_slice(&self.images[at..]);
                    downsample(&self.scratch, side, recon_side, &mut self.targets[tat..]);
                }
                self.object_labels.push(e.objects[o].labels);
                slot[o] = self.n;
                self.n += 1;
            }
            for &p in &item.pairs {
                let pair = &e.pairs[p];
                self.target.push(slot[pair.target as usize] as i64);
                self.referent.push(slot[pair.referent as usize] as i64);
                self.pair_labels.push(pair.labels);
                self.pair_applies.push(pair.applies);
            }
        }
    }
}

/// How a profile forms its batches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Batching {
    /// `n` random ordered pairs, each pair's two images encoded separately (the paper).
    Pairs(usize),
    /// `n` random frames with all their objects encoded once and all their pairs (the
    /// same objective in expectation, six times the pairs per encoder pass).
    Scenes(usize),
}

/// The batches of one epoch: the frames (or pairs) of `frames`, shuffled by
/// `(seed, epoch)`, cut into batches.
pub(crate) fn epoch_items(
    ds: &Dataset,
    frames: &[usize],
    batching: Batching,
    seed: u64,
    epoch: u64,
) -> Vec<Vec<BatchItem>> {
    let s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ epoch;
    match batching {
        Batching::Scenes(n) => {
            let mut order: Vec<usize> = frames.to_vec();
            shuffle(&mut order, s);
            order
                .chunks(n)
                .map(|c| {
                    c.iter()
                        .map(|&f| BatchItem {
                            frame: f,
                            pairs: (0..ds.entries[f].pairs.len()).collect(),
                            all_objects: true,
                        })
                        .collect()
                })
                .collect()
        }
        Batching::Pairs(n) => {
            let mut all: Vec<(usize, usize)> =
                frames.iter().flat_map(|&f| (0..ds.entries[f].pairs.len()).map(move |p| (f, p))).collect();
            shuffle(&mut all, s);
            all.chunks(n)
                .map(|c| c.iter().map(|&(f, p)| BatchItem { frame: f, pairs: vec![p], all_objects: false }).collect())
                .collect()
        }
    }
}
