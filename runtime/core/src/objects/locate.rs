//! Where an object is, from the depth the camera measured of it: its masked pixels
//! back-projected through the frame's intrinsics and the head camera's pose, averaged.
//! The point is the centroid of the surface the camera sees, so it lies a little
//! toward the camera from the object's centre (under a centimetre for the robot's
//! 2-4 cm objects). A regrasp goes there (`runtime::attempt`).

use nalgebra::{Point3, Vector3};
use shared::Capsule;
use shared::messages::{CameraFrame, Intrinsics};

/// The head camera in the base frame, as a look-at with z up (the simulator's
/// convention: image x to the right, image y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    eye: Point3<f64>,
    forward: Vector3<f64>,
    right: Vector3<f64>,
    down: Vector3<f64>,
}

impl CameraPose {
    /// A camera at `eye` looking at `target`; `None` when it looks straight up or down
    /// (no image x axis) or `target` is `eye`.
    pub fn look_at(eye: [f64; 3], target: [f64; 3]) -> Option<CameraPose> {
        let eye = Point3::from(eye);
        let forward = (Point3::from(target) - eye).try_normalize(1e-9)?;
        let right = forward.cross(&Vector3::z()).try_normalize(1e-9)?;
        let down = forward.cross(&right);
        Some(CameraPose { eye, forward, right, down })
    }

    /// The point that pixel (`u`, `v`)'s centre sees at depth `d` (along the optical
    /// axis), in the base frame.
    pub fn point(&self, k: &Intrinsics, u: usize, v: usize, d: f64) -> [f64; 3] {
        let x = (u as f64 + 0.5 - f64::from(k.cx)) / f64::from(k.fx);
        let y = (v as f64 + 0.5 - f64::from(k.cy)) / f64::from(k.fy);
        let p = self.eye + (self.forward + self.right * x + self.down * y) * d;
        [p.x, p.y, p.z]
    }

    /// `p` (base frame) in camera coordinates: x right, y down, z along the optical axis.
    pub fn to_camera(&self, p: [f64; 3]) -> [f64; 3] {
        let d = Point3::from(p) - self.eye;
        [d.dot(&self.right), d.dot(&self.down), d.dot(&self.forward)]
    }

    /// The pixel range [u0, v0, u1, v1) of a `W` x `H` image that `c` can cover: its
    /// bounding box's projection, a pixel wider each side; the whole image when a
    /// corner is not in front of the camera.
    pub fn pixel_rect<const W: usize, const H: usize>(&self, k: &Intrinsics, c: &Capsule) -> [usize; 4] {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for i in 0..8 {
            let pick = |axis: usize, bit: usize| {
                let (a, b) = (c.a[axis].min(c.b[axis]), c.a[axis].max(c.b[axis]));
                if i & bit == 0 { a - c.radius } else { b + c.radius }
            };
            let p = Point3::new(pick(0, 1), pick(1, 2), pick(2, 4)) - self.eye;
            let z = p.dot(&self.forward);
            if z <= 1e-6 {
                return [0, 0, W, H];
            }
            let uv = [
                f64::from(k.cx) + f64::from(k.fx) * p.dot(&self.right) / z,
                f64::from(k.cy) + f64::from(k.fy) * p.dot(&self.down) / z,
            ];
            for a in 0..2 {
                lo[a] = lo[a].min(uv[a]);
                hi[a] = hi[a].max(uv[a]);
            }
        }
        let clamp = |x: f64, n: usize| (x.max(0.0) as usize).min(n);
        [clamp(lo[0] - 1.0, W), clamp(lo[1] - 1.0, H), clamp(hi[0] + 2.0, W), clamp(hi[1] + 2.0, H)]
    }

    /// `p` moved `by` metres further along the camera's line of sight through it (from
    /// the centroid of a seen surface toward the centre of the object behind it).
    pub fn behind(&self, p: [f64; 3], by: f64) -> [f64; 3] {
        let p = Point3::from(p);
        let ray = (p - self.eye).try_normalize(1e-9).unwrap_or(self.forward);
        let q = p + ray * by;
        [q.x, q.y, q.z]
    }

    /// The centroid of the points object `id` covers in `frame` (pixels with no
    /// positive depth are skipped); `None` when it covers none.
    pub fn centroid<const W: usize, const H: usize>(&self, frame: &CameraFrame<W, H>, id: u8) -> Option<[f64; 3]> {
        self.centroid_in(frame, &frame.instance, id)
    }

    /// [`Self::centroid`] with the object's pixels read from `instance` (the runtime's own
    /// masks, not the frame's instance image).
    pub fn centroid_in<const W: usize, const H: usize>(
        &self,
        frame: &CameraFrame<W, H>,
        instance: &[[u8; W]; H],
        id: u8,
    ) -> Option<[f64; 3]> {
        let k = &frame.intrinsics;
        let (mut sum, mut n) = (Vector3::zeros(), 0u32);
        for (v, row) in instance.iter().enumerate() {
            for (u, &px) in row.iter().enumerate() {
                let d = f64::from(frame.depth[v][u]);
                if px != id || d <= 0.0 {
                    continue;
                }
                let x = (u as f64 + 0.5 - f64::from(k.cx)) / f64::from(k.fx);
                let y = (v as f64 + 0.5 - f64::from(k.cy)) / f64::from(k.fy);
                // Depth is along the optical axis, so the ray is scaled by it unnormalised.
                sum += (self.forward + self.right * x + self.down * y) * d;
                n += 1;
            }
        }
        (n > 0).then(|| {
            let p = self.eye + sum / f64::from(n);
            [p.x, p.y, p.z]
        })
    }
}

#[cfg(test)]
mod tests {
    use shared::messages::Frame64;

    use super::*;

    #[test]
    fn a_patch_at_known_depth_back_projects_to_where_it_is() {
        // Looking straight along +x from 1 m up: pixel centre rays hit x = depth.
        let cam = CameraPose::look_at([0.0, 0.0, 1.0], [1.0, 0.0, 1.0]).unwrap();
        let mut f = Box::new(Frame64::zeroed());
        f.intrinsics = Intrinsics { fx: 32.0, fy: 32.0, cx: 32.0, cy: 32.0 };
        // A 2 x 2 patch around the principal point at depth 2 m.
        for v in 31..33 {
            for u in 31..33 {
                f.instance[v][u] = 7;
                f.depth[v][u] = 2.0;
            }
        }
        let p = cam.centroid(&f, 7).unwrap();
        assert!((p[0] - 2.0).abs() < 1e-9 && p[1].abs() < 1e-9 && (p[2] - 1.0).abs() < 1e-9, "{p:?}");
        // Pixels to the image's right are to the camera's right (-y when looking +x).
        f.instance[32][40] = 8;
        f.depth[32][40] = 2.0;
        let q = cam.centroid(&f, 8).unwrap();
        assert!(q[1] < -0.4 && (q[2] - 1.0).abs() < 0.05, "{q:?}");
        assert_eq!(cam.centroid(&f, 9), None, "an object not in view is nowhere");
        assert!(CameraPose::look_at([0.0; 3], [0.0, 0.0, -1.0]).is_none(), "straight down has no image x");
        let b = cam.behind(p, 0.5);
        assert!((b[0] - 2.5).abs() < 1e-9 && (b[2] - 1.0).abs() < 1e-9, "further along the line of sight: {b:?}");
    }
}
