//! The robot's own body taken out of the image before it is segmented (a self-filter,
//! as real systems run one): each pixel's depth is back-projected through the frame's
//! intrinsics and the head camera's pose, and the pixel is the robot's when that point
//! lies inside a capsule of the body grown by a padding. The capsules come from the
//! caller (the URDF's collision geometry placed by the arm's own forward kinematics at
//! the measured joint position, and the fingers at the commanded opening); what the
//! gripper holds is not part of the body and stays an object.
//!
//! A closed gripper's fingers lie on the sides of what they hold, so where they are
//! depends on its width, which the arm's joints do not say. The caller may give the
//! jaw instead: the box the fingers can be in. Its pixels are not taken from the
//! image; a region the segmenter finds almost wholly inside it is a finger and is
//! dropped, while a held object, wider than a finger is thick, reaches out of it.
//! Fixed capacity; no allocation after [`SelfFilter::new`].

use heapless::Vec as HVec;
use shared::Capsule;
use shared::messages::CameraFrame;

use crate::CameraPose;
use crate::explanation::explain::CapacityError;

/// Most capsules a body may have.
pub const BODY_CAPACITY: usize = 8;

/// A box in the base frame: centre, unit axes and half extents along them (m), its
/// margins included (the filter's padding does not grow it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jaw {
    /// Centre.
    pub centre: [f64; 3],
    /// Unit axes.
    pub axes: [[f64; 3]; 3],
    /// Half extents along the axes.
    pub half: [f64; 3],
    /// The tool frame's origin, where what the fingers hold is centred.
    pub tool: [f64; 3],
}

impl Jaw {
    /// Whether `p` lies within the box grown by `padding`.
    pub fn contains(&self, p: [f64; 3], padding: f64) -> bool {
        let d = [p[0] - self.centre[0], p[1] - self.centre[1], p[2] - self.centre[2]];
        self.axes.iter().zip(self.half).all(|(a, h)| (d[0] * a[0] + d[1] * a[1] + d[2] * a[2]).abs() <= h + padding)
    }
}

/// The robot pixels of a frame, for the segmenter: the body's (never an object's) and
/// the jaw's (a region almost wholly there is a finger).
#[derive(Clone, Copy, Debug)]
pub struct RobotPixels<'a> {
    /// The body's pixels, row-major.
    pub body: &'a [bool],
    /// The jaw's pixels, row-major.
    pub jaw: &'a [bool],
}

/// The robot's body as the camera sees it, and which pixels of the last frame it covers.
pub struct SelfFilter<const W: usize, const H: usize> {
    camera: Option<CameraPose>,
    padding: f64,
    body: HVec<Capsule, BODY_CAPACITY>,
    jaw: Option<Jaw>,
    robot: Box<[bool]>,
    in_jaw: Box<[bool]>,
    count: usize,
}

impl<const W: usize, const H: usize> SelfFilter<W, H> {
    /// A filter that grows every capsule by `padding` (m): it covers what the joint
    /// readings' error, the frame's age and the depth noise move the body by.
    pub fn new(padding: f64) -> Self {
        SelfFilter {
            camera: None,
            padding,
            body: HVec::new(),
            jaw: None,
            robot: vec![false; W * H].into_boxed_slice(),
            in_jaw: vec![false; W * H].into_boxed_slice(),
            count: 0,
        }
    }

    /// The body and the camera for the next frames; refuses more than
    /// [`BODY_CAPACITY`] capsules (the body is then empty, so nothing is filtered and
    /// the arm, if in view, makes the segmenter refuse the frame).
    pub fn set_body(&mut self, camera: &CameraPose, body: &[Capsule], jaw: Option<Jaw>) -> Result<(), CapacityError> {
        self.body.clear();
        self.camera = Some(*camera);
        self.jaw = jaw;
        if body.len() > BODY_CAPACITY {
            return Err(CapacityError::Body(BODY_CAPACITY));
        }
        // Within capacity, checked above.
        let _ = self.body.extend_from_slice(body);
        Ok(())
    }

    /// No body in view (a frame without the robot, or no joint reading yet).
    pub fn clear_body(&mut self) {
        self.body.clear();
        self.jaw = None;
    }

    /// The capsules set.
    pub fn body(&self) -> &[Capsule] {
        &self.body
    }

    /// Where the closed gripper's tool frame is in camera coordinates (x right, y down,
    /// z along the optical axis), if the body has a jaw: what the tracker follows.
    pub fn tool_in_camera(&self) -> Option<[f32; 3]> {
        let (camera, jaw) = (self.camera?, self.jaw?);
        Some(camera.to_camera(jaw.tool).map(|v| v as f32))
    }

