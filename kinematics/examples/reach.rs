//! Reach a pose in front of the PR2 with the QP IK step and print the joint solution:
//! `cargo run --release -p kinematics --example reach`.

use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, error_norms, pr2};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn main() {
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).expect("the shipped description loads");
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    // 65 cm in front, 20 cm right, gripper pointing down (pitch 90 degrees).
    let target = Isometry3::from_parts(
        Translation3::new(0.65, -0.2, 0.75),
        UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0),
    );
    let q0 = JointVector::<7>::from_column_slice(&[0.0, 0.0, 0.0, -0.5, 0.0, -0.5, 0.0]);
    let r = ik.reach(&arm, &q0, &target, &ReachSettings::default());
    let (p, o) = error_norms(&arm.fk(&r.q), &target);
    println!(
        "status {} after {} steps: position error {:.2} mm, rotation error {:.4} rad",
        r.status.name(),
        r.steps,
        p * 1e3,
        o
    );
    for (j, q) in arm.joints().iter().zip(r.q.iter()) {
        println!("  {:<24} {q:+.4}", j.name);
    }
}
