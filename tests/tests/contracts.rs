//! Contracts that span crates: the IPC joint messages and the kinematics arm agree on
//! the joints, and a command computed by IK validates and stays within the URDF limits.

use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, pr2};
use shared::messages::{JOINTS, JointCommand, Message, Stamp, TaskRequest};

#[test]
fn messages_carry_one_value_per_arm_joint() {
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).unwrap();
    assert_eq!(arm.joints().len(), JOINTS);
    let names: Vec<&str> = arm.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, pr2::ARM_JOINTS);
}

#[test]
fn an_ik_solution_becomes_a_valid_command_within_limits() {
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).unwrap();
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let goal = arm.fk(&JointVector::<7>::from_column_slice(&[-0.4, 0.3, -1.2, -1.0, 0.4, -0.9, 0.1]));
    let q0 = JointVector::<7>::from_column_slice(&[0.0, 0.0, 0.0, -0.5, 0.0, -0.5, 0.0]);
    let r = ik.reach(&arm, &q0, &goal, &ReachSettings::default());
    assert_eq!(r.status, ReachStatus::Reached);
    let mut cmd = JointCommand { stamp: Stamp::new(1, 1_000_000), ..Default::default() };
    cmd.position.copy_from_slice(r.q.as_slice());
    cmd.validate(None).unwrap();
    for (j, q) in arm.joints().iter().zip(cmd.position) {
        assert!(j.limits.contains(q), "{} at {q}", j.name);
    }
    // A task request for the same job parses on the runtime side.
    let t = TaskRequest::new(Stamp::new(1, 1), "put the red cube on the purple cup").unwrap();
    t.validate(None).unwrap();
}
