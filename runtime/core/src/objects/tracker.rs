//! Stable object ids across frames, from a segmenter's per-frame masks: a mask takes
//! the id of the track it overlaps most (IoU with the track's pixels of the frame
//! before), else of the nearest track whose 3-D centroid is within reach (an object
//! that moved further than its own width, or came back after an occlusion), else, when
//! it lies mostly where a track already taken by another mask was, that track's id (a
//! piece: something in front cut the object in two, as a bowl's wall cuts a cube
//! lowered into it; the object is the pieces together, as the truth's mask is), else,
//! when it is the one mask left and one track seen in the frame before is left, within
//! [`LONE_REACH`] times the reach, that track's (an object that leapt: a cube let go
//! that lands beside its referent), else a new id. A track not seen is kept for a
//! configured number of frames, so an object hidden behind another, or behind the arm,
//! gets its id back. The object the gripper holds is followed with it: given where the
//! gripper's tool frame is each frame ([`Tracker::follow`]), the track nearest to where
//! it was moves by as much before association, seen or hidden, so a held object carried
//! faster than its width a frame, or behind the forearm, keeps its id. Fixed capacity,
//! no allocation after [`Tracker::new`].

use heapless::Vec as HVec;
use shared::messages::{BACKGROUND_ID, CameraFrame, MAX_OBJECTS};

use crate::objects::segmenter::Masks;

/// Tracks held at once: the objects in view and as many out of view.
pub const MAX_TRACKS: usize = 2 * MAX_OBJECTS;

/// How masks are associated with tracks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerConfig {
    /// Least IoU with a track's last mask to be that track.
    pub min_iou: f32,
    /// Farthest a mask's 3-D centroid may be from a track's last one to be that track
    /// (the frame's depth unit).
    pub max_jump: f32,
    /// Frames a track is kept while nothing is associated with it.
    pub keep_frames: u32,
}

/// The share of a mask that must lie on a taken track's last mask for it to be a piece
/// of that object.
const PIECE_SHARE: f32 = 0.5;

/// How many times `max_jump` a lone mask may be from the lone track seen in the frame
/// before that nothing else took, to be that object (fixed before any figure: a cube
/// dropped and moved 6 cm lands about 8-10 cm from where it was held).
pub const LONE_REACH: f32 = 3.0;

impl TrackerConfig {
    /// The robot's objects at 30 frames a second: an object kept a second out of view,
    /// and found again within 6 cm of where it was last seen.
    pub const ROBOT: TrackerConfig = TrackerConfig { min_iou: 0.2, max_jump: 0.06, keep_frames: 30 };
    /// BlocksWorld scenes (decimetres): the robot's reach in that unit.
    pub const BLOCKSWORLD: TrackerConfig = TrackerConfig { max_jump: 0.6, ..TrackerConfig::ROBOT };
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Track {
    id: u8,
    centroid: [f32; 3],
    pixels: u32,
    unseen: u32,
}

/// Stable ids for the masks of successive frames of one camera.
pub struct Tracker<const W: usize, const H: usize> {
    config: TrackerConfig,
    tracks: HVec<Track, MAX_TRACKS>,
    /// The stable id per pixel of the frame before.
    previous: Box<[[u8; W]; H]>,
    next_id: u8,
    /// Where the holding gripper's tool frame was at the last update, and is now
    /// (camera frame, as the centroids): frames refused between two updates do not
    /// lose the motion.
    tool: [Option<[f32; 3]>; 2],
    /// The track the gripper holds, once picked (while it stays closed).
    held: Option<u8>,
}

impl<const W: usize, const H: usize> Tracker<W, H> {
    /// A tracker with no track (the one allocation: the previous frame's ids).
    pub fn new(config: TrackerConfig) -> Self {
        Tracker {
            config,
            tracks: HVec::new(),
            previous: Box::new([[BACKGROUND_ID; W]; H]),
            next_id: 1,
            tool: [None; 2],
            held: None,
        }
    }

