//! The control cycle (1 kHz by default): toward the current goal pose, one QP IK step
//! (`kinematics`) gives the next joint target; Ruckig (`rsruckig`) turns it into a
//! jerk-limited joint command within the URDF velocity limits and the configured
//! acceleration and jerk limits.
//!
//! Fail-safe by construction: without a goal, after [`Controller::stop`], when the goal
//! proves unreachable, or when the IK fails, the target becomes "here, at rest", so
//! Ruckig brings the arm to rest within its limits and holds. When Ruckig itself fails,
//! the command envelope (`crate::arm::envelope`) brakes without it. Every state change is a
//! [`ControlStatus`], never silent.
//!
//! The IK solver's `solve()` allocates once per call (clarabel's timers); the robot
//! process serves that from [`crate::schedule::pool`], so its steady state makes no system
//! allocation.

use kinematics::{Arm, IkSettings, IkSolver, JointVector, StepStatus};
use nalgebra::Isometry3;
use rsruckig::prelude::*;
use shared::messages::JOINTS;

use crate::arm::envelope::EnvelopeLimits;

/// Limits and tolerances of the cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlConfig {
    /// Cycle period (s).
    pub dt: f64,
    /// Velocity limits (rad/s or m/s), normally the URDF's.
    pub max_velocity: [f64; JOINTS],
    /// Acceleration limits.
    pub max_acceleration: [f64; JOINTS],
    /// Jerk limits.
    pub max_jerk: [f64; JOINTS],
    /// Position tolerance of "reached" (m).
    pub position_tolerance: f64,
    /// Rotation tolerance of "reached" (rad).
    pub rotation_tolerance: f64,
    /// A goal whose error has not improved by `progress_epsilon` for this long (s) is
    /// unreachable.
    pub stall_time: f64,
    /// Smallest error improvement (m + rad) that counts as progress.
    pub progress_epsilon: f64,
    /// Largest distance (rad or m) of a measured joint from its command before the
    /// envelope brakes.
    pub following_error: f64,
}

impl ControlConfig {
    /// Defaults for `arm`: its URDF velocity limits (continuous joints included),
    /// acceleration 4 rad/s^2 and jerk 40 rad/s^3 per joint, 1 kHz, 2 mm / 0.02 rad,
    /// 0.5 s stall.
    pub fn for_arm(arm: &Arm<JOINTS>) -> ControlConfig {
        ControlConfig {
            dt: 1e-3,
            max_velocity: std::array::from_fn(|i| arm.joints()[i].limits.velocity),
            max_acceleration: [4.0; JOINTS],
            max_jerk: [40.0; JOINTS],
            position_tolerance: 2e-3,
            rotation_tolerance: 2e-2,
            stall_time: 0.5,
            progress_epsilon: 1e-4,
            following_error: 0.2,
        }
    }

    /// The command envelope's limits for `arm` under this configuration.
    pub fn envelope(&self, arm: &Arm<JOINTS>) -> EnvelopeLimits<JOINTS> {
        let (lower, upper) = position_limits(arm);
        EnvelopeLimits {
            dt: self.dt,
            lower,
            upper,
            velocity: self.max_velocity,
            acceleration: self.max_acceleration,
            jerk: self.max_jerk,
            following: self.following_error,
        }
    }
}

/// The URDF position limits, infinite for a continuous joint.
pub fn position_limits(arm: &Arm<JOINTS>) -> ([f64; JOINTS], [f64; JOINTS]) {
    let j = arm.joints();
    (
        std::array::from_fn(|d| j[d].limits.position.map_or(f64::NEG_INFINITY, |l| l.0)),
        std::array::from_fn(|d| j[d].limits.position.map_or(f64::INFINITY, |l| l.1)),
    )
}

/// Speed (rad/s) and acceleration (rad/s^2) under which a goal-less arm counts as at
/// rest and its set point is held unchanged.
const HOLD_EPSILON: f64 = 1e-9;

/// The pose error one IK step goes for (5 cm, 0.25 rad): a farther goal is approached
/// along the straight line, in steps whose error keeps the whole error's direction
/// (`kinematics::IkSettings::max_error`). Going for the whole error, a facing goal's
/// half turn swung the tool 33 cm off the line, carrying the cup out of the camera's
/// view; with this bound the test's turns stay within 0.5 mm of it, with twice it 9.6 cm
/// (`a_large_turn_keeps_the_tool_near_the_straight_line`).
const STEP_ERROR: (f64, f64) = (0.05, 0.25);

