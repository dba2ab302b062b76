//! The control cycle on the PR2 right arm: it reaches reachable goals; every command
//! stays within the position, velocity, acceleration and jerk limits; an unreachable
//! goal, a stop and a non-finite goal each end at rest, holding, with their status.

use kinematics::JointVector;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use runtime::{Command, ControlConfig, ControlStatus, Controller};
use shared::messages::JOINTS;

fn controller(q0: [f64; JOINTS]) -> Controller {
    let arm = kinematics::pr2::right_arm(0.1).unwrap();
    let config = ControlConfig::for_arm(&arm);
    Controller::new(arm, config, q0)
}

const Q0: [f64; JOINTS] = [-0.3, 0.2, -0.5, -1.2, 0.3, -0.8, 0.1];

/// Runs `ticks` cycles and checks every command against the limits.
fn run(c: &mut Controller, ticks: usize, cfg: &ControlConfig) -> Vec<Command> {
    let mut out: Vec<Command> = Vec::with_capacity(ticks);
    let joints = c.arm().joints().clone();
    for _ in 0..ticks {
        let cmd = c.tick();
        for (d, joint) in joints.iter().enumerate() {
            let tol = 1e-6;
            assert!(cmd.velocity[d].abs() <= cfg.max_velocity[d] + tol, "velocity {d}: {}", cmd.velocity[d]);
            assert!(cmd.acceleration[d].abs() <= cfg.max_acceleration[d] + tol, "acceleration {d}");
            if let Some(prev) = out.last() {
                let jerk = (cmd.acceleration[d] - prev.acceleration[d]) / cfg.dt;
                assert!(jerk.abs() <= cfg.max_jerk[d] * (1.0 + 1e-6) + 1e-6, "jerk {d}: {jerk}");
            }
            if let Some((lo, hi)) = joint.limits.position {
                assert!((lo - 1e-9..=hi + 1e-9).contains(&cmd.position[d]), "position {d}: {}", cmd.position[d]);
            }
        }
        out.push(cmd);
    }
    out
}

#[test]
fn reaches_a_reachable_goal_within_the_limits() {
    let mut c = controller(Q0);
    let cfg = ControlConfig::for_arm(c.arm());
    let q_goal = JointVector::<JOINTS>::from_column_slice(&[-0.6, 0.4, -0.2, -0.9, 0.6, -0.5, 0.4]);
    let goal = c.arm().fk(&q_goal);
    c.set_goal(goal);
    let cmds = run(&mut c, 6000, &cfg);
    assert!(cmds.iter().any(|k| k.status == ControlStatus::Reached), "never reached");
    let last = cmds.last().unwrap();
    assert_eq!(last.status, ControlStatus::Reached);
    let q: JointVector<JOINTS> = JointVector::from_column_slice(&last.position);
    let (p, r) = kinematics::error_norms(&c.arm().fk(&q), &goal);
    assert!(p < 2e-3 && r < 2e-2, "{p} m, {r} rad");
    // It moved (the goal was not where it started) and it settles.
    assert!(cmds[0].status == ControlStatus::Tracking);
    assert!(last.velocity.iter().all(|v| v.abs() < 1e-3), "{:?}", last.velocity);
}

#[test]
fn an_unreachable_goal_holds_with_its_status() {
    let mut c = controller(Q0);
    let cfg = ControlConfig::for_arm(c.arm());
    let far = Isometry3::from_parts(Translation3::new(2.5, -1.0, 1.5), UnitQuaternion::identity());
    c.set_goal(far);
    // Steps go for at most 5 cm of the error, so the arm takes its time to reach out
    // (unreachable at 11.7 s of 16).
    let cmds = run(&mut c, 16000, &cfg);
    let i = cmds.iter().position(|k| k.status == ControlStatus::Unreachable).expect("not reported unreachable");
    let last = cmds.last().unwrap();
    assert_eq!(last.status, ControlStatus::Unreachable);
    assert!(last.velocity.iter().all(|v| v.abs() < 1e-9), "not at rest: {:?}", last.velocity);
    // Holding: the last second did not move.
    let before = cmds[cmds.len() - 1000].position;
    assert!(before.iter().zip(&last.position).all(|(a, b)| (a - b).abs() < 1e-9));
    assert!(i > 100, "declared unreachable before trying ({i} cycles)");
}

