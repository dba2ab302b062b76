//! The pinhole camera: pose, intrinsics, ray generation and projection. Rays are not
//! normalised: `dir = forward + x right + y down`, so a hit's ray parameter `t` is its
//! depth along the optical axis directly.

use nalgebra::Vector3;
use shared::messages::Intrinsics;

use crate::geometry::scene::Domain;

/// A 3-vector of the renderer.
pub type V3 = Vector3<f32>;

/// The robot camera's horizontal field of view (degrees); see [`Camera::for_domain`].
pub(crate) const ROBOT_FOV_DEG: f32 = 32.0;

/// A pinhole camera looking from `eye`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Centre of projection.
    pub eye: V3,
    /// Optical axis (unit).
    pub forward: V3,
    /// Image +x (unit).
    pub right: V3,
    /// Image +y (unit).
    pub down: V3,
    /// Intrinsics in pixels.
    pub intrinsics: Intrinsics,
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
}

impl Camera {
    /// A camera at `eye` looking at `target`, z up, with a horizontal field of view.
    pub fn look_at(eye: V3, target: V3, fov_deg: f32, width: usize, height: usize) -> Camera {
        let forward = (target - eye).normalize();
        let right = forward.cross(&V3::z()).normalize();
        let down = forward.cross(&right);
        let fx = (width as f32 / 2.0) / (fov_deg.to_radians() / 2.0).tan();
        Camera {
            eye,
            forward,
            right,
            down,
            intrinsics: Intrinsics { fx, fy: fx, cx: width as f32 / 2.0, cy: height as f32 / 2.0 },
            width,
            height,
        }
    }

    /// The camera of a domain at a resolution. BlocksWorld: the method's camera (docs/method.md section 3) at about
    /// (0.17, -6.08, 5.83) looking at the origin through a 35 mm lens on a 32 mm sensor
    /// (49.1 degrees). Robot: the PR2's head camera above the torso looking down at the
    /// work area through 32 degrees: every object of every robot demonstration (a cube
    /// stacked on the far cup, a cup carried sideways) stays at least 2 pixels inside
    /// the 64 x 64 image (`the_robot_camera_frames_every_robot_demo_with_a_margin`,
    /// seeds 0 and 1; the choice looked at seeds 0-5, margin 2 or more). It was 26 degrees
    /// before 2026-12-24, which cut 3-11 % of the "on" and "in" demos' frames and the
    /// stacked goal of every "on" trial, each such frame refused by the segmenter.
    pub fn for_domain(domain: Domain, width: usize, height: usize) -> Camera {
        match domain {
            Domain::BlocksWorld => {
                let fov = 2.0 * (16.0f32 / 35.0).atan().to_degrees();
                Camera::look_at(V3::new(0.17, -6.08, 5.83), V3::zeros(), fov, width, height)
            }
            Domain::Robot => {
                Camera::look_at(V3::new(0.05, -0.1, 1.45), V3::new(0.58, -0.18, 0.72), ROBOT_FOV_DEG, width, height)
            }
        }
    }

    /// This camera's pose as the runtime takes it (a look-at along its optical axis).
    pub fn pose(&self) -> runtime_core::CameraPose {
        let (e, t) = (self.eye, self.eye + self.forward);
        // A camera of `look_at` looks neither straight up nor down (it has an image x).
        runtime_core::CameraPose::look_at(e.map(f64::from).into(), t.map(f64::from).into())
            .unwrap_or_else(|| unreachable!("a look_at camera has an image x axis"))
    }

    /// The ray direction through the centre of pixel (u, v).
    pub fn ray(&self, u: usize, v: usize) -> V3 {
        let k = &self.intrinsics;
        let x = (u as f32 + 0.5 - k.cx) / k.fx;
        let y = (v as f32 + 0.5 - k.cy) / k.fy;
        self.forward + self.right * x + self.down * y
    }

    /// Pixel coordinates and depth of a world point, if it is in front of the camera.
    pub fn project(&self, p: &V3) -> Option<(f32, f32, f32)> {
        let d = p - self.eye;
        let z = d.dot(&self.forward);
        if z <= 1e-6 {
            return None;
        }
        let k = &self.intrinsics;
        Some((k.cx + k.fx * d.dot(&self.right) / z, k.cy + k.fy * d.dot(&self.down) / z, z))
    }

    /// The horizontal unit direction of image-right on the table: "right of" points
    /// this way, "left of" the other.
    pub fn right_on_table(&self) -> V3 {
        V3::new(self.right.x, self.right.y, 0.0).normalize()
    }

    /// The horizontal unit direction away from the camera: "behind" points this way.
    pub fn behind_on_table(&self) -> V3 {
        V3::new(self.forward.x, self.forward.y, 0.0).normalize()
    }
}
