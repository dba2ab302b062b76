//! How well a segmenter finds the objects of a demo set's frames, scored against the
//! simulator's truth (#26): each demo is rendered twice from the same scenes, once with
//! the camera's noise (what the segmenter sees: depth noise, lost depth at edges, colour
//! noise) and once clean (the exact instance image, the truth). The masks an external
//! segmenter would send (the noisy instance image, `perception.source = "given"`) are
//! scored beside it on the same frames.
//!
//! Per frame, truth objects (at least the segmenter's `min_pixels` visible) and masks
//! are matched one to one, greedily by IoU. `mean_iou` averages the matched IoU over
//! truth objects (0 for one left unmatched and for every object of a faulted frame);
//! `object_recall` is the fraction of truth objects matched at IoU >= 0.5,
//! `object_precision` the fraction of masks that are. Both sources' masks go through
//! the same [`Tracker`] (reset per demo); an id switch is a truth object matched to a
//! mask whose stable id differs from the one it was last matched to in that demo.

use std::collections::BTreeMap;

use runtime_core::{
    CameraPose, DepthSegmenter, GivenMasks, Jaw, Masks, Model, Named, Segmenter, SegmenterConfig, SelfFilter, Tracker,
    TrackerConfig,
};
use serde::Serialize;
use shared::dataset::{Frame, ObjectRecord};
use shared::messages::{CameraFrame, MAX_OBJECTS, ObjectEntry};
use shared::{Attributes, Capsule};

use crate::camera_frame::copy_image;
use crate::robot_model::{MODEL_GROUPS, MODEL_SIDE};
use world::Camera;
use world::Domain;
use world::SensorNoise;
use world::{DemosError, SetOptions, demo_count, record_one};

/// IoU at which a mask counts as finding its object.
pub const MATCH_IOU: f32 = 0.5;

/// One segmenter's scores over a set.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DetectionScore {
    /// Frames scored.
    pub frames: usize,
    /// Truth objects in them.
    pub truth_objects: usize,
    /// Masks the segmenter gave.
    pub masks: usize,
    /// Mean matched IoU per truth object.
    pub mean_iou: f32,
    /// Truth objects matched at IoU >= 0.5.
    pub object_recall: f32,
    /// Masks matched at IoU >= 0.5.
    pub object_precision: f32,
    /// Times a truth object's matched mask changed stable id (the tracker's), per 100
    /// frames.
    pub id_switches_per_100_frames: f32,
    /// With a model: per attribute, the fraction of matched objects its head names right.
    pub attribute_accuracy: BTreeMap<String, f32>,
    /// With a model: the fraction of matched objects (whose colour and shape no other
    /// object of the frame shares) that their colour and shape resolve to
    /// ([`runtime_core::ground`] over the heads' names); NaN without one.
    pub grounding_accuracy: f32,
    /// Frames refused, by fault.
    pub faults: BTreeMap<String, usize>,
    /// Frames in which the truth itself has an object cut by the image border (a pixel
    /// of it on the first or last row or column): what `TouchesBorder` refuses when the
    /// segmenter is right, so the two counts tell a cut object from a false alarm.
    pub truth_cut_frames: usize,
    /// `TouchesBorder` refusals of frames whose truth has no object cut by the border.
    pub border_false_alarms: usize,
}

/// The segmenter and the given masks on one set.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DetectionReport {
    /// The set: kind, seed, side, noise level.
    pub set: String,
    /// [`DepthSegmenter`] with [`SegmenterConfig::ROBOT`].
    pub segmenter: DetectionScore,
    /// The noisy instance image as an external segmenter sends it.
    pub given: DetectionScore,
    /// The segmenter per behaviour, over all its frames and over the last
    /// [`END_FRAMES`] of each demo (where the cube sits on or in its referent), without
    /// naming.
    pub by_behaviour: BTreeMap<String, DetectionScore>,
}

/// The frames at a demo's end scored apart.
pub const END_FRAMES: usize = 10;

#[derive(Default)]
struct Tally {
    frames: usize,
    truth: usize,
    masks: usize,
    iou_sum: f64,
    found: usize,
    masks_found: usize,
    switches: usize,
    /// Per attribute: (right, named) over matched objects.
    attributes: BTreeMap<String, (usize, usize)>,
    /// (right, tried) descriptions resolved.
    grounded: (usize, usize),
    /// The stable id each truth id was last matched to, this demo.
    last: BTreeMap<u8, u8>,
    faults: BTreeMap<String, usize>,
    truth_cut: usize,
    border_false_alarms: usize,
}