    /// Where the tool frame of the gripper is for the next frame, while it holds
    /// something (camera coordinates: x right, y down, z along the optical axis, in the
    /// frame's depth unit); `None` while it holds nothing.
    pub fn follow(&mut self, tool: Option<[f32; 3]>) {
        self.tool[1] = tool;
        if tool.is_none() {
            self.held = None;
        }
    }

    /// The track the gripper holds, if picked.
    pub fn held(&self) -> Option<u8> {
        self.held
    }

    /// Moves the held object's track with the gripper, as far as the tool went. The
    /// held track is picked once, the nearest to the tool within the reach, and kept
    /// while the gripper stays closed: carried past its referent, the object held is
    /// not swapped for the one it is brought to.
    fn carry(&mut self) {
        let now = self.tool[1];
        let [Some(was), Some(now)] = core::mem::replace(&mut self.tool, [now; 2]) else { return };
        let reach = self.config.max_jump;
        let held = match self.held.and_then(|id| self.tracks.iter().position(|t| t.id == id)) {
            Some(t) => Some(t),
            None => (0..self.tracks.len())
                .map(|t| (t, distance(&self.tracks[t].centroid, &was)))
                .filter(|&(_, d)| d <= reach)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(t, _)| t),
        };
        self.held = held.map(|t| self.tracks[t].id);
        if let Some(t) = held {
            let c = &mut self.tracks[t].centroid;
            *c = core::array::from_fn(|i| c[i] + now[i] - was[i]);
        }
    }

    /// Forgets every track (a new scene).
    pub fn reset(&mut self) {
        self.tool = [None; 2];
        self.held = None;
        self.tracks.clear();
        self.previous.as_flattened_mut().fill(BACKGROUND_ID);
        self.next_id = 1;
    }

