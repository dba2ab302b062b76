//! The robot's body as the runtime's self-filter takes it: the URDF's collision
//! capsules placed by the arm's own forward kinematics at the measured joints, and the
//! two fingers where the commanded opening puts them. Without a finger encoder (the
//! joint state carries the 7 arm joints) the runtime knows the fingers only when it
//! opened them; closed, their gap is what they hold, so it gives the jaw instead (the
//! box they are somewhere in; see `runtime_core::SelfFilter`). Placing the body
//! allocates nothing.

use kinematics::{Arm, JointVector};
use runtime_core::Jaw;
use shared::Capsule;
use shared::messages::{Gripper, JOINTS};

/// The gap between the open fingers (m): the PR2 driver's open command opens to 8 cm.
pub const OPEN_GAP: f64 = 0.08;
/// The fingers' envelope: radius (m) and extent past the wrist along the tool (m).
const FINGER_RADIUS: f64 = 0.008;
const FINGER_SPAN: (f64, f64) = (0.095, 0.18);
/// How far past the fingers' envelope the jaw reaches (m): depth noise and the joints'
/// error at the fingertips.
const JAW_MARGIN: f64 = 0.004;
/// The joint whose moving frame carries the gripper (the wrist roll), as in the URDF.
const GRIPPER_JOINT: usize = JOINTS - 1;

/// The arm's capsules plus two fingers.
pub const BODY_PARTS: usize = 8;

/// Places the body.
#[derive(Clone, Debug)]
pub struct BodyModel {
    arm: Arm<JOINTS>,
    placed: [Capsule; BODY_PARTS],
}

impl BodyModel {
    /// The body of `arm` (its links' collision capsules; the URDF's first
    /// `BODY_PARTS - 2` are used, the rest left off).
    pub fn new(arm: Arm<JOINTS>) -> BodyModel {
        BodyModel { arm, placed: [Capsule::default(); BODY_PARTS] }
    }

    /// The body in the base frame at joints `q` with the gripper as commanded, and the
    /// jaw where the closed fingers may be.
    pub fn place(&mut self, q: &[f64; JOINTS], gripper: Gripper) -> (&[Capsule], Option<Jaw>) {
        let frames = self.arm.frames(&JointVector::<JOINTS>::from_column_slice(q));
        let links = self.arm.body().len().min(BODY_PARTS - 2);
        for (slot, c) in self.placed.iter_mut().zip(&self.arm.body()[..links]) {
            *slot = c.place(&frames);
        }
        let mut n = links;
        let t = frames[GRIPPER_JOINT];
        let jaw = (gripper == Gripper::Closed).then(|| {
            // The fingers' span along the tool, across the open gap and their own width,
            // and their thickness across the jaw (tool z).
            let c = t * nalgebra::Point3::new((FINGER_SPAN.0 + FINGER_SPAN.1) / 2.0, 0.0, 0.0);
            let tool = self.arm.fk(&JointVector::<JOINTS>::from_column_slice(q)).translation.vector;
            let axis = |v: nalgebra::Vector3<f64>| {
                let a = t.rotation * v;
                [a.x, a.y, a.z]
            };
            Jaw {
                centre: [c.x, c.y, c.z],
                axes: [axis(nalgebra::Vector3::x()), axis(nalgebra::Vector3::y()), axis(nalgebra::Vector3::z())],
                // Margins of their own, not the filter's padding: across the jaw the
                // box must stay thinner than the smallest held object (4 cm), so that it
                // always reaches out of it.
                half: [
                    (FINGER_SPAN.1 - FINGER_SPAN.0) / 2.0 + JAW_MARGIN,
                    OPEN_GAP / 2.0 + 2.0 * FINGER_RADIUS + JAW_MARGIN,
                    FINGER_RADIUS + JAW_MARGIN,
                ],
                tool: [tool.x, tool.y, tool.z],
            }
        });
        if gripper == Gripper::Open {
            let y = OPEN_GAP / 2.0 + FINGER_RADIUS;
            for side in [-1.0, 1.0] {
                let a = t * nalgebra::Point3::new(FINGER_SPAN.0, side * y, 0.0);
                let b = t * nalgebra::Point3::new(FINGER_SPAN.1, side * y, 0.0);
                self.placed[n] = Capsule { a: [a.x, a.y, a.z], b: [b.x, b.y, b.z], radius: FINGER_RADIUS };
                n += 1;
            }
        }
        (&self.placed[..n], jaw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_body_fits_the_self_filter() {
        const { assert!(BODY_PARTS <= runtime_core::BODY_CAPACITY) };
    }

    #[test]
    fn the_fingers_are_placed_only_when_open_and_straddle_the_tool() {
        let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
        let q = [-0.4, 0.3, -1.2, -1.0, 0.4, -0.9, 0.1];
        let tool = arm.fk(&JointVector::<JOINTS>::from_column_slice(&q)).translation.vector;
        let mut body = BodyModel::new(arm);
        let (closed, jaw) = body.place(&q, Gripper::Closed);
        assert_eq!(closed.len(), 3, "the three links");
        let jaw = jaw.expect("a closed gripper's jaw");
        let tool_at = [tool.x, tool.y, tool.z];
        assert!(jaw.contains(tool_at, 0.0), "the tool frame lies between the fingers");
        let (open, jaw) = body.place(&q, Gripper::Open);
        assert!(jaw.is_none(), "open fingers are placed, not guessed");
        assert_eq!(open.len(), 5);
        let tips = [open[3].b, open[4].b].map(nalgebra::Vector3::from);
        assert!((((tips[0] + tips[1]) / 2.0) - tool).norm() < 1e-9, "the tips straddle the tool frame");
        assert!(((tips[0] - tips[1]).norm() - (OPEN_GAP + 2.0 * FINGER_RADIUS)).abs() < 1e-9);
    }
}