/// What the cycle is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlStatus {
    /// No goal: at rest or coming to rest, then holding.
    Holding,
    /// Moving toward the goal.
    Tracking,
    /// Within tolerance of the goal.
    Reached,
    /// The goal stopped getting closer short of the tolerance: holding where it stalled.
    Unreachable,
    /// The IK step failed (solver error or non-finite input): holding.
    IkFailed,
    /// Ruckig refused the limits or state: the envelope brakes from the last command.
    TrajectoryFailed,
}

/// One cycle's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Joint positions.
    pub position: [f64; JOINTS],
    /// Joint velocities.
    pub velocity: [f64; JOINTS],
    /// Joint accelerations.
    pub acceleration: [f64; JOINTS],
    /// Status after this cycle.
    pub status: ControlStatus,
}

/// The control cycle's state.
pub struct Controller {
    arm: Arm<JOINTS>,
    ik: IkSolver<JOINTS>,
    otg: Ruckig<JOINTS, ThrowErrorHandler>,
    input: InputParameter<JOINTS>,
    output: OutputParameter<JOINTS>,
    config: ControlConfig,
    goal: Option<Isometry3<f64>>,
    status: ControlStatus,
    best_error: f64,
    stalled_for: f64,
    lower: [f64; JOINTS],
    upper: [f64; JOINTS],
    fail_next_update: bool,
}

impl Controller {
    /// A controller at rest at `q0`.
    pub fn new(arm: Arm<JOINTS>, config: ControlConfig, q0: [f64; JOINTS]) -> Controller {
        // The IK step looks 0.1 s ahead: its joint increment is bounded by the velocity
        // limits over that horizon, and Ruckig follows the moving target it gives.
        let ik = IkSolver::new(&arm, IkSettings { dt: 0.1, max_error: Some(STEP_ERROR), ..IkSettings::default() });
        let mut input = InputParameter::new(None);
        let (lower, upper) = position_limits(&arm);
        // Ruckig keeps the whole trajectory inside the URDF range, not just its end.
        input.min_position = Some(DataArrayOrVec::Stack(lower));
        input.max_position = Some(DataArrayOrVec::Stack(upper));
        for (d, &q) in q0.iter().enumerate() {
            input.current_position[d] = q;
            input.current_velocity[d] = 0.0;
            input.current_acceleration[d] = 0.0;
            input.target_position[d] = q;
            input.target_velocity[d] = 0.0;
            input.target_acceleration[d] = 0.0;
            input.max_velocity[d] = config.max_velocity[d];
            input.max_acceleration[d] = config.max_acceleration[d];
            input.max_jerk[d] = config.max_jerk[d];
        }
        Controller {
            arm,
            ik,
            otg: Ruckig::new(None, config.dt),
            input,
            output: OutputParameter::new(None),
            config,
            goal: None,
            status: ControlStatus::Holding,
            best_error: f64::INFINITY,
            stalled_for: 0.0,
            lower,
            upper,
            fail_next_update: false,
        }
    }

    /// Fault injection (the fault campaign and its tests): the next Ruckig update is
    /// treated as refused, as an infeasible state or limits would be.
    pub fn inject_trajectory_fault(&mut self) {
        self.fail_next_update = true;
    }

    /// The limits and tolerances.
    pub fn config(&self) -> &ControlConfig {
        &self.config
    }

    /// The arm.
    pub fn arm(&self) -> &Arm<JOINTS> {
        &self.arm
    }

    /// The commanded joint positions now.
    pub fn position(&self) -> [f64; JOINTS] {
        std::array::from_fn(|d| self.input.current_position[d])
    }

    /// The status after the last cycle.
    pub fn status(&self) -> ControlStatus {
        self.status
    }

    /// Tracks `goal` from the next cycle on.
    pub fn set_goal(&mut self, goal: Isometry3<f64>) {
        self.goal = Some(goal);
        self.status = ControlStatus::Tracking;
        self.best_error = f64::INFINITY;
        self.stalled_for = 0.0;
    }

    /// Re-synchronises with a measured state (a new arm stream, or a restart): the
    /// commanded state becomes `q` at rest, the goal is dropped. Allocates nothing.
    pub fn reset(&mut self, q: [f64; JOINTS]) {
        for (d, &qd) in q.iter().enumerate() {
            self.input.current_position[d] = qd;
            self.input.current_velocity[d] = 0.0;
            self.input.current_acceleration[d] = 0.0;
            self.input.target_position[d] = qd;
        }
        self.goal = None;
        self.status = ControlStatus::Holding;
    }

