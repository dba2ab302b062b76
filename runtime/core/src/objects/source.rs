//! Where the perception cycle's objects come from (`perception.source`): the robot's own
//! [`DepthSegmenter`] and [`Tracker`] on the frame's colour and depth (the default on a
//! robot: a real camera sends nothing else), or the masks and labels an external
//! segmenter node sent in the frame's instance image and object table (as the paper's
//! robot had a Mask R-CNN). Either way the cycle gets one stable id per object and an
//! instance image of those ids (the segmenter's own, or the frame's, read in place). No
//! allocation after [`ObjectFinder::new`].

use core::fmt;

use shared::messages::{BACKGROUND_ID, CameraFrame, MAX_OBJECTS};
use shared::{Attributes, Capsule};

use crate::CameraPose;
use crate::explanation::explain::CapacityError;
use crate::objects::segmenter::{DepthSegmenter, Masks, SegmentFault, SegmenterConfig};
use crate::objects::self_filter::{Jaw, SelfFilter};
use crate::objects::tracker::{Tracker, TrackerConfig};

/// Which objects the cycle sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// The runtime's own segmenter and tracker; the objects are named by the model's
    /// heads. The frame's instance image and object table are not read.
    Segmenter {
        /// What the segmenter looks for.
        segmenter: SegmenterConfig,
        /// How its masks are followed across frames.
        tracker: TrackerConfig,
    },
    /// The frame's instance image and object table, from an external segmenter.
    Given,
}

impl Source {
    /// The robot's head camera (metres).
    pub const ROBOT: Source = Source::Segmenter { segmenter: SegmenterConfig::ROBOT, tracker: TrackerConfig::ROBOT };
    /// BlocksWorld scenes (decimetres).
    pub const BLOCKSWORLD: Source =
        Source::Segmenter { segmenter: SegmenterConfig::BLOCKSWORLD, tracker: TrackerConfig::BLOCKSWORLD };

    /// The configuration word: `"segmenter"` or `"given"`.
    pub const fn name(&self) -> &'static str {
        match self {
            Source::Segmenter { .. } => "segmenter",
            Source::Given => "given",
        }
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

// Built once at start-up and never moved by a cycle: its size costs nothing there.
#[allow(clippy::large_enum_variant)]
enum Finder<const S: usize> {
    Given,
    Segmenter {
        filter: SelfFilter<S, S>,
        segmenter: DepthSegmenter<S, S>,
        tracker: Tracker<S, S>,
        masks: Box<Masks<S, S>>,
        /// The stable id per pixel.
        instance: Box<[[u8; S]; S]>,
    },
}

/// One frame's objects from a [`Source`]: their stable ids, an instance image of those
/// ids, and the labels a given source sent.
pub struct ObjectFinder<const S: usize> {
    finder: Finder<S>,
    ids: [u8; MAX_OBJECTS],
    labels: [Option<Attributes>; MAX_OBJECTS],
    count: usize,
}

impl<const S: usize> ObjectFinder<S> {
    /// Start-up: every buffer is allocated here.
    pub fn new(source: Source) -> Self {
        let finder = match source {
            Source::Given => Finder::Given,
            Source::Segmenter { segmenter, tracker } => Finder::Segmenter {
                filter: SelfFilter::new(f64::from(segmenter.robot_padding)),
                segmenter: DepthSegmenter::new(segmenter),
                tracker: Tracker::new(tracker),
                masks: Box::new(Masks::empty()),
                instance: Box::new([[BACKGROUND_ID; S]; S]),
            },
        };
        ObjectFinder { finder, ids: [BACKGROUND_ID; MAX_OBJECTS], labels: [None; MAX_OBJECTS], count: 0 }
    }

    /// A new stream: the tracks of the last one are forgotten.
    pub fn restart(&mut self) {
        if let Finder::Segmenter { tracker, .. } = &mut self.finder {
            tracker.reset();
        }
        self.count = 0;
    }

    /// The robot's body (base-frame capsules at the arm's measured joints; the closed
    /// gripper's jaw, if given) and the head camera, for the frames found from now on: the segmenter does not see the
    /// body's pixels. A given source's masks come without the robot already.
    pub fn set_robot(&mut self, camera: &CameraPose, body: &[Capsule], jaw: Option<Jaw>) -> Result<(), CapacityError> {
        match &mut self.finder {
            Finder::Given => Ok(()),
            Finder::Segmenter { filter, .. } => filter.set_body(camera, body, jaw),
        }
    }

    /// No robot in the frames found from now on.
    pub fn clear_robot(&mut self) {
        if let Finder::Segmenter { filter, .. } = &mut self.finder {
            filter.clear_body();
        }
    }

