//! Object masks from a camera frame, behind one trait so that where they come from can
//! change: [`DepthSegmenter`] finds the objects in raw RGB-D itself (the support plane
//! from depth, the regions standing above it, split where depth or colour jumps, size
//! limits), and [`GivenMasks`] passes on the masks an external segmenter node sent in
//! the frame's instance image (as the paper's robot had a Mask R-CNN). A learned
//! segmenter is a third implementation.
//!
//! The ids a segmenter writes are per frame (1..=n in raster order of each region's
//! first pixel); stable ids across frames are the tracker's. No allocation after
//! [`DepthSegmenter::new`].

use core::fmt;

use shared::messages::{BACKGROUND_ID, CameraFrame, MAX_OBJECTS};

use crate::objects::depth_noise::depth_sigma;
use crate::objects::self_filter::RobotPixels;
use crate::objects::support_plane::{NoPlane, PlaneFit, SupportPlane};

/// One frame's object masks.
#[derive(Clone, Debug, PartialEq)]
pub struct Masks<const W: usize, const H: usize> {
    /// Object id per pixel, [`BACKGROUND_ID`] elsewhere.
    pub instance: [[u8; W]; H],
    count: usize,
    pixels: [u32; MAX_OBJECTS],
}

impl<const W: usize, const H: usize> Masks<W, H> {
    /// No object.
    pub fn empty() -> Self {
        Masks { instance: [[BACKGROUND_ID; W]; H], count: 0, pixels: [0; MAX_OBJECTS] }
    }

    /// Objects found (their ids are 1..=count).
    pub fn count(&self) -> usize {
        self.count
    }

    /// Pixels of object `id` (0 for an id not in use).
    pub fn pixels(&self, id: u8) -> u32 {
        usize::from(id).checked_sub(1).filter(|&i| i < self.count).map_or(0, |i| self.pixels[i])
    }

    /// The masks of an image of ids (a tracker's stable ids: one mask per object, its
    /// pieces together), numbered 1..=n in raster order, and each mask's id in `ids`;
    /// more than [`MAX_OBJECTS`] distinct ids is `TooManyObjects`.
    pub fn of_ids(ids: &[[u8; W]; H]) -> Result<(Self, [u8; MAX_OBJECTS]), SegmentFault> {
        let mut out = Masks::empty();
        let of = out.renumber(ids, |_| true)?;
        Ok((out, of))
    }

    /// Writes `ids`' objects into these (cleared) masks, numbered 1..=n in raster order,
    /// and returns each mask's id in `ids`; an id `known` refuses is `UnknownId`. On a
    /// fault no mask is kept.
    fn renumber(&mut self, ids: &[[u8; W]; H], known: impl Fn(u8) -> bool) -> Result<[u8; MAX_OBJECTS], SegmentFault> {
        let mut of = [BACKGROUND_ID; MAX_OBJECTS];
        for (v, row) in ids.iter().enumerate() {
            for (u, &id) in row.iter().enumerate() {
                if id == BACKGROUND_ID {
                    continue;
                }
                let k = match of[..self.count].iter().position(|&x| x == id) {
                    Some(k) => k,
                    None if !known(id) => {
                        self.clear();
                        return Err(SegmentFault::UnknownId { id });
                    }
                    None if self.count < MAX_OBJECTS => {
                        of[self.count] = id;
                        self.count += 1;
                        self.count - 1
                    }
                    None => {
                        self.clear();
                        return Err(SegmentFault::TooManyObjects { found: MAX_OBJECTS + 1, capacity: MAX_OBJECTS });
                    }
                };
                self.instance[v][u] = (k + 1) as u8;
                self.pixels[k] += 1;
            }
        }
        Ok(of)
    }

    fn clear(&mut self) {
        self.instance.as_flattened_mut().fill(BACKGROUND_ID);
        self.count = 0;
        self.pixels = [0; MAX_OBJECTS];
    }
}

/// Why a frame gave no masks (the caller holds: no object is made up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentFault {
    /// No support plane: too few pixels agree on one.
    NoPlane(NoPlane),
    /// More objects than a frame holds.
    TooManyObjects {
        /// Regions within the size limits.
        found: usize,
        /// [`MAX_OBJECTS`].
        capacity: usize,
    },
    /// An object touches the image border, so part of it is out of view.
    TouchesBorder {
        /// A border pixel of it, column.
        u: usize,
        /// Row.
        v: usize,
    },
    /// A depth that is not a number or negative.
    BadDepth {
        /// Column.
        u: usize,
        /// Row.
        v: usize,
    },
    /// The external segmenter's instance image uses an id its object table lacks.
    UnknownId {
        /// The id.
        id: u8,
    },
}

