//! An object in the simulated gripper: the pose that holds it, carrying it with the tool,
//! and dropping it on release.
//!
//! Choices (ours): the arm starts holding the target (the paper's robot holds the
//! object it moves); the held object follows the tool frame by forward kinematics; on
//! release it drops onto whatever is below its centre (the table, a cube's top, a cup's
//! top, a bowl's inside).

use nalgebra::Isometry3;
use shared::Shape;

use crate::geometry::scene::Geometry as _;
use crate::geometry::scene::{Scene, SceneObject};

/// The tool pose holding `o` (the demos' convention: at its centre, pitch pi/2, yawed
/// with a cup's opening).
pub fn holding_pose(o: &SceneObject) -> Isometry3<f64> {
    let yaw = if o.shape == Shape::Cup { o.facing[1].atan2(o.facing[0]) } else { o.yaw };
    kinematics::pose_of(&[o.centre[0], o.centre[1], o.centre[2], 0.0, std::f32::consts::FRAC_PI_2, yaw])
}

/// Moves `o` to the tool pose `t`: centre at the tool origin; yaw from the tool z axis
/// (horizontal when pitch is pi/2, where Euler angles are degenerate).
pub fn carry(o: &mut SceneObject, t: &Isometry3<f64>) {
    let p = t.translation.vector;
    o.centre = [p.x as f32, p.y as f32, p.z as f32];
    let z = t.rotation * nalgebra::Vector3::z();
    let yaw = z.y.atan2(z.x) as f32;
    if o.shape == Shape::Cup {
        o.facing = [yaw.cos(), yaw.sin(), 0.0];
    } else {
        o.yaw = yaw;
    }
}

/// Drops object `k` onto what is below its centre.
pub fn settle(scene: &mut Scene, k: usize) {
    let d = scene.domain;
    let o = scene.objects[k];
    let mut z = d.table_z() + o.below_centre(d);
    for (i, s) in scene.objects.iter().enumerate() {
        if i == k || (o.centre[0] - s.centre[0]).abs() >= s.radius || (o.centre[1] - s.centre[1]).abs() >= s.radius {
            continue;
        }
        let rest = if s.shape == Shape::Bowl {
            let half_diag = o.radius * 2f32.sqrt();
            s.centre[2] - (s.radius * s.radius - half_diag * half_diag).max(0.0).sqrt() + o.below_centre(d)
        } else {
            s.centre[2] + s.top_above_centre(d) + o.below_centre(d)
        };
        z = z.max(rest);
    }
    scene.objects[k].centre[2] = z;
}