impl Tally {
    fn score(&self) -> DetectionScore {
        let frac = |a: usize, b: usize| if b == 0 { f32::NAN } else { a as f32 / b as f32 };
        DetectionScore {
            frames: self.frames,
            truth_objects: self.truth,
            masks: self.masks,
            mean_iou: if self.truth == 0 { f32::NAN } else { (self.iou_sum / self.truth as f64) as f32 },
            object_recall: frac(self.found, self.truth),
            object_precision: frac(self.masks_found, self.masks),
            id_switches_per_100_frames: 100.0 * frac(self.switches, self.frames),
            attribute_accuracy: self.attributes.iter().map(|(k, &(r, n))| (k.clone(), frac(r, n))).collect(),
            grounding_accuracy: frac(self.grounded.0, self.grounded.1),
            faults: self.faults.clone(),
            truth_cut_frames: self.truth_cut,
            border_false_alarms: self.border_false_alarms,
        }
    }

    /// Adds one frame: `truth` ids per pixel, `masks` the segmenter's (`Err`: faulted)
    /// with the tracker's stable id per mask.
    fn add(
        &mut self,
        truth: &[u8],
        masks: Result<(&Masks<MODEL_SIDE, MODEL_SIDE>, [u8; MAX_OBJECTS]), String>,
        min_pixels: u32,
    ) -> Vec<(u8, u8)> {
        self.frames += 1;
        let mut truth_pixels = [0u32; 256];
        truth.iter().for_each(|&t| truth_pixels[usize::from(t)] += 1);
        let objects: Vec<u8> = (1..=255u8).filter(|&t| truth_pixels[usize::from(t)] >= min_pixels.max(1)).collect();
        self.truth += objects.len();
        let cut = cut_by_border(truth, MODEL_SIDE);
        self.truth_cut += usize::from(cut);
        let (masks, stable) = match masks {
            Ok(m) => m,
            Err(fault) => {
                self.border_false_alarms += usize::from(!cut && fault == "TouchesBorder");
                *self.faults.entry(fault).or_default() += 1;
                return Vec::new();
            }
        };
        self.masks += masks.count();
        let mut overlap = vec![[0u32; MAX_OBJECTS + 1]; 256];
        for (&t, &m) in truth.iter().zip(masks.instance.as_flattened()) {
            overlap[usize::from(t)][usize::from(m).min(MAX_OBJECTS)] += 1;
        }
        let mut pairs = Vec::new();
        for &t in &objects {
            for m in 1..=masks.count() as u8 {
                let inter = overlap[usize::from(t)][usize::from(m)];
                if inter > 0 {
                    let union = truth_pixels[usize::from(t)] + masks.pixels(m) - inter;
                    pairs.push((inter as f32 / union as f32, t, m));
                }
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let (mut used_t, mut used_m, mut matched) = (Vec::new(), Vec::new(), Vec::new());
        for (iou, t, m) in pairs {
            if used_t.contains(&t) || used_m.contains(&m) {
                continue;
            }
            used_t.push(t);
            used_m.push(m);
            self.iou_sum += f64::from(iou);
            if iou >= MATCH_IOU {
                self.found += 1;
                self.masks_found += 1;
                let id = stable[usize::from(m) - 1];
                if self.last.insert(t, id).is_some_and(|before| before != id) {
                    self.switches += 1;
                }
                matched.push((t, id));
            }
        }
        matched
    }

    /// Names every object of `ids` with the model's heads and scores the names of the
    /// `matched` (truth id, stable id) pairs against `truth`'s records; each matched
    /// object whose colour and shape no other truth object shares is looked for by them.
    fn name(
        &mut self,
        naming: &mut Naming<'_>,
        frame: &CameraFrame<MODEL_SIDE, MODEL_SIDE>,
        ids: &[[u8; MODEL_SIDE]; MODEL_SIDE],
        matched: &[(u8, u8)],
        truth: &[ObjectRecord],
    ) {
        let max_depth = runtime_core::max_depth(frame);
        let mut named = Vec::new();
        let mut in_view: Vec<u8> = ids.as_flattened().iter().copied().filter(|&i| i != 0).collect();
        in_view.sort_unstable();
        in_view.dedup();
        for id in in_view {
            runtime_core::fill_input_from(frame, ids, id, max_depth, &mut naming.input);
            let z = naming.model.encode(&naming.input);
            named.push(Named::read(naming.model, id, &z));
        }
        for &(t, id) in matched {
            let (Some(rec), Some(n)) = (truth.iter().find(|o| o.id == t), named.iter().find(|n| n.id == id)) else {
                continue;
            };
            let a = &n.attributes;
            let heads = [
                ("colour", a.colour.map(|c| c == rec.colour)),
                ("shape", a.shape.map(|s| s == rec.shape)),
                ("size", a.size.map(|s| s == rec.size)),
                ("material", a.material.map(|m| m == rec.material)),
            ];
            for (name, right) in heads {
                if let Some(right) = right {
                    let e = self.attributes.entry(name.to_string()).or_default();
                    e.0 += usize::from(right);
                    e.1 += 1;
                }
            }
            let alike = truth.iter().filter(|o| o.colour == rec.colour && o.shape == rec.shape).count();
            if alike == 1 {
                let want = Attributes { colour: Some(rec.colour), shape: Some(rec.shape), ..Attributes::default() };
                self.grounded.1 += 1;
                self.grounded.0 += usize::from(runtime_core::ground(&want, &named) == Ok(id));
            }
        }
    }
}

/// Whether an object of the `side` x `side` instance image `truth` has a pixel on its
/// border.
pub(crate) fn cut_by_border(truth: &[u8], side: usize) -> bool {
    let last = side - 1;
    (0..side)
        .any(|i| [truth[i], truth[last * side + i], truth[i * side], truth[i * side + last]].iter().any(|&t| t != 0))
}

/// The robot's segmenter and tracker run beside a live run's runtime on the frames it
/// is sent, scored against the simulator's exact instance image of each (what
/// `hil-sim run --report` carries as `detection`): the runtime's parts and
/// configuration ([`SegmenterConfig::ROBOT`], [`TrackerConfig::ROBOT`]), restarted
/// with each new world as the runtime's are, and with a model the heads' names too.
pub struct LiveDetection {
    filter: SelfFilter<MODEL_SIDE, MODEL_SIDE>,
    segmenter: DepthSegmenter<MODEL_SIDE, MODEL_SIDE>,
    tracker: Tracker<MODEL_SIDE, MODEL_SIDE>,
    masks: Box<Masks<MODEL_SIDE, MODEL_SIDE>>,
    ids: Box<[[u8; MODEL_SIDE]; MODEL_SIDE]>,
    tally: Tally,
    model: Option<Model<MODEL_SIDE, MODEL_GROUPS>>,
    input: Vec<f32>,
}

impl LiveDetection {
    /// A scorer; with `model`, the heads name what is found.
    pub fn new(model: Option<Model<MODEL_SIDE, MODEL_GROUPS>>) -> LiveDetection {
        LiveDetection {
            filter: SelfFilter::new(f64::from(SegmenterConfig::ROBOT.robot_padding)),
            segmenter: DepthSegmenter::new(SegmenterConfig::ROBOT),
            tracker: Tracker::new(TrackerConfig::ROBOT),
            masks: Box::new(Masks::empty()),
            ids: Box::new([[0; MODEL_SIDE]; MODEL_SIDE]),
            tally: Tally::default(),
            model,
            input: vec![0.0; Model::<MODEL_SIDE, MODEL_GROUPS>::INPUT_LEN],
        }
    }

    /// A new world: the tracks of the last one are forgotten.
    pub fn restart(&mut self) {
        self.tracker.reset();
        self.tally.last.clear();
    }

    /// Scores `frame` (as sent) against `truth`, its exact instance image, and `objects`,
    /// the scene's records.
    /// `robot` is the runtime's idea of the arm in view, for the self-filter (its
    /// body's capsules at the measured joints, and the closed gripper's jaw).
    pub fn add(
        &mut self,
        frame: &CameraFrame<MODEL_SIDE, MODEL_SIDE>,
        truth: &[u8],
        objects: &[ObjectRecord],
        robot: Option<(&CameraPose, &[Capsule], Option<Jaw>)>,
    ) {
        match robot {
            // The runtime's own body is within the filter's capacity.
            Some((camera, body, jaw)) => {
                let _ = self.filter.set_body(camera, body, jaw);
            }
            None => self.filter.clear_body(),
        }
        self.filter.mark(frame);
        self.tracker.follow(self.filter.tool_in_camera());
        let (segmenter, pixels) = (&mut self.segmenter, self.filter.pixels());
        let r = objects_of(
            |m| segmenter.segment_around(frame, Some(pixels), m),
            &mut self.tracker,
            frame,
            &mut self.masks,
            &mut self.ids,
        );
        let ok = r.is_ok();
        let matched = self.tally.add(truth, r, SegmenterConfig::ROBOT.min_pixels);
        if let (true, Some(model)) = (ok, self.model.as_mut()) {
            let mut naming = Naming { model, input: std::mem::take(&mut self.input) };
            self.tally.name(&mut naming, frame, &self.ids, &matched, objects);
            self.input = naming.input;
        }
    }

    /// The scores so far.
    pub fn score(&self) -> DetectionScore {
        self.tally.score()
    }
}

/// `frame`'s objects as the runtime sees them: `source`'s masks through `tracker`, then
/// one mask per stable id (an object's pieces together) in `masks`, with each mask's
/// stable id, and the stable ids per pixel in `ids`; a fault by its name.
fn objects_of<'m>(
    segment: impl FnOnce(&mut Masks<MODEL_SIDE, MODEL_SIDE>) -> Result<(), runtime_core::SegmentFault>,
    tracker: &mut Tracker<MODEL_SIDE, MODEL_SIDE>,
    frame: &CameraFrame<MODEL_SIDE, MODEL_SIDE>,
    masks: &'m mut Masks<MODEL_SIDE, MODEL_SIDE>,
    ids: &mut [[u8; MODEL_SIDE]; MODEL_SIDE],
) -> Result<(&'m Masks<MODEL_SIDE, MODEL_SIDE>, [u8; MAX_OBJECTS]), String> {
    segment(masks).map_err(|e| e.name().to_string())?;
    tracker.update(frame, masks, ids);
    let (objects, stable) = Masks::of_ids(ids).map_err(|e| e.name().to_string())?;
    *masks = objects;
    Ok((masks, stable))
}

/// What naming needs: the model and an input buffer.
struct Naming<'m> {
    model: &'m mut Model<MODEL_SIDE, MODEL_GROUPS>,
    input: Vec<f32>,
}