impl SegmentFault {
    /// The fault's name, as counted in reports.
    pub fn name(&self) -> &'static str {
        match self {
            SegmentFault::NoPlane(_) => "NoPlane",
            SegmentFault::TooManyObjects { .. } => "TooManyObjects",
            SegmentFault::TouchesBorder { .. } => "TouchesBorder",
            SegmentFault::BadDepth { .. } => "BadDepth",
            SegmentFault::UnknownId { .. } => "UnknownId",
        }
    }
}

impl fmt::Display for SegmentFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SegmentFault::NoPlane(p) => write!(f, "no support plane: {} pixels agree, {} needed", p.inliers, p.needed),
            SegmentFault::TooManyObjects { found, capacity } => {
                write!(f, "{found} objects in view, at most {capacity}")
            }
            SegmentFault::TouchesBorder { u, v } => write!(f, "an object touches the image border at ({u}, {v})"),
            SegmentFault::BadDepth { u, v } => write!(f, "depth at ({u}, {v}) is not a non-negative number"),
            SegmentFault::UnknownId { id } => write!(f, "instance id {id} is not in the frame's object table"),
        }
    }
}

impl std::error::Error for SegmentFault {}

/// Where a frame's object masks come from.
pub trait Segmenter<const W: usize, const H: usize> {
    /// Writes one mask per object of `frame` into `out`; on a fault `out` holds none.
    fn segment(&mut self, frame: &CameraFrame<W, H>, out: &mut Masks<W, H>) -> Result<(), SegmentFault>;
}

/// The masks an external segmenter sent in the frame's instance image, renumbered
/// 1..=n like any segmenter's.
#[derive(Clone, Copy, Debug, Default)]
pub struct GivenMasks;

impl<const W: usize, const H: usize> Segmenter<W, H> for GivenMasks {
    fn segment(&mut self, frame: &CameraFrame<W, H>, out: &mut Masks<W, H>) -> Result<(), SegmentFault> {
        out.clear();
        // More than MAX_OBJECTS ids is unreachable while the table holds at most that
        // many; a fault, not a panic.
        out.renumber(&frame.instance, |id| frame.objects.index_of(id).is_some()).map(|_| ())
    }
}

/// What [`DepthSegmenter`] looks for, in the depth unit of the frames (metres on the
/// robot).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmenterConfig {
    /// The support plane's fit.
    pub plane: PlaneFit,
    /// A pixel is an object's when it is at least this much nearer than the plane.
    pub min_rise: f32,
    /// Neighbours whose depths differ by more than this belong to different objects.
    pub depth_jump: f32,
    /// Neighbours whose chromaticities (linear r and g over r + g + b) differ by more
    /// than this belong to different objects. In linear light a matte surface's
    /// chromaticity does not change with its shading, so brightness alone never splits
    /// (a cube's lit top and shaded side are one object); sRGB values would.
    pub chroma_jump: f32,
    /// Pixels darker than this (linear r + g + b, of 3) have no reliable chromaticity
    /// and join by depth alone.
    pub dark: f32,
    /// A region at most this fraction of an adjacent region's size, of the same mean
    /// chromaticity (within `fragment_chroma`), is part of it whatever the depth between
    /// them (a bowl's front wall, seen below its rim, against the floor inside).
    pub fragment: f32,
    /// How far a fragment's mean chromaticity may lie from its neighbour's. Wider than
    /// `chroma_jump`: a mean has little noise, but shading still moves it (ambient
    /// light is a larger share in a bowl's dim inside, and a camera's transfer curve is
    /// not exactly sRGB), by 0.061 between a purple bowl's front wall and inside. It
    /// stays under half the smallest distance between two colours of the vocabulary
    /// (yellow and gray, 0.196), so that objects of two colours never merge.
    pub fragment_chroma: f32,
    /// Fewest pixels of an object; smaller regions are noise.
    pub min_pixels: u32,
    /// Most pixels of an object, as a fraction of the image.
    pub max_fraction: f32,
    /// How much the self-filter grows the robot's capsules (see [`crate::SelfFilter`]).
    pub robot_padding: f32,
    /// The largest object's size: two regions of one colour either side of the robot
    /// are one object when the points either side are at most this far apart.
    pub bridge_reach: f32,
}

impl SegmenterConfig {
    /// The robot's head camera at 64 x 64: 2-4 cm objects about 0.9 m away, depth noise
    /// of about 2 mm there.
    pub const ROBOT: SegmenterConfig = SegmenterConfig {
        plane: PlaneFit { tolerance: 0.006, iterations: 48, min_inlier_fraction: 0.3, max_depth: 10.0 },
        min_rise: 0.008,
        depth_jump: 0.015,
        chroma_jump: 0.06,
        dark: 0.05,
        fragment: 0.34,
        fragment_chroma: 0.09,
        min_pixels: 4,
        max_fraction: 0.25,
        // 1 cm, as real self-filters pad: the tool moves under 1 cm in a frame's age
        // (30 ms at 0.3 m/s), and depth noise is 2 mm.
        robot_padding: 0.01,
        // The bowl's diameter, the largest robot object.
        bridge_reach: 0.16,
    };
}

