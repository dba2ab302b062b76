//! A URDF `<origin>` as a rigid transform: the one reading of the format's xyz and rpy
//! that the chain's joints and the body's capsules share.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

pub(crate) fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = *p.xyz;
    let [r, pi, ya] = *p.rpy;
    // URDF rpy is fixed-axis roll about x, then pitch about y, then yaw about z:
    // R = Rz(yaw) Ry(pitch) Rx(roll), which is what `from_euler_angles` builds.
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}