    /// The ids of the tracks in view in the last frame.
    pub fn in_view(&self) -> impl Iterator<Item = u8> + '_ {
        self.tracks.iter().filter(|t| t.unseen == 0).map(|t| t.id)
    }

    /// Associates `masks` (of `frame`) with the tracks; writes each pixel's stable id to
    /// `ids` and returns, per mask id `k` (index `k - 1`), its stable id (the pieces of
    /// one object share one).
    pub fn update(
        &mut self,
        frame: &CameraFrame<W, H>,
        masks: &Masks<W, H>,
        ids: &mut [[u8; W]; H],
    ) -> [u8; MAX_OBJECTS] {
        let n = masks.count();
        let mut centroids = [[0.0f32; 3]; MAX_OBJECTS];
        for (k, c) in centroids.iter_mut().enumerate().take(n) {
            *c = centroid(frame, masks, k as u8 + 1).unwrap_or([f32::NAN; 3]);
        }
        self.carry();
        let mut stable = [BACKGROUND_ID; MAX_OBJECTS];
        let mut taken = [false; MAX_TRACKS];
        let overlap = self.overlaps(masks);
        self.by_overlap(&overlap, masks, &mut stable, &mut taken);
        self.by_centroid(&centroids[..n], &mut stable, &mut taken);
        self.pieces(&overlap, masks, &mut stable, &taken);
        self.lone(&centroids[..n], &mut stable, &mut taken);
        for t in self.tracks.iter_mut() {
            t.unseen = t.unseen.saturating_add(1);
        }
        for k in 0..n {
            let pixels = masks.pixels(k as u8 + 1);
            let track = Track { id: stable[k], centroid: centroids[k], pixels, unseen: 0 };
            match self.tracks.iter_mut().find(|t| t.id == stable[k] && stable[k] != BACKGROUND_ID) {
                // A second piece: the object is both.
                Some(t) if t.unseen == 0 => {
                    let (a, b) = (t.pixels as f32, pixels as f32);
                    t.centroid = core::array::from_fn(|i| (t.centroid[i] * a + centroids[k][i] * b) / (a + b).max(1.0));
                    t.pixels += pixels;
                }
                Some(t) => *t = track,
                None => stable[k] = self.start(track),
            }
        }
        let keep = self.config.keep_frames;
        self.tracks.retain(|t| t.unseen <= keep);
        for (row, out) in masks.instance.iter().zip(ids.iter_mut()) {
            for (&m, o) in row.iter().zip(out.iter_mut()) {
                *o = if m == BACKGROUND_ID { BACKGROUND_ID } else { stable[usize::from(m) - 1] };
            }
        }
        self.previous.copy_from_slice(ids);
        stable
    }

    /// Pixels of each mask on each track's mask of the frame before.
    fn overlaps(&self, masks: &Masks<W, H>) -> [[u32; MAX_TRACKS]; MAX_OBJECTS] {
        let mut overlap = [[0u32; MAX_TRACKS]; MAX_OBJECTS];
        for (row, prev) in masks.instance.iter().zip(self.previous.iter()) {
            for (&m, &p) in row.iter().zip(prev.iter()) {
                if m != BACKGROUND_ID
                    && p != BACKGROUND_ID
                    && let Some(t) = self.tracks.iter().position(|t| t.id == p)
                {
                    overlap[usize::from(m) - 1][t] += 1;
                }
            }
        }
        overlap
    }

    /// Greedy by IoU with the previous frame's masks of the tracks.
    fn by_overlap(
        &self,
        overlap: &[[u32; MAX_TRACKS]; MAX_OBJECTS],
        masks: &Masks<W, H>,
        stable: &mut [u8; MAX_OBJECTS],
        taken: &mut [bool; MAX_TRACKS],
    ) {
        loop {
            let mut best: Option<(f32, usize, usize)> = None;
            for (k, row) in overlap.iter().enumerate().take(masks.count()) {
                for (t, &inter) in row.iter().enumerate().take(self.tracks.len()) {
                    if inter == 0 || stable[k] != BACKGROUND_ID || taken[t] {
                        continue;
                    }
                    let union = masks.pixels(k as u8 + 1) + self.tracks[t].pixels - inter;
                    let iou = inter as f32 / union.max(1) as f32;
                    if iou >= self.config.min_iou && best.is_none_or(|(b, _, _)| iou > b) {
                        best = Some((iou, k, t));
                    }
                }
            }
            let Some((_, k, t)) = best else { break };
            stable[k] = self.tracks[t].id;
            taken[t] = true;
        }
    }

    /// Each mask still without an id that lies [`PIECE_SHARE`] on a taken track's last
    /// mask is a piece of that object.
    fn pieces(
        &self,
        overlap: &[[u32; MAX_TRACKS]; MAX_OBJECTS],
        masks: &Masks<W, H>,
        stable: &mut [u8; MAX_OBJECTS],
        taken: &[bool; MAX_TRACKS],
    ) {
        for (k, row) in overlap.iter().enumerate().take(masks.count()) {
            let own = masks.pixels(k as u8 + 1) as f32;
            let parent = (0..self.tracks.len())
                .filter(|&t| taken[t] && row[t] as f32 >= PIECE_SHARE * own)
                .max_by_key(|&t| row[t]);
            if let (BACKGROUND_ID, Some(t)) = (stable[k], parent) {
                stable[k] = self.tracks[t].id;
            }
        }
    }

    /// One mask without an id and one track seen in the frame before without a mask:
    /// the same object, when within [`LONE_REACH`] times the reach.
    fn lone(&self, centroids: &[[f32; 3]], stable: &mut [u8; MAX_OBJECTS], taken: &mut [bool; MAX_TRACKS]) {
        let mut masks = (0..centroids.len()).filter(|&k| stable[k] == BACKGROUND_ID);
        // `unseen` is counted after association: 0 here is "seen in the frame before".
        let mut tracks = (0..self.tracks.len()).filter(|&t| !taken[t] && self.tracks[t].unseen == 0);
        let (Some(k), None, Some(t), None) = (masks.next(), masks.next(), tracks.next(), tracks.next()) else { return };
        if distance(&centroids[k], &self.tracks[t].centroid) <= LONE_REACH * self.config.max_jump {
            stable[k] = self.tracks[t].id;
            taken[t] = true;
        }
    }

    /// Greedy by 3-D centroid distance, for the masks no track overlaps.
    fn by_centroid(&self, centroids: &[[f32; 3]], stable: &mut [u8; MAX_OBJECTS], taken: &mut [bool; MAX_TRACKS]) {
        loop {
            let mut best: Option<(f32, usize, usize)> = None;
            for (k, c) in centroids.iter().enumerate() {
                for (t, track) in self.tracks.iter().enumerate() {
                    if stable[k] != BACKGROUND_ID || taken[t] {
                        continue;
                    }
                    let d = distance(c, &track.centroid);
                    if d <= self.config.max_jump && best.is_none_or(|(b, _, _)| d < b) {
                        best = Some((d, k, t));
                    }
                }
            }
            let Some((_, k, t)) = best else { break };
            stable[k] = self.tracks[t].id;
            taken[t] = true;
        }
    }

    /// A new track; the oldest unseen one makes room when all are in use.
    fn start(&mut self, mut track: Track) -> u8 {
        if self.tracks.is_full()
            && let Some(i) = (0..self.tracks.len()).max_by_key(|&i| self.tracks[i].unseen)
        {
            self.tracks.swap_remove(i);
        }
        track.id = self.fresh_id();
        // Cannot fail: room was made above.
        let _ = self.tracks.push(track);
        track.id
    }

    /// The next id in 1..=254 that no track holds.
    fn fresh_id(&mut self) -> u8 {
        loop {
            let id = self.next_id;
            self.next_id = if self.next_id >= 254 { 1 } else { self.next_id + 1 };
            if !self.tracks.iter().any(|t| t.id == id) {
                return id;
            }
        }
    }
}

