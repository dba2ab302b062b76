//! Building chains from URDF: folding, limits, and each error class.

mod common;

use kinematics::{ChainError, JointKind, SerialChain, pr2};

const TWO_LINKS: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="JOINT_TYPE">
    <parent link="a"/><child link="b"/>
    <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="b"/><child link="c"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
</robot>"#;

#[test]
fn fixed_joints_fold_and_rpy_and_axis_are_read() {
    let chain = SerialChain::from_urdf_str(&TWO_LINKS.replace("JOINT_TYPE", "revolute"), "a", "c").unwrap();
    assert_eq!(chain.joint_names(), ["j1"]);
    let j = &chain.joints[0];
    assert!((j.axis.into_inner() - nalgebra::Vector3::z()).norm() < 1e-15, "axis is normalised");
    let arm = chain.into_arm::<1>().unwrap();
    // Yaw of 90 degrees at the origin, then 1 m along the rotated x: (0, 1, 1).
    let p = arm.fk(&nalgebra::SVector::<f64, 1>::zeros()).translation.vector;
    assert!((p - nalgebra::Vector3::new(0.0, 1.0, 1.0)).norm() < 1e-12, "{p}");
    let p = arm.fk(&nalgebra::SVector::<f64, 1>::from_element(std::f64::consts::FRAC_PI_2)).translation.vector;
    assert!((p - nalgebra::Vector3::new(-1.0, 0.0, 1.0)).norm() < 1e-12, "{p}");
}

#[test]
fn pr2_limits_and_soft_limits_are_read() {
    let chain = SerialChain::from_urdf_str(pr2::URDF, pr2::BASE, pr2::TIP).unwrap();
    assert_eq!(chain.joints.len(), 8, "torso + 7; the 4 fixed joints folded");
    let elbow = chain.joints.iter().find(|j| j.name == "r_elbow_flex_joint").unwrap();
    assert_eq!(elbow.limits.position, Some((-2.3213, 0.0)));
    assert_eq!(elbow.limits.velocity, 3.3);
    let soft = elbow.limits.soft.unwrap();
    assert_eq!(soft.position, Some((-2.1213, -0.15)));
    assert_eq!((soft.k_position, soft.k_velocity), (100.0, 3.0));
    let roll = chain.joints.iter().find(|j| j.name == "r_wrist_roll_joint").unwrap();
    assert_eq!(roll.kind, JointKind::Continuous);
    assert_eq!(roll.limits.position, None);
    assert_eq!(roll.limits.soft.unwrap().k_velocity, 2.0);
    assert_eq!(chain.joints[0].kind, JointKind::Prismatic);
}

#[test]
fn missing_link() {
    let e = SerialChain::from_urdf_str(pr2::URDF, pr2::BASE, "l_gripper_tool_frame").unwrap_err();
    assert_eq!(e, ChainError::MissingLink("l_gripper_tool_frame".into()));
    assert!(e.to_string().contains("l_gripper_tool_frame"));
}

#[test]
fn branch_between_the_links() {
    // The tip above the base.
    let e = SerialChain::from_urdf_str(pr2::URDF, "r_elbow_flex_link", "r_shoulder_pan_link").unwrap_err();
    assert!(matches!(e, ChainError::NotBelow { .. }), "{e}");
    // One arm to the other on the full robot: the path goes up and down again.
    let Some(dir) = common::reference_dir() else { return };
    let e =
        SerialChain::from_urdf_file(dir.join("pr2.urdf"), "r_gripper_tool_frame", "l_gripper_tool_frame").unwrap_err();
    assert!(matches!(e, ChainError::NotBelow { .. }), "{e}");
}

#[test]
fn unsupported_joint_type() {
    let e = SerialChain::from_urdf_str(&TWO_LINKS.replace("JOINT_TYPE", "floating"), "a", "c").unwrap_err();
    assert!(matches!(&e, ChainError::UnsupportedJoint { joint, .. } if joint == "j1"), "{e}");
    let e = SerialChain::from_urdf_str(&TWO_LINKS.replace("JOINT_TYPE", "planar"), "a", "c").unwrap_err();
    assert!(matches!(e, ChainError::UnsupportedJoint { .. }), "{e}");
}