    /// Marks the pixels of `frame` the body covers; returns how many.
    pub fn mark(&mut self, frame: &CameraFrame<W, H>) -> usize {
        self.robot.fill(false);
        self.in_jaw.fill(false);
        self.count = 0;
        let Some(camera) = self.camera.filter(|_| !self.body.is_empty()) else { return 0 };
        let k = &frame.intrinsics;
        if let Some(jaw) = self.jaw {
            self.mark_jaw(&camera, frame, &jaw);
        }
        for c in &self.body {
            let [u0, v0, u1, v1] = camera.pixel_rect::<W, H>(k, &c.padded(self.padding));
            for v in v0..v1 {
                for u in u0..u1 {
                    let i = v * W + u;
                    let d = f64::from(frame.depth[v][u]);
                    // A pixel with no depth return (or a NaN the frame check refused) has no point.
                    if self.robot[i] || d.is_nan() || d <= 0.0 {
                        continue;
                    }
                    if c.contains(camera.point(k, u, v, d), self.padding) {
                        self.robot[i] = true;
                        self.count += 1;
                    }
                }
            }
        }
        self.count
    }

    fn mark_jaw(&mut self, camera: &CameraPose, frame: &CameraFrame<W, H>, jaw: &Jaw) {
        let k = &frame.intrinsics;
        // The box's bounding sphere as a capsule of no length bounds its pixels.
        let r = (jaw.half[0] * jaw.half[0] + jaw.half[1] * jaw.half[1] + jaw.half[2] * jaw.half[2]).sqrt();
        let bound = Capsule { a: jaw.centre, b: jaw.centre, radius: r };
        let [u0, v0, u1, v1] = camera.pixel_rect::<W, H>(k, &bound);
        for v in v0..v1 {
            for u in u0..u1 {
                let d = f64::from(frame.depth[v][u]);
                if d > 0.0 && jaw.contains(camera.point(k, u, v, d), 0.0) {
                    self.in_jaw[v * W + u] = true;
                }
            }
        }
    }

    /// The last marked frame's robot pixels, row-major.
    pub fn robot(&self) -> &[bool] {
        &self.robot
    }

    /// The last marked frame's robot pixels and jaw pixels, for the segmenter.
    pub fn pixels(&self) -> RobotPixels<'_> {
        RobotPixels { body: &self.robot, jaw: &self.in_jaw }
    }

    /// How many pixels the last marked frame gave the robot.
    pub fn count(&self) -> usize {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use shared::messages::{Frame64, Intrinsics};

    use super::*;

    /// Looking straight along +x from 1 m up at a wall 2 m off; a bar 0.05 m thick
    /// across the view 1 m off, and a block at the wall.
    fn frame() -> Box<Frame64> {
        let mut f = Box::new(Frame64::zeroed());
        f.intrinsics = Intrinsics { fx: 32.0, fy: 32.0, cx: 32.0, cy: 32.0 };
        for v in 0..64 {
            for u in 0..64 {
                let y = (v as f32 + 0.5 - 32.0) / 32.0;
                f.depth[v][u] = if y.abs() < 0.05 { 1.0 } else { 2.0 };
            }
        }
        f
    }

    #[test]
    fn the_bar_is_the_robot_and_what_is_behind_or_beside_it_is_not() {
        let cam = CameraPose::look_at([0.0, 0.0, 1.0], [1.0, 0.0, 1.0]).unwrap();
        let bar = Capsule { a: [1.0, -2.0, 1.0], b: [1.0, 2.0, 1.0], radius: 0.05 };
        let mut filter = SelfFilter::<64, 64>::new(0.01);
        let f = frame();
        assert_eq!(filter.mark(&f), 0, "no body set: nothing is the robot's");
        filter.set_body(&cam, &[bar], None).unwrap();
        let n = filter.mark(&f);
        let rows: Vec<usize> = (0..64).filter(|&v| filter.robot()[v * 64 + 10]).collect();
        assert_eq!(rows, [30, 31, 32, 33], "the bar's rows, no more");
        assert_eq!(n, 4 * 64);
        // A pixel that sees the wall through the bar's silhouette is not the robot's.
        let mut g = frame();
        g.depth[32][40] = 2.0;
        filter.mark(&g);
        assert!(!filter.robot()[32 * 64 + 40], "a point 1 m behind the bar");
        let too_many = [bar; BODY_CAPACITY + 1];
        assert_eq!(filter.set_body(&cam, &too_many, None), Err(CapacityError::Body(BODY_CAPACITY)));
        assert_eq!(filter.mark(&f), 0, "a refused body filters nothing");
    }
}