impl SegmenterConfig {
    /// The thresholds for a frame whose depth noise is `sigma`: each length at least as
    /// many sigmas as the robot's configuration allows at its design noise of 2 mm
    /// (plane tolerance 3, rise 4, jump 7.5), never below the configured value.
    pub fn for_noise(&self, sigma: Option<f32>) -> SegmenterConfig {
        let Some(s) = sigma.filter(|s| s.is_finite()) else { return *self };
        SegmenterConfig {
            plane: PlaneFit { tolerance: self.plane.tolerance.max(3.0 * s), ..self.plane },
            min_rise: self.min_rise.max(4.0 * s),
            depth_jump: self.depth_jump.max(7.5 * s),
            ..*self
        }
    }

    /// BlocksWorld scenes, whose unit is the decimetre: the robot's lengths in that
    /// unit, the rest as the robot's.
    pub const BLOCKSWORLD: SegmenterConfig = SegmenterConfig {
        plane: PlaneFit { tolerance: 0.06, ..SegmenterConfig::ROBOT.plane },
        min_rise: 0.08,
        depth_jump: 0.15,
        robot_padding: 0.1,
        bridge_reach: 1.6,
        ..SegmenterConfig::ROBOT
    };
}

/// Finds objects as the regions standing on the support plane.
pub struct DepthSegmenter<const W: usize, const H: usize> {
    config: SegmenterConfig,
    /// This frame's thresholds: the configured ones, raised where the frame's measured
    /// depth noise is larger than the configuration assumed.
    active: SegmenterConfig,
    /// Union-find parent per pixel (`u32::MAX`: not an object's pixel).
    parent: Box<[u32]>,
    /// Pixels per root; then the root's object id.
    size: Box<[u32]>,
    /// Linear r, g, b summed per root.
    light: Box<[[f32; 3]]>,
    /// The flood fill's stack (each pixel is pushed at most once).
    stack: Box<[u32]>,
    /// sRGB level to linear light.
    linear: [f32; 256],
    /// This frame's robot pixels and the fingers dropped (what may hide part of an
    /// object and cut it in two).
    occluder: Box<[bool]>,
}

const NOT_OBJECT: u32 = u32::MAX;

/// The share of a region's pixels in the gripper's jaw that makes it a finger: most,
/// so that depth noise at a finger's edge does not keep it, while a held object (wider
/// than the jaw is thick) has at least a third of its pixels outside.
const FINGER_SHARE: f32 = 0.8;

impl<const W: usize, const H: usize> DepthSegmenter<W, H> {
    /// The widest run of robot pixels across which one object's two sides are joined:
    /// a quarter of the image (the forearm is 10-16 pixels across at 64 x 64).
    const BRIDGE: usize = if W > H { H / 4 } else { W / 4 };

