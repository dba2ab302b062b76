//! What the simulated PR2 arm looks like to the camera: the world's own shapes of its
//! upper arm, forearm, gripper palm and two fingers (capsules placed by forward
//! kinematics at the arm's joint position and the gripper's opening), and the ray test
//! the renderer runs against them. These are the world's truth, as a real arm is: the
//! runtime never reads them. Its self-filter uses the URDF's padded envelope of the
//! links and its own idea of the fingers.
//!
//! Choices (ours, from the PR2's proportions): link radii 6.2 cm (upper arm), 5 cm
//! (forearm), 3.5 cm (palm, 9 cm long); fingers 0.8 cm thick from 10 to 17.5 cm past
//! the wrist, 8 cm apart when open and on the held object's sides when closed on one.
//! The arm casts no shadow (the renderer's shadow rays test the objects only).

use kinematics::{Arm, JointVector};
use shared::messages::{Gripper, JOINTS};

use crate::sensing::camera::V3;

/// The links' light gray, the palm's dark gray and the fingers' mid gray (sRGB).
const LINK_RGB: [u8; 3] = [200, 200, 205];
const PALM_RGB: [u8; 3] = [70, 70, 75];
const FINGER_RGB: [u8; 3] = [150, 150, 155];

/// The gap between the fingers of the open gripper (m).
pub(crate) const OPEN_GAP: f64 = 0.08;
const FINGER_RADIUS: f64 = 0.004;
const FINGER_FROM: f64 = 0.10;
const FINGER_TO: f64 = 0.175;

/// One capsule of the arm as rendered (world frame, metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPart {
    /// One end of the axis.
    pub a: V3,
    /// The other end.
    pub b: V3,
    /// Radius.
    pub radius: f32,
    /// Its colour.
    pub rgb: [u8; 3],
}

/// The parts on joint frames: joint index, x from and to along the link, radius, colour.
const LINKS: [(usize, f64, f64, f64, [u8; 3]); 3] =
    [(2, 0.0, 0.4, 0.062, LINK_RGB), (4, 0.0, 0.321, 0.05, LINK_RGB), (6, 0.0, 0.09, 0.035, PALM_RGB)];

/// The gap between the fingers: open, closed on the held object (its width across
/// the jaw), or closed on nothing.
pub fn finger_gap(gripper: Gripper, held_half_width: Option<f32>) -> f64 {
    match (gripper, held_half_width) {
        (Gripper::Open, _) => OPEN_GAP,
        (Gripper::Closed, Some(h)) => 2.0 * f64::from(h),
        (Gripper::Closed, None) => 0.0,
    }
}

/// The arm's parts at joint position `q` with the fingers `gap` apart, into `out`.
pub fn robot_parts(arm: &Arm<JOINTS>, q: &[f64; JOINTS], gap: f64, out: &mut Vec<BodyPart>) {
    out.clear();
    let frames = arm.frames(&JointVector::<JOINTS>::from_column_slice(q));
    let at = |j: usize, x: f64, y: f64| {
        let p = frames[j] * nalgebra::Point3::new(x, y, 0.0);
        V3::new(p.x as f32, p.y as f32, p.z as f32)
    };
    for (j, from, to, r, rgb) in LINKS {
        out.push(BodyPart { a: at(j, from, 0.0), b: at(j, to, 0.0), radius: r as f32, rgb });
    }
    // The fingers close along the tool's y axis (the wrist roll frame's).
    let y = gap / 2.0 + FINGER_RADIUS;
    for side in [-1.0, 1.0] {
        out.push(BodyPart {
            a: at(6, FINGER_FROM, side * y),
            b: at(6, FINGER_TO, side * y),
            radius: FINGER_RADIUS as f32,
            rgb: FINGER_RGB,
        });
    }
}