    /// Finds the objects of a validated `frame`. On a fault no object is kept.
    pub fn find(&mut self, frame: &CameraFrame<S, S>) -> Result<(), SegmentFault> {
        self.count = 0;
        match &mut self.finder {
            Finder::Given => {
                for (k, e) in frame.objects.as_slice().iter().enumerate().take(MAX_OBJECTS) {
                    self.ids[k] = e.id;
                    // A validated frame's entries decode.
                    self.labels[k] = e.attributes();
                }
                self.count = frame.objects.as_slice().len().min(MAX_OBJECTS);
            }
            Finder::Segmenter { filter, segmenter, tracker, masks, instance } => {
                // Without a body there is nothing to take out: the segmenter's robot
                // passes (fingers, bridges) are not run for nothing.
                let in_view = !filter.body().is_empty();
                if in_view {
                    filter.mark(frame);
                }
                tracker.follow(filter.tool_in_camera());
                segmenter.segment_around(frame, in_view.then(|| filter.pixels()), masks)?;
                let stable = tracker.update(frame, masks, instance);
                // The pieces of one object share its id: each object once.
                for &id in &stable[..masks.count()] {
                    if !self.ids[..self.count].contains(&id) {
                        self.ids[self.count] = id;
                        self.count += 1;
                    }
                }
                self.labels[..self.count].fill(None);
            }
        }
        Ok(())
    }

    /// The objects' ids, in the order found.
    pub fn ids(&self) -> &[u8] {
        &self.ids[..self.count]
    }

    /// What a given source labelled object `k` (in [`Self::ids`] order); `None` from the
    /// segmenter, whose objects the model's heads name.
    pub fn labels(&self, k: usize) -> Option<Attributes> {
        self.labels[..self.count].get(k).copied().flatten()
    }

    /// Each pixel's object id in `frame` (the one [`Self::find`] last read),
    /// [`BACKGROUND_ID`] elsewhere: the segmenter's stable ids, or the frame's own
    /// instance image for a given source (read in place, not copied).
    pub fn instance<'a>(&'a self, frame: &'a CameraFrame<S, S>) -> &'a [[u8; S]; S] {
        match &self.finder {
            Finder::Given => &frame.instance,
            Finder::Segmenter { instance, .. } => instance,
        }
    }
}

#[cfg(test)]
mod tests {
    use shared::messages::{ObjectEntry, Stamp};
    use shared::{Colour, Shape};

    use super::*;

    const S: usize = 32;

    /// A table about 0.9 m off with a 6 x 6 block standing 3 cm on it at (`u`, 12).
    fn scene(u: usize, given_id: u8) -> Box<CameraFrame<S, S>> {
        let mut f = Box::new(CameraFrame::<S, S>::zeroed());
        f.stamp = Stamp::new(1, 1);
        for v in 0..S {
            for x in 0..S {
                f.depth[v][x] = 0.9 + 0.004 * v as f32;
                f.rgb[v][x] = [150, 140, 125];
            }
        }
        for v in 12..18 {
            for x in u..u + 6 {
                f.depth[v][x] -= 0.03;
                f.rgb[v][x] = [200, 30, 30];
                f.instance[v][x] = given_id;
            }
        }
        let a = Attributes { colour: Some(Colour::Red), shape: Some(Shape::Cube), ..Attributes::default() };
        f.objects.push(ObjectEntry::new(given_id, &a)).unwrap();
        f
    }

    #[test]
    fn the_segmenter_ignores_the_table_and_keeps_an_id_while_the_object_moves() {
        let mut finder = ObjectFinder::<S>::new(Source::ROBOT);
        let f = scene(8, 77);
        finder.find(&f).unwrap();
        assert_eq!(finder.ids().len(), 1);
        let id = finder.ids()[0];
        assert_ne!(id, 77, "the simulator's id is not read");
        assert_eq!(finder.labels(0), None, "nothing is labelled but by the heads");
        assert_eq!(finder.instance(&f)[14][10], id);
        assert_eq!(finder.instance(&f)[14][20], BACKGROUND_ID);
        finder.find(&scene(10, 78)).unwrap();
        assert_eq!(finder.ids(), [id], "a block moved by 2 pixels keeps its id");
        finder.restart();
        assert!(finder.ids().is_empty());
    }

    #[test]
    fn a_given_source_passes_on_the_table_and_its_masks() {
        let mut finder = ObjectFinder::<S>::new(Source::Given);
        let f = scene(8, 77);
        finder.find(&f).unwrap();
        assert_eq!(finder.ids(), [77]);
        assert_eq!(finder.labels(0).and_then(|a| a.colour), Some(Colour::Red));
        assert_eq!(finder.instance(&f)[14][10], 77);
        assert_eq!(Source::Given.name(), "given");
        assert_eq!(Source::ROBOT.to_string(), "segmenter");
    }

    #[test]
    fn an_object_cut_by_the_border_is_a_fault_and_keeps_no_object() {
        let mut finder = ObjectFinder::<S>::new(Source::ROBOT);
        finder.find(&scene(8, 77)).unwrap();
        assert!(matches!(finder.find(&scene(0, 77)), Err(SegmentFault::TouchesBorder { u: 0, .. })));
        assert!(finder.ids().is_empty());
    }
}
