//! The geometric Jacobian equals central finite differences of FK within 1e-6.

mod common;

use kinematics::{JointVector, pr2};
use nalgebra::Vector3;

#[test]
fn jacobian_matches_central_differences() {
    let arm = pr2::right_arm(0.1).unwrap();
    let mut rng = common::Rng::new(11);
    let h = 1e-6;
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let q = common::random_q(&arm, &mut rng, 0.0);
        let (t, jac) = arm.fk_jacobian(&q);
        assert!((t.to_homogeneous() - arm.fk(&q).to_homogeneous()).amax() < 1e-14);
        for i in 0..7 {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let (tp, tm) = (arm.fk(&qp), arm.fk(&qm));
            let dp = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let dr: Vector3<f64> = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            let col = jac.column(i);
            for k in 0..3 {
                worst = worst.max((col[k] - dp[k]).abs()).max((col[3 + k] - dr[k]).abs());
            }
        }
    }
    assert!(worst < 1e-6, "worst Jacobian entry error {worst:e}");
}

#[test]
fn prismatic_joint_column_is_its_axis() {
    // The torso, not held: 8 joints from base_link, the first prismatic along z.
    let arm = kinematics::SerialChain::from_urdf_str(pr2::URDF, pr2::BASE, pr2::TIP).unwrap().into_arm::<8>().unwrap();
    let (_, jac) = arm.fk_jacobian(&JointVector::<8>::from_element(0.05));
    let col = jac.column(0);
    assert!((Vector3::new(col[0], col[1], col[2]) - Vector3::z()).norm() < 1e-12);
    assert!(Vector3::new(col[3], col[4], col[5]).norm() < 1e-12);
}