#[test]
fn malformed_file() {
    let e = SerialChain::from_urdf_str("<robot name=\"x\"><link name=\"a\"></robot", "a", "a").unwrap_err();
    assert!(matches!(e, ChainError::Malformed(_)), "{e}");
    let e = SerialChain::from_urdf_str(&TWO_LINKS.replace("JOINT_TYPE", "hinge"), "a", "c").unwrap_err();
    assert!(matches!(e, ChainError::Malformed(_)), "{e}");
    let e = SerialChain::from_urdf_file("/nonexistent/robot.urdf", "a", "b").unwrap_err();
    assert!(matches!(&e, ChainError::Malformed(m) if m.contains("/nonexistent/robot.urdf")), "{e}");
}

#[test]
fn zero_axis_is_refused() {
    let text = TWO_LINKS.replace("JOINT_TYPE", "revolute").replace("0 0 2", "0 0 0");
    assert_eq!(SerialChain::from_urdf_str(&text, "a", "c").unwrap_err(), ChainError::BadJoint("j1".into()));
}

/// Inverted limits used to reach the simulator, whose clamp panics on them.
#[test]
fn inverted_limits_and_a_zero_velocity_limit_are_refused() {
    let inverted =
        TWO_LINKS.replace("JOINT_TYPE", "revolute").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert_eq!(SerialChain::from_urdf_str(&inverted, "a", "c").unwrap_err(), ChainError::BadJoint("j1".into()));
    let still = TWO_LINKS.replace("JOINT_TYPE", "revolute").replace(r#"velocity="1""#, r#"velocity="0""#);
    assert_eq!(SerialChain::from_urdf_str(&still, "a", "c").unwrap_err(), ChainError::BadJoint("j1".into()));
    // A continuous joint has no position range to invert.
    let spun =
        TWO_LINKS.replace("JOINT_TYPE", "continuous").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(SerialChain::from_urdf_str(&spun, "a", "c").is_ok());
}

#[test]
fn dof_mismatch_and_holding() {
    let chain = SerialChain::from_urdf_str(pr2::URDF, pr2::BASE, pr2::TIP).unwrap();
    assert_eq!(chain.clone().into_arm::<7>().unwrap_err(), ChainError::DofMismatch { expected: 7, found: 8 });
    assert_eq!(
        chain.clone().hold("l_elbow_flex_joint", 0.0).unwrap_err(),
        ChainError::NotInChain("l_elbow_flex_joint".into())
    );
    assert!(matches!(chain.clone().hold("torso_lift_joint", 0.5), Err(ChainError::HeldOutOfLimits { .. })));
    assert!(matches!(chain.clone().hold("torso_lift_joint", f64::NAN), Err(ChainError::HeldOutOfLimits { .. })));
    // Holding the last joint folds it into the tip offset.
    let held = chain.hold("r_wrist_roll_joint", 0.3).unwrap();
    assert_eq!(held.joints.len(), 7);
}

/// Found by fuzzing (`tests/fuzz`, target `urdf_chain`): urdf-rs's XML layer panics on
/// this document; the chain builder refuses it with a typed error instead.
#[test]
fn a_document_the_xml_layer_panics_on_is_refused() {
    let bytes = include_bytes!("data/urdf-unbound-namespace.crash");
    let text = std::str::from_utf8(bytes).expect("the crash input is UTF-8");
    match kinematics::SerialChain::from_urdf_str(text, "torso_lift_link", "r_wrist_roll_link") {
        Err(kinematics::ChainError::Malformed(m)) => assert!(m.contains("XML parser"), "{m}"),
        other => panic!("expected a malformed-URDF error, got {other:?}"),
    }
}