impl BodyPart {
    /// The ray parameter and outward normal of the ray `o + t d`'s first entry into
    /// the capsule (`d` need not be unit), if it enters at t in (0, `limit`).
    pub(crate) fn intersect(&self, o: &V3, d: &V3, limit: f32) -> Option<(f32, V3)> {
        let ba = self.b - self.a;
        let oa = o - self.a;
        let (baba, bard, baoa) = (ba.dot(&ba), ba.dot(d), ba.dot(&oa));
        let (rdrd, rdoa, oaoa) = (d.dot(d), d.dot(&oa), oa.dot(&oa));
        let r2 = self.radius * self.radius;
        // The infinite cylinder first; its hit counts where it lies between the ends.
        let a = baba * rdrd - bard * bard;
        let b = baba * rdoa - baoa * bard;
        let c = baba * oaoa - baoa * baoa - r2 * baba;
        let h = b * b - a * c;
        let mut t = None;
        if h >= 0.0 && a > 1e-12 {
            let tc = (-b - h.sqrt()) / a;
            let y = baoa + tc * bard;
            if y > 0.0 && y < baba && tc > 1e-6 {
                t = Some(tc);
            }
        }
        // The capsule is the union of the cylinder and its end spheres: its first entry
        // is the first of theirs.
        {
            for centre in [self.a, self.b] {
                let oc = o - centre;
                let (bb, cc) = (d.dot(&oc), oc.dot(&oc) - r2);
                let hh = bb * bb - rdrd * cc;
                if hh >= 0.0 {
                    let ts = (-bb - hh.sqrt()) / rdrd;
                    if ts > 1e-6 && t.is_none_or(|t0| ts < t0) {
                        t = Some(ts);
                    }
                }
            }
        }
        let t = t.filter(|&t| t > 1e-6 && t < limit)?;
        let p = o + d * t;
        let s = ((p - self.a).dot(&ba) / baba.max(1e-12)).clamp(0.0, 1.0);
        let n = (p - (self.a + ba * s)).try_normalize(1e-9).unwrap_or(-d.normalize());
        Some((t, n))
    }

    /// The eight corners of its axis-aligned bounding box.
    pub(crate) fn corners(&self) -> [V3; 8] {
        let lo = self.a.inf(&self.b).add_scalar(-self.radius);
        let hi = self.a.sup(&self.b).add_scalar(self.radius);
        std::array::from_fn(|i| {
            V3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_meets_the_side_and_the_caps_where_they_are() {
        let c = BodyPart { a: V3::new(0.0, 0.0, 0.0), b: V3::new(1.0, 0.0, 0.0), radius: 0.1, rgb: LINK_RGB };
        let down = V3::new(0.0, 0.0, -2.0); // not unit: t is in units of |d|
        let (t, n) = c.intersect(&V3::new(0.5, 0.0, 1.0), &down, 10.0).unwrap();
        assert!((t - 0.45).abs() < 1e-5 && (n - V3::z()).norm() < 1e-5, "{t} {n}");
        let (t, n) = c.intersect(&V3::new(1.05, 0.0, 1.0), &down, 10.0).unwrap();
        let z = (0.01f32 - 0.0025).sqrt();
        assert!((t - (1.0 - z) / 2.0).abs() < 1e-5 && n.x > 0.0, "the round end: {t} {n}");
        assert!(c.intersect(&V3::new(1.2, 0.0, 1.0), &down, 10.0).is_none(), "past the cap");
        assert!(c.intersect(&V3::new(0.5, 0.0, 1.0), &down, 0.4).is_none(), "beyond the limit");
        assert!(c.intersect(&V3::new(0.5, 0.0, 1.0), &-down, 10.0).is_none(), "behind the ray");
    }

    #[test]
    fn the_fingers_close_on_what_is_held() {
        let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
        let q = [-0.4, 0.3, -1.2, -1.0, 0.4, -0.9, 0.1];
        let mut parts = Vec::new();
        robot_parts(&arm, &q, finger_gap(Gripper::Closed, Some(0.025)), &mut parts);
        assert_eq!(parts.len(), 5);
        let between = (parts[3].a - parts[4].a).norm();
        assert!((between - 0.058).abs() < 1e-5, "5 cm apart plus a finger: {between}");
        robot_parts(&arm, &q, finger_gap(Gripper::Open, Some(0.025)), &mut parts);
        assert!(((parts[3].a - parts[4].a).norm() - 0.088).abs() < 1e-5);
        let tool = arm.fk(&JointVector::<7>::from_column_slice(&q)).translation.vector;
        let tip = (parts[3].b + parts[4].b) / 2.0;
        assert!((tip - V3::new(tool.x as f32, tool.y as f32, tool.z as f32)).norm() < 0.006, "the tips reach the tool");
    }
}