#[test]
fn stop_brings_the_arm_to_rest_and_holds() {
    let mut c = controller(Q0);
    let cfg = ControlConfig::for_arm(c.arm());
    let q_goal = JointVector::<JOINTS>::from_column_slice(&[0.3, 0.9, -1.2, -0.4, -0.6, -1.5, 1.0]);
    c.set_goal(c.arm().fk(&q_goal));
    let moving = run(&mut c, 300, &cfg);
    let speed = |k: &Command| k.velocity.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(speed(moving.last().unwrap()) > 0.05, "not moving when stopped");
    c.stop();
    let stopping = run(&mut c, 3000, &cfg);
    let rest = stopping.iter().position(|k| speed(k) < 1e-9).expect("never came to rest");
    assert!(
        stopping[rest..].iter().all(|k| k.position == stopping[rest].position && k.status == ControlStatus::Holding)
    );
}

#[test]
fn a_non_finite_goal_is_refused_and_holds() {
    let mut c = controller(Q0);
    let cfg = ControlConfig::for_arm(c.arm());
    c.set_goal(Isometry3::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), UnitQuaternion::identity()));
    let cmds = run(&mut c, 50, &cfg);
    assert!(cmds.iter().all(|k| k.status == ControlStatus::IkFailed));
    assert!(cmds.iter().all(|k| k.position == Q0), "moved on a NaN goal");
}

/// A facing task's goal turns the held cup by up to 180 degrees about the vertical while
/// it moves a few centimetres. The tool must go there near the straight line: a path
/// that swings wide carries the object out of the camera's view (where the segmenter
/// refuses the frame and the arm holds) and through the work area.
#[test]
fn a_large_turn_keeps_the_tool_near_the_straight_line() {
    use kinematics::{IkSettings, IkSolver, ReachSettings, ReachStatus};
    let arm = kinematics::pr2::right_arm(kinematics::pr2::DEFAULT_TORSO).unwrap();
    let mut worst: f64 = 0.0;
    for (yaw0, turn) in [(-0.6f64, 2.6f64), (0.4, -2.6), (-1.2, 1.6), (0.9, 3.0)] {
        let start = kinematics::pose_of(&[0.52, -0.12, 0.76, 0.0, std::f32::consts::FRAC_PI_2, yaw0 as f32]);
        let goal = kinematics::pose_of(&[0.56, -0.18, 0.76, 0.0, std::f32::consts::FRAC_PI_2, (yaw0 + turn) as f32]);
        let mut ik = IkSolver::new(&arm, IkSettings::default());
        let q_nominal = JointVector::<JOINTS>::from_column_slice(&[-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0]);
        let grasp = ik.reach(&arm, &q_nominal, &start, &ReachSettings::default());
        assert_eq!(grasp.status, ReachStatus::Reached);
        let mut c = Controller::new(arm.clone(), ControlConfig::for_arm(&arm), std::array::from_fn(|d| grasp.q[d]));
        let cfg = ControlConfig::for_arm(c.arm());
        c.set_goal(goal);
        let cmds = run(&mut c, 12000, &cfg);
        assert_eq!(cmds.last().unwrap().status, ControlStatus::Reached, "yaw {yaw0} + {turn}");
        let (a, b) = (start.translation.vector, goal.translation.vector);
        for k in &cmds {
            let p = c.arm().fk(&JointVector::from_column_slice(&k.position)).translation.vector;
            let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            worst = worst.max((p - (a + (b - a) * t)).norm());
        }
    }
    assert!(worst < 0.03, "the tool went {worst:.3} m off the straight line");
}
