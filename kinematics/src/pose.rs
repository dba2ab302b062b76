//! Poses: the six-number convention every crate shares (the trainer's regressed poses,
//! the runtime's goals, the simulator's gripper), and the 6-D error between two tip
//! poses, as IK minimises and reports it.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector6};

/// A pose given as `[x, y, z, roll, pitch, yaw]` (m, rad; roll about x, then pitch about
/// y, then yaw about z, all fixed axes, as URDF's rpy): the convention of the pose
/// regressor's output, the instruction goals and the demos' gripper poses.
pub fn pose_of(p: &[f32; 6]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])),
        UnitQuaternion::from_euler_angles(f64::from(p[3]), f64::from(p[4]), f64::from(p[5])),
    )
}

/// `[target.p - current.p; log(target.R current.R^T)]`: the position error (m) and the
/// rotation error as a rotation vector (rad), both in the base frame, so that the
/// Jacobian maps joint motion onto it directly.
pub fn pose_error(current: &Isometry3<f64>, target: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Position error norm (m) and rotation error angle (rad) between two poses.
pub fn error_norms(current: &Isometry3<f64>, target: &Isometry3<f64>) -> (f64, f64) {
    let e = pose_error(current, target);
    (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
}