/// A recorded frame as the camera would send it: the image, and an object table of the
/// ids its instance image shows.
fn fill_frame_from(f: &mut CameraFrame<MODEL_SIDE, MODEL_SIDE>, frame: &Frame) {
    f.reset();
    for o in frame.objects.iter().filter(|o| frame.image.instance.contains(&o.id)) {
        let _ = f.objects.push(ObjectEntry::new(o.id, &o.attributes()));
    }
    copy_image(f, &frame.image);
}

/// The truth id of each stable id that [`DepthSegmenter`] and [`Tracker`] (the robot's
/// configurations, from a reset) give a demonstration's `frames`: the truth object its
/// masks overlapped most over the whole demonstration. A runtime whose
/// `perception.source` is `"segmenter"` runs the same deterministic parts on the same
/// frames from the same reset (a new stream per demonstration), so this reads its ids
/// as the truth's, to score a plan it explains in its own ids. An id that never
/// overlapped a truth object (a spurious region) is absent.
pub fn truth_ids_of_tracks(frames: &[Frame]) -> BTreeMap<u8, u8> {
    let mut segmenter = DepthSegmenter::<MODEL_SIDE, MODEL_SIDE>::new(SegmenterConfig::ROBOT);
    let mut tracker = Tracker::<MODEL_SIDE, MODEL_SIDE>::new(TrackerConfig::ROBOT);
    let mut frame = Box::new(CameraFrame::<MODEL_SIDE, MODEL_SIDE>::zeroed());
    let mut masks = Box::new(Masks::<MODEL_SIDE, MODEL_SIDE>::empty());
    let mut ids = Box::new([[0u8; MODEL_SIDE]; MODEL_SIDE]);
    let intrinsics = Camera::for_domain(Domain::Robot, MODEL_SIDE, MODEL_SIDE).intrinsics;
    let mut overlap: BTreeMap<(u8, u8), u32> = BTreeMap::new();
    for f in frames {
        fill_frame_from(&mut frame, f);
        frame.intrinsics = intrinsics;
        if segmenter.segment(&frame, &mut masks).is_err() {
            continue;
        }
        tracker.update(&frame, &masks, &mut ids);
        for (&stable, &truth) in ids.as_flattened().iter().zip(&f.image.instance) {
            if stable != 0 && truth != 0 {
                *overlap.entry((stable, truth)).or_default() += 1;
            }
        }
    }
    let mut best: BTreeMap<u8, (u32, u8)> = BTreeMap::new();
    for (&(stable, truth), &n) in &overlap {
        let e = best.entry(stable).or_insert((0, 0));
        if n > e.0 {
            *e = (n, truth);
        }
    }
    best.into_iter().map(|(stable, (_, truth))| (stable, truth)).collect()
}

