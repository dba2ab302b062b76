//! The arm's collision body read from URDF: capsules on their joints, held joints
//! folded, other shapes counted.
use nalgebra::Vector3;

use kinematics::{JointVector, SerialChain, pr2};

#[test]
fn the_pr2_arm_links_ride_on_their_joints_and_span_them() {
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).unwrap();
    let links: Vec<(&str, Option<usize>)> = arm.body().iter().map(|c| (c.link.as_str(), c.joint)).collect();
    assert_eq!(links, [("r_upper_arm_link", Some(2)), ("r_forearm_link", Some(4)), ("r_gripper_palm_link", Some(6))]);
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