    /// Whether a goal is being tracked.
    pub fn has_goal(&self) -> bool {
        self.goal.is_some()
    }

    /// Drops the goal: the arm comes to rest within its limits and holds.
    pub fn stop(&mut self) {
        self.goal = None;
        self.status = ControlStatus::Holding;
    }

    fn hold_here(&mut self, status: ControlStatus) {
        self.goal = None;
        self.status = status;
    }

    /// One cycle.
    pub fn tick(&mut self) -> Command {
        let q: JointVector<JOINTS> = JointVector::from_fn(|d, _| self.input.current_position[d]);
        if let Some(goal) = self.goal {
            self.track(&q, &goal);
        }
        if self.goal.is_none() {
            // Rest where the arm is now: Ruckig decelerates within the limits.
            for d in 0..JOINTS {
                self.input.target_position[d] = self.input.current_position[d];
            }
        }
        for d in 0..JOINTS {
            self.input.target_velocity[d] = 0.0;
            self.input.target_acceleration[d] = 0.0;
        }
        let at_rest = (0..JOINTS).all(|d| {
            self.input.current_velocity[d].abs() < HOLD_EPSILON
                && self.input.current_acceleration[d].abs() < HOLD_EPSILON
        });
        if self.goal.is_none() && at_rest {
            // Holding at rest: the same set point every cycle, bit for bit (Ruckig's
            // update from rest could still move the last bit of a position).
            for d in 0..JOINTS {
                self.input.current_velocity[d] = 0.0;
                self.input.current_acceleration[d] = 0.0;
            }
        } else {
            self.ruckig_step();
        }
        Command {
            position: std::array::from_fn(|d| self.input.current_position[d]),
            velocity: std::array::from_fn(|d| self.input.current_velocity[d]),
            acceleration: std::array::from_fn(|d| self.input.current_acceleration[d]),
            status: self.status,
        }
    }

    /// One IK step toward the goal: the Ruckig target moves by the step, or the goal
    /// is reached, stalled (unreachable) or the step failed (both hold).
    fn track(&mut self, q: &JointVector<JOINTS>, goal: &Isometry3<f64>) {
        // One forward kinematics per cycle: the IK step reports the pose error it
        // started from, which is also what "reached" and "stalled" are judged on.
        let step = self.ik.step(&self.arm, q, goal);
        if matches!(step.status, StepStatus::SolverFailed | StepStatus::InvalidInput) {
            self.hold_here(ControlStatus::IkFailed);
            return;
        }
        let (p, r) = (step.error.fixed_rows::<3>(0).norm(), step.error.fixed_rows::<3>(3).norm());
        let reached = p <= self.config.position_tolerance && r <= self.config.rotation_tolerance;
        self.status = if reached { ControlStatus::Reached } else { ControlStatus::Tracking };
        if p + r < self.best_error - self.config.progress_epsilon {
            self.best_error = p + r;
            self.stalled_for = 0.0;
        } else {
            self.stalled_for += self.config.dt;
        }
        if !reached && self.stalled_for >= self.config.stall_time {
            self.hold_here(ControlStatus::Unreachable);
        } else if !reached {
            for d in 0..JOINTS {
                let t = q[d] + step.dq[d];
                self.input.target_position[d] = t.clamp(self.lower[d], self.upper[d]);
            }
        }
        // Within tolerance the target stays where it is: refining further kept the arm
        // creeping (1e-2 rad/s for seconds), and a gripper opens only on an arm at rest.
    }

    /// One Ruckig update toward the target; a refusal holds at the last command.
    fn ruckig_step(&mut self) {
        if std::mem::take(&mut self.fail_next_update) {
            self.hold_here(ControlStatus::TrajectoryFailed);
            return;
        }
        match self.otg.update(&self.input, &mut self.output) {
            Ok(RuckigResult::Working | RuckigResult::Finished) => self.output.pass_to_input(&mut self.input),
            _ => {
                // The state stays the last command's; the envelope brakes from it and
                // the controller restarts where the brake ends (`reset`).
                self.hold_here(ControlStatus::TrajectoryFailed);
            }
        }
    }
}