fn distance(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let d = (0..3).map(|i| (a[i] - b[i]) * (a[i] - b[i])).sum::<f32>().sqrt();
    if d.is_nan() { f32::INFINITY } else { d }
}

/// The mean camera-frame point of mask `id`'s pixels with depth (through the frame's
/// intrinsics); `None` when none has depth or the intrinsics are unset.
fn centroid<const W: usize, const H: usize>(
    frame: &CameraFrame<W, H>,
    masks: &Masks<W, H>,
    id: u8,
) -> Option<[f32; 3]> {
    let k = &frame.intrinsics;
    if !(k.fx > 0.0 && k.fy > 0.0) {
        return None;
    }
    let (mut sum, mut n) = ([0.0f32; 3], 0u32);
    for (v, row) in masks.instance.iter().enumerate() {
        for (u, &m) in row.iter().enumerate() {
            let d = frame.depth[v][u];
            if m == id && d > 0.0 {
                sum[0] += (u as f32 + 0.5 - k.cx) / k.fx * d;
                sum[1] += (v as f32 + 0.5 - k.cy) / k.fy * d;
                sum[2] += d;
                n += 1;
            }
        }
    }
    (n > 0).then(|| sum.map(|s| s / n as f32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::segmenter::{GivenMasks, Segmenter};
    use shared::Attributes;
    use shared::messages::{Intrinsics, ObjectEntry};

    const S: usize = 32;

    /// A frame 0.9 m deep whose objects are squares of side 4 at the given corners
    /// (ids 1, 2, ... in the external segmenter's numbering).
    fn frame(corners: &[(usize, usize)]) -> Box<CameraFrame<S, S>> {
        let mut f = Box::new(CameraFrame::<S, S>::zeroed());
        f.intrinsics = Intrinsics { fx: 40.0, fy: 40.0, cx: 16.0, cy: 16.0 };
        f.depth.as_flattened_mut().fill(0.9);
        let a = Attributes { colour: None, shape: None, size: None, material: None };
        for (k, &(u0, v0)) in corners.iter().enumerate() {
            f.objects.push(ObjectEntry::new(k as u8 + 1, &a)).unwrap();
            for row in &mut f.instance[v0..v0 + 4] {
                row[u0..u0 + 4].fill(k as u8 + 1);
            }
        }
        f
    }

    /// The stable ids of the masks of each frame in turn.
    fn track(frames: &[Box<CameraFrame<S, S>>], config: TrackerConfig) -> Vec<Vec<u8>> {
        let mut tracker = Tracker::<S, S>::new(config);
        let (mut masks, mut ids) = (Box::new(Masks::empty()), Box::new([[0u8; S]; S]));
        frames
            .iter()
            .map(|f| {
                GivenMasks.segment(f, &mut masks).unwrap();
                tracker.update(f, &masks, &mut ids)[..masks.count()].to_vec()
            })
            .collect()
    }

    #[test]
    fn an_object_moving_keeps_its_id_by_overlap_and_by_centroid() {
        let slow: Vec<_> = (0..10).map(|i| frame(&[(2 + i, 5), (20, 20)])).collect();
        assert!(track(&slow, TrackerConfig::ROBOT).iter().all(|ids| ids == &[1, 2]));
        // 5 pixels a frame at 0.9 m and 40 px of focal length: 11 cm a frame, no overlap,
        // beyond the reach of 6 cm, with another object standing still.
        let fast: Vec<_> = (0..3).map(|i| frame(&[(2 + 5 * i, 5), (20, 20)])).collect();
        assert_eq!(track(&fast, TrackerConfig::ROBOT), [[1, 2], [1, 2], [1, 2]], "the lone leap keeps it");
        let near = TrackerConfig { max_jump: 0.03, ..TrackerConfig::ROBOT };
        assert_eq!(track(&fast, near), [[1, 2], [3, 2], [4, 2]], "beyond three times the reach: a new id");
        // Two leaping at once: which is which is not guessed.
        let both: Vec<_> = (0..2).map(|i| frame(&[(2 + 5 * i, 5), (2 + 5 * i, 20)])).collect();
        assert_eq!(track(&both, TrackerConfig::ROBOT), [[1, 2], [3, 4]]);
        let reach = TrackerConfig { max_jump: 0.2, ..TrackerConfig::ROBOT };
        assert_eq!(track(&both, reach), [[1, 2], [1, 2]], "within reach the centroid keeps both");
    }

    #[test]
    fn a_hidden_object_gets_its_id_back_within_the_keep_time() {
        let mut frames = vec![frame(&[(4, 4), (20, 20)])];
        frames.extend((0..10).map(|_| frame(&[(20, 20)])));
        frames.push(frame(&[(4, 5), (20, 20)]));
        let ids = track(&frames, TrackerConfig::ROBOT);
        assert_eq!((ids[0].clone(), ids[5].clone(), ids[11].clone()), (vec![1, 2], vec![2], vec![1, 2]));
        let short = TrackerConfig { keep_frames: 5, ..TrackerConfig::ROBOT };
        assert_eq!(track(&frames, short)[11], [3, 2], "kept 5 frames, gone after 10: a new id");
    }

    /// A frame of one object given as rectangles (u, v, width, height), each a mask of
    /// its own (the pieces an occluder leaves), and a second object at (20, 20).
    fn pieces(rects: &[(usize, usize, usize, usize)]) -> Box<CameraFrame<S, S>> {
        let mut f = frame(&[(20, 20)]);
        let a = Attributes::default();
        for (k, &(u0, v0, w, h)) in rects.iter().enumerate() {
            let id = k as u8 + 2;
            f.objects.push(ObjectEntry::new(id, &a)).unwrap();
            for row in &mut f.instance[v0..v0 + h] {
                row[u0..u0 + w].fill(id);
            }
        }
        f
    }

    #[test]
    fn an_object_cut_in_two_for_a_while_is_whole_again_under_its_first_id() {
        let frames = [
            pieces(&[(4, 4, 8, 4)]),
            // A wall in front hides columns 7 and 8; then the right piece grows.
            pieces(&[(4, 4, 3, 4), (9, 4, 3, 4)]),
            pieces(&[(4, 4, 2, 4), (8, 4, 4, 4)]),
            pieces(&[(4, 4, 8, 4)]),
        ];
        let ids = track(&frames, TrackerConfig::ROBOT);
        assert_eq!(ids[0], [1, 2]);
        assert_eq!(ids[1], [1, 1, 2], "the pieces are one object");
        assert_eq!(ids[2], [1, 1, 2]);
        assert_eq!(ids[3], [1, 2]);
        // A new object beside one, not where it was, is not a piece of it.
        let beside = [pieces(&[(4, 4, 4, 4)]), pieces(&[(4, 4, 4, 4), (10, 4, 4, 4)])];
        assert_eq!(track(&beside, TrackerConfig::ROBOT)[1], [1, 3, 2]);
    }

    #[test]
    fn reset_forgets_the_tracks() {
        let f = frame(&[(4, 4)]);
        let mut tracker = Tracker::<S, S>::new(TrackerConfig::ROBOT);
        let (mut masks, mut ids) = (Box::new(Masks::empty()), Box::new([[0u8; S]; S]));
        GivenMasks.segment(&f, &mut masks).unwrap();
        tracker.update(&f, &masks, &mut ids);
        assert_eq!(tracker.in_view().collect::<Vec<_>>(), [1]);
        tracker.reset();
        assert_eq!(tracker.in_view().count(), 0);
        assert_eq!(tracker.update(&f, &masks, &mut ids)[0], 1);
    }

    #[test]
    fn a_held_object_carried_fast_and_hidden_is_followed_with_the_gripper() {
        // Carried 6 pixels a frame (13.5 cm at 0.9 m, beyond the reach), hidden behind
        // the forearm in the middle frame.
        let frames = [frame(&[(2, 5), (20, 24)]), frame(&[(20, 24)]), frame(&[(14, 5), (20, 24)])];
        assert_ne!(track(&frames, TrackerConfig::ROBOT)[2][0], 1, "unfollowed, the carried cube is new");
        let mut tracker = Tracker::<S, S>::new(TrackerConfig::ROBOT);
        let (mut masks, mut ids) = (Box::new(Masks::empty()), Box::new([[0u8; S]; S]));
        // The tool frame at the cube's centre, in camera coordinates.
        let at = |u: usize| [((u as f32 + 2.0) - 16.0) / 40.0 * 0.9, (7.0 - 16.0) / 40.0 * 0.9, 0.9];
        let mut seen = Vec::new();
        for (f, u) in frames.iter().zip([2, 8, 14]) {
            tracker.follow(Some(at(u)));
            GivenMasks.segment(f, &mut masks).unwrap();
            seen.push(tracker.update(f, &masks, &mut ids)[..masks.count()].to_vec());
        }
        assert_eq!(seen, [vec![1, 2], vec![2], vec![1, 2]], "followed, it keeps its id");
        assert_eq!(tracker.held(), Some(1), "the held track is the cube's");
        // Brought beside the other object (its track now nearer to the tool than the
        // hidden cube's), the cube is still the one carried.
        tracker.follow(Some(at(18)));
        let beside = frame(&[(20, 24)]);
        GivenMasks.segment(&beside, &mut masks).unwrap();
        tracker.update(&beside, &masks, &mut ids);
        assert_eq!(tracker.held(), Some(1));
        tracker.follow(None);
        assert_eq!(tracker.held(), None, "an open gripper holds nothing");
    }
}