/// Scores [`DepthSegmenter`] (with `config`) and the given masks on the first
/// `max_demos` demos of the set `o` describes (its noise is the camera's; the truth is
/// rendered clean).
pub fn score_set(
    o: &SetOptions,
    config: SegmenterConfig,
    tracking: TrackerConfig,
    model: Option<&mut Model<MODEL_SIDE, MODEL_GROUPS>>,
    max_demos: usize,
) -> Result<DetectionReport, DemosError> {
    let demos: Vec<usize> = (0..demo_count(o).min(max_demos)).collect();
    score_demos(o, &demos, config, tracking, model)
}

/// [`score_set`] on the demos of the set numbered `demos`.
pub fn score_demos(
    o: &SetOptions,
    demos: &[usize],
    config: SegmenterConfig,
    tracking: TrackerConfig,
    model: Option<&mut Model<MODEL_SIDE, MODEL_GROUPS>>,
) -> Result<DetectionReport, DemosError> {
    let naming = model.map(|model| Naming { model, input: vec![0.0; Model::<MODEL_SIDE, MODEL_GROUPS>::INPUT_LEN] });
    if o.side != MODEL_SIDE {
        return Err(DemosError::Options(format!("detection is scored at {MODEL_SIDE} x {MODEL_SIDE}, not {}", o.side)));
    }
    let clean = SetOptions { noise: SensorNoise::CLEAN, ..o.clone() };
    let mut scoring = Scoring {
        config,
        segmenter: DepthSegmenter::new(config),
        frame: Box::new(CameraFrame::zeroed()),
        masks: Box::new(Masks::empty()),
        tallies: [Tally::default(), Tally::default()],
        trackers: [Tracker::new(tracking), Tracker::new(tracking)],
        // The runtime's self-filter, with its body where the set shows the arm.
        filter: SelfFilter::new(f64::from(config.robot_padding)),
        body: demo_body(o)?,
        ids: Box::new([[0u8; MODEL_SIDE]; MODEL_SIDE]),
        intrinsics: Camera::for_domain(Domain::of_set(o.kind), MODEL_SIDE, MODEL_SIDE).intrinsics,
        by: BTreeMap::new(),
        naming,
    };
    for &index in demos {
        let (seen, info) = record_one(o, index)?;
        let (truth, _) = record_one(&clean, index)?;
        for (tally, tracker) in scoring.tallies.iter_mut().zip(scoring.trackers.iter_mut()) {
            tally.last.clear();
            tracker.reset();
        }
        let behaviour = info.behaviour.to_string();
        let keys = [behaviour.clone(), format!("{behaviour}, last {END_FRAMES} frames")];
        scoring.by.values_mut().for_each(|t| t.last.clear());
        // The arm's joints each frame, as the recorder placed it (the runtime's reading).
        let joints = if o.arm.is_some() { crate::ik_arm::arm_joints(&seen) } else { Vec::new() };
        for (i, (f, t)) in seen.iter().zip(&truth).enumerate() {
            let keys = if i + END_FRAMES >= seen.len() { &keys[..] } else { &keys[..1] };
            scoring.frame(f, t, joints.get(i), keys);
        }
    }
    let set = format!("{} seed {} at {} x {}, noise {}", o.kind, o.seed, o.side, o.side, o.noise.level);
    let by_behaviour = scoring.by.iter().map(|(k, t)| (k.clone(), t.score())).collect();
    let [seg, given] = &scoring.tallies;
    Ok(DetectionReport { set, segmenter: seg.score(), given: given.score(), by_behaviour })
}