    /// A segmenter with its buffers (the one allocation).
    pub fn new(config: SegmenterConfig) -> Self {
        let mut linear = [0.0; 256];
        for (i, l) in linear.iter_mut().enumerate() {
            let c = i as f32 / 255.0;
            *l = if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) };
        }
        DepthSegmenter {
            config,
            active: config,
            parent: vec![NOT_OBJECT; W * H].into_boxed_slice(),
            size: vec![0; W * H].into_boxed_slice(),
            stack: vec![0; W * H].into_boxed_slice(),
            light: vec![[0.0; 3]; W * H].into_boxed_slice(),
            linear,
            occluder: vec![false; W * H].into_boxed_slice(),
        }
    }

    /// Its configuration.
    pub fn config(&self) -> &SegmenterConfig {
        &self.config
    }

    fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let up = self.parent[self.parent[i as usize] as usize];
            self.parent[i as usize] = up;
            i = up;
        }
        i
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }

    /// Marks the pixels standing above `plane`, other than the robot's, as their own
    /// roots.
    fn foreground(&mut self, frame: &CameraFrame<W, H>, plane: &SupportPlane, robot: Option<&[bool]>) {
        for (v, row) in frame.depth.iter().enumerate() {
            for (u, &d) in row.iter().enumerate() {
                let i = v * W + u;
                let above = d > 0.0
                    && d < self.active.plane.max_depth
                    && plane.depth_at(u, v) - d > self.active.min_rise
                    && !robot.is_some_and(|r| r[i]);
                self.parent[i] = if above { i as u32 } else { NOT_OBJECT };
            }
        }
    }

    fn alike(&self, frame: &CameraFrame<W, H>, a: (usize, usize), b: (usize, usize)) -> bool {
        let (da, db) = (frame.depth[a.1][a.0], frame.depth[b.1][b.0]);
        if (da - db).abs() > self.active.depth_jump {
            return false;
        }
        let lin = |c: [u8; 3]| c.map(|x| self.linear[usize::from(x)]);
        let (ca, cb) = (lin(frame.rgb[a.1][a.0]), lin(frame.rgb[b.1][b.0]));
        let (sa, sb) = (ca.iter().sum::<f32>(), cb.iter().sum::<f32>());
        if sa < self.config.dark || sb < self.config.dark {
            return true;
        }
        (0..2).all(|k| (ca[k] / sa - cb[k] / sb).abs() <= self.config.chroma_jump)
    }

    /// Joins neighbouring object pixels that are alike: right, down and both diagonals
    /// below (8-connectivity keeps a rim one pixel wide in one piece).
    fn join(&mut self, frame: &CameraFrame<W, H>) {
        for v in 0..H {
            for u in 0..W {
                if self.parent[v * W + u] == NOT_OBJECT {
                    continue;
                }
                let below = v + 1 < H;
                let next = [
                    (u + 1 < W).then_some((u + 1, v)),
                    below.then_some((u, v + 1)),
                    (below && u + 1 < W).then(|| (u + 1, v + 1)),
                    (below && u > 0).then(|| (u - 1, v + 1)),
                ];
                for (nu, nv) in next.into_iter().flatten() {
                    let j = nv * W + nu;
                    if self.parent[j] != NOT_OBJECT && self.alike(frame, (u, v), (nu, nv)) {
                        self.union((v * W + u) as u32, j as u32);
                    }
                }
            }
        }
    }

    /// Each root's pixel count (`size`) and summed linear light (`light`).
    fn sum_regions(&mut self, frame: &CameraFrame<W, H>) {
        self.size.fill(0);
        self.light.fill([0.0; 3]);
        for i in 0..W * H {
            if self.parent[i] != NOT_OBJECT {
                let r = self.find(i as u32) as usize;
                self.size[r] += 1;
                let [cr, cg, cb] = frame.rgb[i / W][i % W].map(|x| self.linear[usize::from(x)]);
                let l = &mut self.light[r];
                *l = [l[0] + cr, l[1] + cg, l[2] + cb];
            }
        }
    }

    /// Joins roots `a` and `b` under the lower, their sums with them.
    fn merge_roots(&mut self, a: usize, b: usize) {
        let (keep, gone) = (a.min(b), a.max(b));
        self.parent[gone] = keep as u32;
        self.size[keep] += self.size[gone];
        let (lg, lk) = (self.light[gone], self.light[keep]);
        self.light[keep] = [lk[0] + lg[0], lk[1] + lg[1], lk[2] + lg[2]];
    }

    /// Joins each fragment to the larger region beside it that has its colour.
    fn merge_fragments(&mut self, frame: &CameraFrame<W, H>) {
        self.sum_regions(frame);
        for i in 0..W * H {
            let (u, v) = (i % W, i / W);
            for j in [(u + 1 < W).then(|| i + 1), (v + 1 < H).then(|| i + W)].into_iter().flatten() {
                if self.parent[i] == NOT_OBJECT || self.parent[j] == NOT_OBJECT {
                    continue;
                }
                let (a, b) = (self.find(i as u32) as usize, self.find(j as u32) as usize);
                if a != b && self.fragment_of(a, b) {
                    self.merge_roots(a, b);
                }
            }
        }
    }

    /// Whether one of roots `a` and `b` is a fragment of the other.
    fn fragment_of(&self, a: usize, b: usize) -> bool {
        let (sa, sb) = (self.size[a] as f32, self.size[b] as f32);
        if sa.min(sb) > self.config.fragment * sa.max(sb) {
            return false;
        }
        self.same_colour(a, b)
    }

    /// Background enclosed by objects (a bowl's floor, level with the table) joins the
    /// object around it: every background pixel the image border cannot reach through
    /// background becomes its first object neighbour's (in raster order). The robot's
    /// pixels count as the border does: what lies between an object and the arm is
    /// not the object's.
    fn fill_holes(&mut self, robot: Option<&[bool]>) {
        // `size` is free here: 1 marks background reached from the border.
        self.size.fill(0);
        let mut top = 0usize;
        for i in 0..W * H {
            let (u, v) = (i % W, i / W);
            let outside = u == 0 || v == 0 || u + 1 == W || v + 1 == H || robot.is_some_and(|r| r[i]);
            if self.parent[i] == NOT_OBJECT && outside {
                self.size[i] = 1;
                self.stack[top] = i as u32;
                top += 1;
            }
        }
        while top > 0 {
            top -= 1;
            let i = self.stack[top] as usize;
            let (u, v) = (i % W, i / W);
            for j in
                [(u > 0).then(|| i - 1), (u + 1 < W).then(|| i + 1), (v > 0).then(|| i - W), (v + 1 < H).then(|| i + W)]
                    .into_iter()
                    .flatten()
            {
                if self.parent[j] == NOT_OBJECT && self.size[j] == 0 {
                    self.size[j] = 1;
                    self.stack[top] = j as u32;
                    top += 1;
                }
            }
        }
        for i in 0..W * H {
            if self.parent[i] == NOT_OBJECT && self.size[i] == 0 {
                let (u, v) = (i % W, i / W);
                // Raster order: the pixel above or to the left was decided first.
                let from = [(v > 0).then(|| i - W), (u > 0).then(|| i - 1)]
                    .into_iter()
                    .flatten()
                    .find(|&j| self.parent[j] != NOT_OBJECT);
                if let Some(j) = from {
                    self.parent[i] = self.find(j as u32);
                }
            }
        }
    }

    /// Drops each region lying almost wholly (`FINGER_SHARE`) in the gripper's jaw:
    /// a finger beside what it holds (see [`crate::SelfFilter`]).
    fn drop_fingers(&mut self, jaw: &[bool]) {
        // Free here: `size` counts each root's pixels, `light[root][0]` its jaw pixels,
        // `stack` holds each pixel's root (read before any pixel is dropped).
        self.size.fill(0);
        self.light.fill([0.0; 3]);
        for (i, &in_jaw) in jaw.iter().enumerate().take(W * H) {
            if self.parent[i] != NOT_OBJECT {
                let r = self.find(i as u32);
                self.stack[i] = r;
                self.size[r as usize] += 1;
                self.light[r as usize][0] += f32::from(u8::from(in_jaw));
            }
        }
        for i in 0..W * H {
            if self.parent[i] != NOT_OBJECT {
                let r = self.stack[i] as usize;
                if self.light[r][0] >= FINGER_SHARE * self.size[r] as f32 {
                    self.parent[i] = NOT_OBJECT;
                    self.occluder[i] = true;
                }
            }
        }
    }

    /// Joins two regions that a run of the robot's pixels (at most `Self::BRIDGE` across, in
    /// a row or a column) separates, when they are of one colour (mean chromaticity
    /// within `fragment_chroma`) and the points either side are at most `bridge_reach`
    /// apart: an object seen on both sides of a finger or a link in front of it. Two
    /// objects of one colour that close, with the arm between them, become one.
    fn bridge_occluders(&mut self, frame: &CameraFrame<W, H>) {
        self.sum_regions(frame);
        for i in 0..W * H {
            if self.parent[i] == NOT_OBJECT {
                continue;
            }
            let (u, v) = (i % W, i / W);
            // Rightwards and downwards: the run of occluder pixels after `i`, then `j`.
            for (step, room) in [(1usize, W - 1 - u), (W, H - 1 - v)] {
                let mut j = i + step;
                let mut run = 0usize;
                while run < room && run <= Self::BRIDGE && self.occluder[j] {
                    j += step;
                    run += 1;
                }
                if run == 0 || run > Self::BRIDGE || run == room || self.parent[j] == NOT_OBJECT {
                    continue;
                }
                let (a, b) = (self.find(i as u32) as usize, self.find(j as u32) as usize);
                let near = distance(frame, i, j) <= self.config.bridge_reach;
                if a != b && near && self.same_colour(a, b) {
                    self.merge_roots(a, b);
                }
            }
        }
    }

    /// Whether roots `a` and `b` have one mean chromaticity (within `fragment_chroma`).
    fn same_colour(&self, a: usize, b: usize) -> bool {
        let chroma = |l: [f32; 3]| {
            let s = (l[0] + l[1] + l[2]).max(f32::MIN_POSITIVE);
            [l[0] / s, l[1] / s]
        };
        let (ca, cb) = (chroma(self.light[a]), chroma(self.light[b]));
        (0..2).all(|k| (ca[k] - cb[k]).abs() <= self.config.fragment_chroma)
    }

    /// Numbers the regions within the size limits 1..=n and writes them out.
    fn label(&mut self, out: &mut Masks<W, H>) -> Result<(), SegmentFault> {
        self.size.fill(0);
        for i in 0..W * H {
            if self.parent[i] != NOT_OBJECT {
                let r = self.find(i as u32);
                self.size[r as usize] += 1;
            }
        }
        let max_pixels = (self.config.max_fraction * (W * H) as f32) as u32;
        let mut found = 0usize;
        for i in 0..W * H {
            if self.parent[i] == i as u32 {
                let n = self.size[i];
                if (self.config.min_pixels..=max_pixels).contains(&n) {
                    found += 1;
                    if found <= MAX_OBJECTS {
                        out.pixels[found - 1] = n;
                    }
                    // From here on, a root's size slot holds its id (0: dropped).
                    self.size[i] = found as u32;
                } else {
                    self.size[i] = 0;
                }
            }
        }
        if found > MAX_OBJECTS {
            return Err(SegmentFault::TooManyObjects { found, capacity: MAX_OBJECTS });
        }
        out.count = found;
        for i in 0..W * H {
            if self.parent[i] != NOT_OBJECT {
                let id = self.size[self.find(i as u32) as usize] as u8;
                let (u, v) = (i % W, i / W);
                if id != BACKGROUND_ID && (u == 0 || v == 0 || u + 1 == W || v + 1 == H) {
                    return Err(SegmentFault::TouchesBorder { u, v });
                }
                out.instance[v][u] = id;
            }
        }
        Ok(())
    }
}

