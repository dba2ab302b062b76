//! The arm's body as the URDF describes it for collision: capsules (and spheres, as
//! capsules of no length) fixed on the moving frames of its joints, placed in the base
//! frame at a joint position without allocating. The runtime's self-filter removes
//! what the camera sees of them. Boxes, cylinders and meshes (the full PR2
//! description's collision meshes) are left out of the body and counted
//! ([`SerialChain::unused_collision`](crate::SerialChain)): a description written for
//! the filter gives capsules.

use nalgebra::{Isometry3, Point3};
use shared::Capsule;

use crate::error::ChainError;
use crate::origin::pose;

/// A capsule on a link: its axis ends in the frame after the motion of movable joint
/// `joint` (`None`: the base frame), as the chain folds fixed joints.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkCapsule {
    /// The link the URDF gave it to.
    pub link: String,
    /// Index of the movable joint whose moving frame carries it.
    pub joint: Option<usize>,
    /// One end of the axis in that frame.
    pub a: Point3<f64>,
    /// The other end.
    pub b: Point3<f64>,
    /// Radius (m).
    pub radius: f64,
}

impl LinkCapsule {
    /// The capsules of a URDF link's `<collision>` elements, in the frame `at` of the
    /// link relative to joint `joint`'s moving frame, and how many other shapes it has.
    pub(crate) fn of_link(
        link: &urdf_rs::Link,
        joint: Option<usize>,
        at: &Isometry3<f64>,
    ) -> Result<(Vec<LinkCapsule>, usize), ChainError> {
        let mut out = Vec::new();
        let mut unused = 0;
        for c in &link.collision {
            let (half, radius) = match c.geometry {
                urdf_rs::Geometry::Capsule { radius, length } => (length / 2.0, radius),
                urdf_rs::Geometry::Sphere { radius } => (0.0, radius),
                _ => {
                    unused += 1;
                    continue;
                }
            };
            if !(half.is_finite() && radius.is_finite() && half >= 0.0 && radius > 0.0) {
                return Err(ChainError::Malformed(format!(
                    "link {}: a capsule needs radius > 0, length >= 0",
                    link.name
                )));
            }
            // A URDF capsule's axis is its origin's z axis, `length` between the centres
            // of its end caps.
            let t = at * pose(&c.origin);
            out.push(LinkCapsule {
                link: link.name.clone(),
                joint,
                a: t * Point3::new(0.0, 0.0, -half),
                b: t * Point3::new(0.0, 0.0, half),
                radius,
            });
        }
        Ok((out, unused))
    }

    /// This capsule in the base frame, `frames[i]` being joint i's moving frame there.
    pub fn place(&self, frames: &[Isometry3<f64>]) -> Capsule {
        let t = self.joint.map_or(Isometry3::identity(), |i| frames[i]);
        let (a, b) = (t * self.a, t * self.b);
        Capsule { a: [a.x, a.y, a.z], b: [b.x, b.y, b.z], radius: self.radius }
    }
}