/// The robot's body model and the camera's pose, where the set shows the arm.
fn demo_body(o: &SetOptions) -> Result<Option<(runtime::BodyModel, CameraPose)>, DemosError> {
    if o.arm.is_none() {
        return Ok(None);
    }
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO)
        .map_err(|e| DemosError::Options(format!("the shipped PR2 description: {e}")))?;
    let camera = Camera::for_domain(Domain::Robot, MODEL_SIDE, MODEL_SIDE).pose();
    Ok(Some((runtime::BodyModel::new(arm), camera)))
}

/// One scoring run's state: the segmenter and the given masks side by side (tally and
/// tracker 0 and 1), the self-filter, and the segmenter's tallies per behaviour.
struct Scoring<'m> {
    config: SegmenterConfig,
    segmenter: DepthSegmenter<MODEL_SIDE, MODEL_SIDE>,
    frame: Box<CameraFrame<MODEL_SIDE, MODEL_SIDE>>,
    masks: Box<Masks<MODEL_SIDE, MODEL_SIDE>>,
    tallies: [Tally; 2],
    trackers: [Tracker<MODEL_SIDE, MODEL_SIDE>; 2],
    filter: SelfFilter<MODEL_SIDE, MODEL_SIDE>,
    body: Option<(runtime::BodyModel, CameraPose)>,
    ids: Box<[[u8; MODEL_SIDE]; MODEL_SIDE]>,
    intrinsics: shared::messages::Intrinsics,
    by: BTreeMap<String, Tally>,
    naming: Option<Naming<'m>>,
}