impl<const W: usize, const H: usize> DepthSegmenter<W, H> {
    /// [`Segmenter::segment`] with the pixels `robot` marks (row-major, a
    /// [`crate::SelfFilter`]'s) taken out first: never an object's, and outside
    /// every object as the border is.
    pub fn segment_around(
        &mut self,
        frame: &CameraFrame<W, H>,
        robot: Option<RobotPixels<'_>>,
        out: &mut Masks<W, H>,
    ) -> Result<(), SegmentFault> {
        out.clear();
        let body = robot.map(|r| r.body);
        for (v, row) in frame.depth.iter().enumerate() {
            if let Some(u) = row.iter().position(|d| d.is_nan() || *d < 0.0) {
                return Err(SegmentFault::BadDepth { u, v });
            }
        }
        self.active =
            self.config.for_noise(depth_sigma(&frame.depth, self.config.plane.max_depth, self.config.min_rise / 64.0));
        let plane = SupportPlane::fit(&frame.depth, &self.active.plane).map_err(SegmentFault::NoPlane)?;
        self.foreground(frame, &plane, body);
        self.join(frame);
        self.merge_fragments(frame);
        self.fill_holes(body);
        if let Some(r) = robot {
            self.occluder.copy_from_slice(r.body);
            self.drop_fingers(r.jaw);
            self.bridge_occluders(frame);
        }
        let labelled = self.label(out);
        if labelled.is_err() {
            out.clear();
        }
        labelled
    }
}

