//! Reaching with the QP IK step: >= 99 % of 200 random reachable targets within 1 mm
//! and 0.01 rad from random starts, no step outside the limits, and an unreachable
//! target ending at the closest pose with a status saying so.

mod common;

use kinematics::{IkSettings, IkSolver, JointVector, ReachSettings, ReachStatus, StepStatus, error_norms, pr2};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

#[test]
fn reaches_99_percent_of_random_reachable_targets_within_limits() {
    let arm = pr2::right_arm(0.1).unwrap();
    let settings = IkSettings::<7>::default();
    let mut ik = IkSolver::new(&arm, settings);
    let reach = ReachSettings::default();
    let mut rng = common::Rng::new(2024);
    let (mut reached, mut steps_total, mut worst_steps) = (0, 0, 0);
    let trials = 200;
    for trial in 0..trials {
        // Targets from in-limit positions the IK may use (limits less its margin).
        let target = arm.fk(&common::random_q(&arm, &mut rng, settings.margin));
        let q0 = common::random_q(&arm, &mut rng, settings.margin);
        let mut visited = 0;
        let r = ik.reach_observed(&arm, &q0, &target, &reach, |q| {
            visited += 1;
            assert!(q.iter().all(|v| v.is_finite()));
            assert!(arm.within_limits(q), "trial {trial}: {q:?} leaves the limits");
        });
        assert_eq!(visited, r.steps, "every step is observed");
        assert!(r.steps <= reach.max_steps);
        if r.status == ReachStatus::Reached {
            assert!(r.position_error <= 1e-3 && r.rotation_error <= 1e-2);
            let (p, o) = error_norms(&arm.fk(&r.q), &target);
            assert!((p - r.position_error).abs() < 1e-12 && (o - r.rotation_error).abs() < 1e-12);
            reached += 1;
            steps_total += r.steps;
            worst_steps = worst_steps.max(r.steps);
        }
    }
    let rate = reached as f64 / trials as f64;
    eprintln!(
        "reached {reached}/{trials}; mean {:.1} steps, worst {worst_steps}",
        steps_total as f64 / reached.max(1) as f64
    );
    assert!(rate >= 0.99, "reached only {reached} of {trials}");
}

#[test]
fn unreachable_target_ends_at_the_closest_pose_with_its_status() {
    let arm = pr2::right_arm(0.1).unwrap();
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    // 3 m in front of the robot: far beyond the arm's ~1 m reach.
    let target = Isometry3::from_parts(Translation3::new(3.0, -0.2, 0.8), UnitQuaternion::identity());
    let q0 = JointVector::<7>::from_column_slice(&[-0.5, 0.3, -1.0, -1.0, 0.0, -0.5, 0.0]);
    let r = ik.reach(&arm, &q0, &target, &ReachSettings::default());
    assert_eq!(r.status, ReachStatus::Unreachable);
    assert!(arm.within_limits(&r.q));
    // The closest pose is the arm stretched toward the target: ~2 m short.
    assert!(r.position_error > 1.9 && r.position_error < 2.2, "{}", r.position_error);
    let (p, _) = error_norms(&arm.fk(&r.q), &target);
    assert!((p - r.position_error).abs() < 1e-12);
    let (p0, _) = error_norms(&arm.fk(&q0), &target);
    assert!(p < p0);
}

#[test]
fn invalid_input_gives_a_zero_step_not_nan() {
    let arm = pr2::right_arm(0.1).unwrap();
    let mut ik = IkSolver::new(&arm, IkSettings::default());
    let mut q = JointVector::<7>::zeros();
    q[2] = f64::NAN;
    let s = ik.step(&arm, &q, &arm.fk(&JointVector::zeros()));
    assert_eq!(s.status, StepStatus::InvalidInput);
    assert_eq!(s.dq, JointVector::<7>::zeros());
    let bad = Isometry3::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), UnitQuaternion::identity());
    let s = ik.step(&arm, &JointVector::zeros(), &bad);
    assert_eq!(s.status, StepStatus::InvalidInput);
}

#[test]
fn steps_respect_velocity_limits_and_pull_back_from_outside_the_limits() {
    let arm = pr2::right_arm(0.1).unwrap();
    let settings = IkSettings::<7> { dt: 0.001, ..Default::default() };
    let ik = IkSolver::new(&arm, settings);
    // Elbow past its upper limit (0): the bound pulls it back, no faster than v dt.
    let mut q = JointVector::<7>::from_column_slice(&[0.0, 0.0, 0.0, 0.2, 0.0, -1.0, 0.0]);
    let (lb, ub) = ik.bounds(&arm, &q);
    let v = arm.joints()[3].limits.velocity * settings.dt;
    assert!((ub[3] + v).abs() < 1e-15 && (lb[3] + v).abs() < 1e-15, "{} {}", lb[3], ub[3]);
    for (i, j) in arm.joints().iter().enumerate() {
        let v = j.limits.velocity * settings.dt;
        assert!(lb[i] >= -v - 1e-15 && ub[i] <= v + 1e-15 && lb[i] <= ub[i]);
    }
    q[3] = -0.5;
    let mut ik = IkSolver::new(&arm, settings);
    let target = arm.fk(&JointVector::<7>::from_column_slice(&[0.5, 0.5, -1.0, -1.5, 1.0, -1.0, 1.0]));
    let s = ik.step(&arm, &q, &target);
    for (i, j) in arm.joints().iter().enumerate() {
        assert!(s.dq[i].abs() <= j.limits.velocity * settings.dt + 1e-15);
    }
}

#[test]
fn posture_term_pulls_the_redundant_joint_toward_rest() {
    // The arm has 7 joints for a 6-D task: with a posture term, the solution found from
    // the same start ends nearer the rest posture, and still reaches the target.
    let arm = pr2::right_arm(0.1).unwrap();
    let rest = JointVector::<7>::from_column_slice(&[-0.5, 0.3, -1.5, -1.2, 0.0, -1.0, 0.0]);
    let goal = arm.fk(&JointVector::<7>::from_column_slice(&[-0.2, 0.1, -2.4, -0.9, 0.6, -0.7, 0.3]));
    let q0 = JointVector::<7>::from_column_slice(&[0.2, 0.6, -0.4, -1.6, -0.5, -0.4, -0.6]);
    let plain = IkSolver::new(&arm, IkSettings::default()).reach(&arm, &q0, &goal, &ReachSettings::default());
    let settings = IkSettings { posture: Some((rest, 1e-5)), ..IkSettings::default() };
    let held = IkSolver::new(&arm, settings).reach(&arm, &q0, &goal, &ReachSettings::default());
    assert_eq!(plain.status, ReachStatus::Reached);
    assert_eq!(held.status, ReachStatus::Reached);
    let d = |q: &JointVector<7>| (q - rest).norm();
    assert!(d(&held.q) < d(&plain.q), "posture {:.3} vs plain {:.3}", d(&held.q), d(&plain.q));
}
