//! The 6-D pose error between two tip poses, as IK minimises and reports it.

use nalgebra::{Isometry3, Vector6};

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