/// The distance between the points pixels `i` and `j` see (the frame's intrinsics).
fn distance<const W: usize, const H: usize>(frame: &CameraFrame<W, H>, i: usize, j: usize) -> f32 {
    let k = &frame.intrinsics;
    let point = |p: usize| {
        let (u, v) = ((p % W) as f32 + 0.5, (p / W) as f32 + 0.5);
        let d = frame.depth[p / W][p % W];
        [(u - k.cx) / k.fx * d, (v - k.cy) / k.fy * d, d]
    };
    let (a, b) = (point(i), point(j));
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl<const W: usize, const H: usize> Segmenter<W, H> for DepthSegmenter<W, H> {
    fn segment(&mut self, frame: &CameraFrame<W, H>, out: &mut Masks<W, H>) -> Result<(), SegmentFault> {
        self.segment_around(frame, None, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared::Attributes;
    use shared::messages::ObjectEntry;

    const S: usize = 32;
    const TABLE: [u8; 3] = [150, 140, 125];

    /// A table tilted away from the camera, about 0.9 m off.
    fn table() -> Box<CameraFrame<S, S>> {
        let mut f = Box::new(CameraFrame::<S, S>::zeroed());
        for v in 0..S {
            for u in 0..S {
                f.depth[v][u] = 1.0 / (1.0 + 0.01 * (v as f32 + 0.5) - 0.002 * (u as f32 + 0.5));
                f.rgb[v][u] = TABLE;
            }
        }
        f
    }

    /// A block `rise` metres nearer than the table over columns `us` and rows `vs`.
    fn block(
        f: &mut CameraFrame<S, S>,
        us: core::ops::Range<usize>,
        vs: core::ops::Range<usize>,
        rise: f32,
        rgb: [u8; 3],
    ) {
        for v in vs {
            for u in us.clone() {
                f.depth[v][u] -= rise;
                f.rgb[v][u] = rgb;
            }
        }
    }

    fn segment(f: &CameraFrame<S, S>) -> (Result<(), SegmentFault>, Box<Masks<S, S>>) {
        let mut m = Box::new(Masks::empty());
        let r = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT).segment(f, &mut m);
        (r, m)
    }

    #[test]
    fn two_blocks_on_a_tilted_table_are_two_objects_pixel_for_pixel() {
        let mut f = table();
        block(&mut f, 3..8, 4..10, 0.03, [200, 30, 30]);
        block(&mut f, 20..26, 18..22, 0.02, [30, 30, 200]);
        let (r, m) = segment(&f);
        assert_eq!(r, Ok(()));
        assert_eq!(m.count(), 2);
        assert_eq!((m.pixels(1), m.pixels(2), m.pixels(3)), (30, 24, 0));
        assert_eq!((m.instance[5][4], m.instance[20][22], m.instance[0][0]), (1, 2, BACKGROUND_ID));
    }

    #[test]
    fn a_block_on_another_comes_apart_by_colour_and_shading_does_not_split_one() {
        let mut f = table();
        // Depth runs on from one to the other, as a cube's face continues a cup's.
        block(&mut f, 10..20, 10..20, 0.04, [40, 160, 40]);
        block(&mut f, 12..18, 6..10, 0.04, [160, 40, 160]);
        // The green block's lower half in shadow: the same colour at a third the light.
        block(&mut f, 10..20, 15..20, 0.0, [0, 0, 0]);
        for row in &mut f.rgb[15..20] {
            row[10..20].fill([22, 105, 22]);
        }
        let (r, m) = segment(&f);
        assert_eq!(r, Ok(()));
        assert_eq!(m.count(), 2, "the purple block and the green one, lit and shaded");
        assert_eq!((m.pixels(1), m.pixels(2)), (24, 100));
    }

    #[test]
    fn a_noisier_camera_raises_the_thresholds_so_noise_makes_no_objects() {
        let mut f = table();
        block(&mut f, 3..9, 4..10, 0.04, [200, 30, 30]);
        block(&mut f, 20..26, 18..24, 0.04, [30, 30, 200]);
        // Depth noise of 6 mm (three times the design's), from a fixed generator.
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for d in f.depth.as_flattened_mut() {
            let mut u = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f32 / (1u64 << 53) as f32
            };
            // Sum of 12 uniforms: near normal, sigma 1.
            let n: f32 = (0..12).map(|_| u()).sum::<f32>() - 6.0;
            *d += 0.006 * n;
        }
        let (r, m) = segment(&f);
        assert_eq!(r, Ok(()));
        assert_eq!(m.count(), 2, "the two blocks and no speckle");
        let fixed = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT).config().for_noise(None);
        assert_eq!(fixed, SegmenterConfig::ROBOT, "no measurement, no change");
        let raised = SegmenterConfig::ROBOT.for_noise(Some(0.006));
        assert!((raised.min_rise - 0.024).abs() < 1e-6 && (raised.depth_jump - 0.045).abs() < 1e-6);
        assert_eq!(SegmenterConfig::ROBOT.for_noise(Some(0.001)), SegmenterConfig::ROBOT, "never below the floors");
    }

    #[test]
    fn a_bowl_is_one_object_with_its_floor() {
        let mut f = table();
        // A rim 1.5 cm up around a floor 2 mm up (level with the table for the rise).
        block(&mut f, 8..20, 8..20, 0.015, [120, 40, 160]);
        block(&mut f, 10..18, 10..18, -0.013, [110, 35, 150]);
        let (r, m) = segment(&f);
        assert_eq!(r, Ok(()));
        assert_eq!((m.count(), m.pixels(1)), (1, 144));
    }

    #[test]
    fn bad_frames_are_named_faults_with_no_object_made_up() {
        let mut f = table();
        block(&mut f, 0..4, 10..14, 0.03, [200, 30, 30]);
        let (r, m) = segment(&f);
        assert_eq!(r, Err(SegmentFault::TouchesBorder { u: 0, v: 10 }));
        assert_eq!((m.count(), m.instance.as_flattened().iter().filter(|&&i| i != 0).count()), (0, 0));

        let mut f = table();
        for k in 0..9 {
            block(&mut f, 2 + 3 * k..4 + 3 * k, 5..8, 0.03, [200, 30, 30]);
        }
        assert_eq!(segment(&f).0, Err(SegmentFault::TooManyObjects { found: 9, capacity: MAX_OBJECTS }));

        let mut f = table();
        f.depth[3][4] = f32::NAN;
        assert_eq!(segment(&f).0, Err(SegmentFault::BadDepth { u: 4, v: 3 }));

        let mut f = table();
        for (i, d) in f.depth.as_flattened_mut().iter_mut().enumerate() {
            *d = 0.5 + ((i * 7919) % 97) as f32 * 0.01;
        }
        assert!(matches!(segment(&f).0, Err(SegmentFault::NoPlane(_))));
        assert!(segment(&f).0.unwrap_err().to_string().contains("no support plane"));
        assert_eq!(segment(&f).0.unwrap_err().name(), "NoPlane");
    }

    #[test]
    fn given_masks_are_renumbered_and_an_id_missing_from_the_table_is_refused() {
        let mut f = table();
        let a = Attributes { colour: None, shape: None, size: None, material: None };
        for id in [7, 3] {
            f.objects.push(ObjectEntry::new(id, &a)).unwrap();
        }
        f.instance[2][5] = 7;
        f.instance[9][1] = 3;
        f.instance[9][2] = 3;
        let mut m = Box::new(Masks::empty());
        assert_eq!(GivenMasks.segment(&f, &mut m), Ok(()));
        assert_eq!((m.count(), m.instance[2][5], m.instance[9][2], m.pixels(1), m.pixels(2)), (2, 1, 2, 1, 2));
        f.instance[0][0] = 9;
        assert_eq!(GivenMasks.segment(&f, &mut m), Err(SegmentFault::UnknownId { id: 9 }));
        assert_eq!(m.count(), 0);
    }

    #[test]
    fn the_robots_pixels_are_never_an_object_and_count_as_the_border_does() {
        // An arm entering from the bottom border, gray, 15 cm up, over a red block it
        // touches; a bowl-like ring of green whose hole the arm reaches into.
        let mut f = table();
        block(&mut f, 10..14, 8..12, 0.03, [200, 30, 30]);
        block(&mut f, 12..16, 12..S, 0.15, [200, 200, 205]);
        block(&mut f, 20..28, 4..10, 0.03, [30, 160, 30]);
        for v in 6..8 {
            for u in 22..26 {
                f.depth[v][u] += 0.03;
                f.rgb[v][u] = TABLE;
            }
        }
        let (r, _) = segment(&f);
        assert!(matches!(r, Err(SegmentFault::TouchesBorder { .. })), "the arm alone is cut by the border: {r:?}");
        let mut arm = vec![false; S * S];
        for v in 12..S {
            for u in 12..16 {
                arm[v * S + u] = true;
            }
        }
        let jaw = vec![false; S * S];
        let mut m = Box::new(Masks::empty());
        let mut seg = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT);
        seg.segment_around(&f, Some(RobotPixels { body: &arm, jaw: &jaw }), &mut m).unwrap();
        assert_eq!(m.count(), 2, "the block and the ring, not the arm");
        assert_eq!(m.pixels(m.instance[9][11]), 16, "the block whole");
        assert_eq!(m.instance[20][13], BACKGROUND_ID);
        assert_ne!(m.instance[7][23], BACKGROUND_ID, "the ring's hole is the ring's");
        // A hole the arm's pixels reach is not enclosed: it stays table.
        let mut g = f.clone();
        block(&mut g, 24..25, 7..12, 0.15, [200, 200, 205]);
        let mut arm2 = arm.clone();
        (7..12).for_each(|v| arm2[v * S + 24] = true);
        seg.segment_around(&g, Some(RobotPixels { body: &arm2, jaw: &jaw }), &mut m).unwrap();
        assert_eq!(m.instance[7][23], BACKGROUND_ID, "open to the arm: {:?}", m.instance[7]);
    }

    #[test]
    fn a_region_wholly_in_the_jaw_is_a_finger_and_what_reaches_out_of_it_stays() {
        let mut f = table();
        block(&mut f, 10..16, 10..16, 0.03, [230, 220, 40]);
        block(&mut f, 17..19, 10..15, 0.03, [150, 150, 155]);
        let body = vec![false; S * S];
        let mut jaw = vec![false; S * S];
        // The jaw covers the finger and the cube's right half.
        for v in 9..16 {
            for u in 13..20 {
                jaw[v * S + u] = true;
            }
        }
        let mut m = Box::new(Masks::empty());
        let mut seg = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT);
        seg.segment_around(&f, None, &mut m).unwrap();
        assert_eq!(m.count(), 2, "without the jaw the finger is an object");
        seg.segment_around(&f, Some(RobotPixels { body: &body, jaw: &jaw }), &mut m).unwrap();
        assert_eq!(m.count(), 1, "the finger is dropped");
        assert_eq!(m.pixels(m.instance[12][11]), 36, "the held cube is whole");
        assert_eq!(m.instance[12][17], BACKGROUND_ID);
    }

    #[test]
    fn an_object_cut_in_two_by_a_thin_arm_is_one_and_two_objects_beside_it_stay_two() {
        let mut f = table();
        f.intrinsics = shared::messages::Intrinsics { fx: 32.0, fy: 32.0, cx: 16.0, cy: 16.0 };
        block(&mut f, 8..18, 10..16, 0.03, [40, 70, 210]);
        block(&mut f, 20..24, 10..16, 0.03, [200, 30, 30]);
        // A link 2 pixels wide in front of the blue block, down to the border.
        block(&mut f, 12..14, 4..S, 0.15, [200, 200, 205]);
        let mut arm = vec![false; S * S];
        (4..S).for_each(|v| (12..14).for_each(|u| arm[v * S + u] = true));
        let jaw = vec![false; S * S];
        let mut m = Box::new(Masks::empty());
        let mut seg = DepthSegmenter::<S, S>::new(SegmenterConfig::ROBOT);
        seg.segment_around(&f, Some(RobotPixels { body: &arm, jaw: &jaw }), &mut m).unwrap();
        assert_eq!(m.count(), 2, "the blue block, once, and the red one");
        assert_eq!(m.instance[12][9], m.instance[12][16], "both sides of the link are one block");
        assert_ne!(m.instance[12][16], m.instance[12][21], "the red block beside it is another");
    }
}
