//! The runtime's control cycle driving hil-sim's simulated arm in lockstep (simulated
//! time, 1 ms per cycle): the lagged arm reaches goals given by forward kinematics,
//! every one of the commands passes the simulator's limit checker, and the schedule is
//! exact (one command per simulated millisecond).

use hil_sim::{LimitChecker, SimArm};
use kinematics::JointVector;
use runtime::{ControlConfig, ControlStatus, Controller};
use shared::messages::JOINTS;

const Q0: [f64; JOINTS] = [-0.3, 0.2, -0.5, -1.2, 0.3, -0.8, 0.1];

#[test]
fn lockstep_reaching_with_every_command_within_limits() {
    let arm = kinematics::pr2::right_arm(0.1).unwrap();
    let cfg = ControlConfig::for_arm(&arm);
    let mut sim = SimArm::new(&arm, Q0, 0.01);
    let mut checker = LimitChecker::new(&arm, cfg.max_acceleration, cfg.max_jerk, cfg.dt);
    let mut c = Controller::new(arm.clone(), cfg, Q0);
    let goals = [[-0.6, 0.4, -0.2, -0.9, 0.6, -0.5, 0.4], [0.1, 0.1, -0.8, -1.5, 0.0, -1.0, -0.3]];
    let mut sim_time_ms: u64 = 0;
    for g in goals {
        let goal = arm.fk(&JointVector::from_column_slice(&g));
        c.set_goal(goal);
        let mut reached_at = None;
        for _ in 0..8000 {
            let cmd = c.tick();
            checker.check(&cmd.position, &cmd.velocity, &cmd.acceleration).unwrap_or_else(|v| panic!("{v}"));
            sim.step(&cmd.position, cfg.dt);
            sim_time_ms += 1;
            if cmd.status == ControlStatus::Reached && reached_at.is_none() {
                reached_at = Some(sim_time_ms);
            }
        }
        assert!(reached_at.is_some(), "goal {g:?} not reached");
        let q = JointVector::from_column_slice(&sim.position());
        let (p, r) = kinematics::error_norms(&arm.fk(&q), &goal);
        assert!(p < 3e-3 && r < 3e-2, "the simulated arm is {p} m / {r} rad from the goal");
    }
    assert_eq!(checker.checked(), sim_time_ms, "one command per simulated millisecond");
}