impl Scoring<'_> {
    /// One frame `f` (its clean truth `t`, the arm at `joints`): the body filtered, then
    /// each source segmented, tracked and scored (the segmenter's also under `keys`).
    fn frame(&mut self, f: &Frame, t: &Frame, joints: Option<&[f64; shared::messages::JOINTS]>, keys: &[String]) {
        fill_frame_from(&mut self.frame, f);
        self.frame.intrinsics = self.intrinsics;
        match (&mut self.body, joints) {
            (Some((b, camera)), Some(q)) => {
                let (capsules, jaw) = b.place(q, shared::messages::Gripper::Closed);
                // The runtime's own body is within the filter's capacity.
                let _ = self.filter.set_body(camera, capsules, jaw);
            }
            _ => self.filter.clear_body(),
        }
        self.filter.mark(&self.frame);
        self.trackers[0].follow(self.filter.tool_in_camera());
        let min_pixels = self.config.min_pixels;
        for k in 0..2 {
            let (frame, masks, ids) = (&*self.frame, &mut *self.masks, &mut *self.ids);
            let tracker = &mut self.trackers[k];
            let r = if k == 0 {
                let pixels = self.filter.pixels();
                objects_of(|m| self.segmenter.segment_around(frame, Some(pixels), m), tracker, frame, masks, ids)
            } else {
                objects_of(|m| GivenMasks.segment(frame, m), tracker, frame, masks, ids)
            };
            let ok = r.is_ok();
            if k == 0 {
                for key in keys {
                    self.by.entry(key.clone()).or_default().add(&t.image.instance, r.clone(), min_pixels);
                }
            }
            let matched = self.tallies[k].add(&t.image.instance, r, min_pixels);
            if let (true, Some(n)) = (ok, self.naming.as_mut()) {
                self.tallies[k].name(n, &self.frame, &self.ids, &matched, &t.objects);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_are_read_as_the_truth_objects_they_cover() {
        let o = SetOptions::new(shared::dataset::SetKind::Robot, 11, MODEL_SIDE).with_noise(SensorNoise::LIVE);
        let (frames, _) = record_one(&o, 0).unwrap();
        let map = truth_ids_of_tracks(&frames);
        let id_of = |truth: u8| map.iter().find(|&(_, &t)| t == truth).map(|(&s, _)| s);
        let (one, two) = (id_of(1).expect("no track on object 1"), id_of(2).expect("no track on object 2"));
        assert_ne!(one, two, "{map:?}");
        // The same frames with the truth's ids swapped: the same tracks, read the other way.
        let mut swapped = frames.clone();
        for f in &mut swapped {
            f.image.instance.iter_mut().for_each(|t| *t = [0, 2, 1].get(usize::from(*t)).copied().unwrap_or(*t));
        }
        let back = truth_ids_of_tracks(&swapped);
        assert_eq!((back[&one], back[&two]), (2, 1), "{back:?}");
    }
}
