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
            let t = at * crate::chain::pose(&c.origin);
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

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use crate::{JointVector, SerialChain, pr2};

    #[test]
    fn the_pr2_arm_links_ride_on_their_joints_and_span_them() {
        let arm = pr2::right_arm(pr2::DEFAULT_TORSO).unwrap();
        let links: Vec<(&str, Option<usize>)> = arm.body().iter().map(|c| (c.link.as_str(), c.joint)).collect();
        assert_eq!(
            links,
            [("r_upper_arm_link", Some(2)), ("r_forearm_link", Some(4)), ("r_gripper_palm_link", Some(6))]
        );
        let q = JointVector::<7>::from_column_slice(&[-0.4, 0.3, -1.2, -1.0, 0.4, -0.9, 0.1]);
        let frames = arm.frames(&q);
        let mut placed = [shared::Capsule::default(); 4];
        assert_eq!(arm.place_body(&q, &mut placed), 3);
        let at = |i: usize| frames[i].translation.vector;
        let p = |x: [f64; 3]| Vector3::from(x);
        // The upper arm runs from the shoulder to the elbow, the forearm on to the wrist.
        assert!((p(placed[0].a) - at(2)).norm() < 1e-9, "upper arm starts at the shoulder");
        assert!((p(placed[0].b) - at(3)).norm() < 1e-9, "and ends at the elbow");
        assert!((p(placed[1].b) - at(5)).norm() < 1e-9, "the forearm ends at the wrist");
        // The palm points along the tool's approach, 0.09 of the 0.18 m to the tool frame.
        let tool = arm.fk(&q).translation.vector;
        let along = (p(placed[2].b) - at(6)).dot(&(tool - at(6)).normalize());
        assert!((along - 0.09).abs() < 1e-9 && (p(placed[2].b) - at(6)).norm() < 0.09 + 1e-9, "{along}");
    }

    const TWO_LINKS: &str = r#"<robot name="t">
      <link name="base"><collision><geometry><sphere radius="0.2"/></geometry></collision></link>
      <link name="slide"><collision><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><capsule radius="0.1" length="1"/></geometry></collision></link>
      <link name="tip"/>
      <joint name="lift" type="prismatic"><parent link="base"/><child link="slide"/><origin xyz="0 0 1"/>
        <axis xyz="0 0 1"/><limit lower="0" upper="1" velocity="1" effort="1"/></joint>
      <joint name="turn" type="revolute"><parent link="slide"/><child link="tip"/><origin xyz="1 0 0"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    </robot>"#;

    #[test]
    fn a_held_joints_capsules_move_onto_the_joint_before_it() {
        let chain = SerialChain::from_urdf_str(TWO_LINKS, "base", "tip").unwrap();
        assert_eq!(chain.body.len(), 2);
        assert_eq!((chain.body[0].joint, chain.body[0].radius), (None, 0.2), "the base's sphere");
        assert_eq!(chain.body[1].joint, Some(0));
        let held = chain.hold("lift", 0.5).unwrap();
        let c = &held.body[1];
        assert_eq!(c.joint, None, "the held lift's capsule is now fixed in the base");
        // The slide's capsule: z from 1 + 0.5 (held) + 0.5 - 0.5 to + 0.5.
        assert!((c.a.z - 1.5).abs() < 1e-12 && (c.b.z - 2.5).abs() < 1e-12, "{:?} {:?}", c.a, c.b);
    }

    #[test]
    fn other_collision_shapes_are_left_out_and_counted_and_a_flat_capsule_is_refused() {
        let boxed = TWO_LINKS.replace(r#"<sphere radius="0.2"/>"#, r#"<box size="1 1 1"/>"#);
        let chain = SerialChain::from_urdf_str(&boxed, "base", "tip").unwrap();
        assert_eq!((chain.body.len(), chain.unused_collision), (1, 1), "the box is left out");
        let flat = TWO_LINKS.replace(r#"radius="0.1""#, r#"radius="0""#);
        let e = SerialChain::from_urdf_str(&flat, "base", "tip").unwrap_err();
        assert!(e.to_string().contains("link slide"), "{e}");
    }
}
