//! The chains against the reference: the project's own description and the full PR2
//! URDF give the same joints, and FK equals pinocchio's vectors within 1e-9.

mod common;

use kinematics::{JointVector, SerialChain, pr2};
use nalgebra::Matrix3;

#[derive(serde::Deserialize)]
struct Case {
    q: Vec<f64>,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(serde::Deserialize)]
struct Vectors {
    base: String,
    tip: String,
    torso_lift_joint: f64,
    joint_names: Vec<String>,
    cases: Vec<Case>,
}

fn load_vectors(dir: &std::path::Path) -> Vectors {
    let text = std::fs::read_to_string(dir.join("fk_right_arm.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn own_description_matches_the_reference_robot_joint_by_joint() {
    let Some(dir) = common::reference_dir() else { return };
    let reference = SerialChain::from_urdf_file(dir.join("pr2.urdf"), pr2::TORSO, pr2::TIP).unwrap();
    let own = SerialChain::from_urdf_str(pr2::URDF, pr2::TORSO, pr2::TIP).unwrap();
    assert_eq!(own.joint_names(), pr2::ARM_JOINTS);
    assert_eq!(reference.joint_names(), pr2::ARM_JOINTS);
    for (a, b) in own.joints.iter().zip(&reference.joints) {
        assert_eq!(a.kind, b.kind, "{}", a.name);
        assert_eq!(a.limits, b.limits, "{}", a.name);
        assert!((a.axis.into_inner() - b.axis.into_inner()).norm() < 1e-15, "{}", a.name);
        assert!((a.origin.to_homogeneous() - b.origin.to_homogeneous()).norm() < 1e-15, "{}", a.name);
    }
    assert!((own.tip_offset.to_homogeneous() - reference.tip_offset.to_homogeneous()).norm() < 1e-15);
    // The torso joint too, with its safety controller.
    let full_ref = SerialChain::from_urdf_file(dir.join("pr2.urdf"), pr2::BASE, pr2::TIP).unwrap();
    let full_own = SerialChain::from_urdf_str(pr2::URDF, pr2::BASE, pr2::TIP).unwrap();
    assert_eq!(full_own.joints[0], full_ref.joints[0]);
}

#[test]
fn fk_equals_pinocchio_on_every_case() {
    let Some(dir) = common::reference_dir() else { return };
    let v = load_vectors(&dir);
    assert_eq!(v.cases.len(), 200);
    let reference = SerialChain::from_urdf_file(dir.join("pr2.urdf"), &v.base, &v.tip)
        .unwrap()
        .hold("torso_lift_joint", v.torso_lift_joint)
        .unwrap();
    assert_eq!(reference.joint_names(), v.joint_names);
    let reference = reference.into_arm::<7>().unwrap();
    let own = pr2::right_arm(v.torso_lift_joint).unwrap();
    let (mut worst_p, mut worst_r) = (0.0f64, 0.0f64);
    for (k, c) in v.cases.iter().enumerate() {
        let q = JointVector::<7>::from_column_slice(&c.q);
        let want_r = Matrix3::from_fn(|i, j| c.rotation[i][j]);
        for arm in [&own, &reference] {
            let t = arm.fk(&q);
            let p = t.translation.vector;
            let r = t.rotation.to_rotation_matrix().into_inner();
            for i in 0..3 {
                worst_p = worst_p.max((p[i] - c.position[i]).abs());
            }
            worst_r = worst_r.max((r - want_r).amax());
            assert!(worst_p <= 1e-9 && worst_r <= 1e-9, "case {k}: position err {worst_p:e}, rotation err {worst_r:e}");
        }
    }
    eprintln!("FK vs pinocchio over 200 cases: max |dp| = {worst_p:.2e} m, max |dR| = {worst_r:.2e}");
}

#[test]
fn zero_pose_matches_the_published_figure() {
    // SOURCE.md: at q = 0 with torso 0.1 the tool frame is at (0.951, -0.188, 0.839675).
    let arm = pr2::right_arm(0.1).unwrap();
    let t = arm.fk(&JointVector::<7>::zeros());
    let want = nalgebra::Vector3::new(0.951, -0.188, 0.839675);
    assert!((t.translation.vector - want).norm() < 1e-12);
    assert!(t.rotation.angle() < 1e-12);
}
