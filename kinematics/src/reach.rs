//! Reaching a pose by repeated IK steps, keeping the closest pose found.

use nalgebra::Isometry3;
use shared::SplitMix64;

use crate::arm::{Arm, JointVector};
use crate::ik::{IkSolver, StepStatus};
use crate::pose::error_norms;

/// When reaching stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachSettings {
    /// Position tolerance (m).
    pub position_tolerance: f64,
    /// Rotation tolerance (rad).
    pub rotation_tolerance: f64,
    /// Most IK steps.
    pub max_steps: usize,
    /// Steps without improving the closest pose before a descent counts as stalled.
    pub stall_steps: usize,
    /// Fresh starts tried after a stall (differential IK stalls in local minima at the
    /// joint limits); their joint positions are drawn from the limits by a generator
    /// seeded with `seed`, so reaching is deterministic.
    pub restarts: usize,
    /// Seed of the restart positions.
    pub seed: u64,
}

impl Default for ReachSettings {
    fn default() -> Self {
        ReachSettings {
            position_tolerance: 1e-3,
            rotation_tolerance: 1e-2,
            max_steps: 2000,
            stall_steps: 30,
            restarts: 20,
            seed: 0x5EED,
        }
    }
}

/// How reaching ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReachStatus {
    /// Within both tolerances.
    Reached,
    /// Every descent stalled short of the target (out of reach, or only reachable past
    /// the limits): `q` is the closest pose found.
    Unreachable,
    /// The step budget ran out while still improving: `q` is the closest pose found.
    StepLimit,
    /// A step failed; `q` is the closest pose found before it.
    SolverFailed,
}

impl ReachStatus {
    /// The name used by the CLI.
    pub fn name(self) -> &'static str {
        match self {
            ReachStatus::Reached => "reached",
            ReachStatus::Unreachable => "unreachable",
            ReachStatus::StepLimit => "step-limit",
            ReachStatus::SolverFailed => "solver-failed",
        }
    }
}

/// The outcome of reaching.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reach<const N: usize> {
    /// Final (closest) joint positions.
    pub q: JointVector<N>,
    /// How it ended.
    pub status: ReachStatus,
    /// Steps taken.
    pub steps: usize,
    /// Remaining position error (m).
    pub position_error: f64,
    /// Remaining rotation error (rad).
    pub rotation_error: f64,
}

impl<const N: usize> IkSolver<N> {
    /// Steps from `q0` toward `target` until within tolerance, stalled after every
    /// restart, or out of steps.
    pub fn reach(
        &mut self,
        arm: &Arm<N>,
        q0: &JointVector<N>,
        target: &Isometry3<f64>,
        settings: &ReachSettings,
    ) -> Reach<N> {
        self.reach_observed(arm, q0, target, settings, |_| {})
    }

    /// As [`IkSolver::reach`], calling `on_step` with every joint position the descent
    /// visits (restarts included), so a caller can check each against its limits.
    pub fn reach_observed(
        &mut self,
        arm: &Arm<N>,
        q0: &JointVector<N>,
        target: &Isometry3<f64>,
        settings: &ReachSettings,
        mut on_step: impl FnMut(&JointVector<N>),
    ) -> Reach<N> {
        let w = self.settings().rotation_weight / self.settings().position_weight;
        let cost = |(p, r): (f64, f64)| p * p + w * r * r;
        let margin = self.settings().margin;
        let mut rng = SplitMix64::new(settings.seed);
        let mut q = *q0;
        let mut best = (q, error_norms(&arm.fk(&q), target));
        let mut descent_best = cost(best.1);
        let mut since_best = 0;
        let mut restarts = 0;
        for steps in 0..settings.max_steps {
            let (p, r) = error_norms(&arm.fk(&q), target);
            if p <= settings.position_tolerance && r <= settings.rotation_tolerance {
                return finish(ReachStatus::Reached, steps, (q, (p, r)));
            }
            let c = cost((p, r));
            if c < cost(best.1) {
                best = (q, (p, r));
            }
            if c < descent_best * (1.0 - 1e-6) {
                descent_best = c;
                since_best = 0;
            } else {
                since_best += 1;
                if since_best >= settings.stall_steps {
                    if restarts == settings.restarts {
                        return finish(ReachStatus::Unreachable, steps, best);
                    }
                    restarts += 1;
                    q = restart_position(arm, margin, &mut rng);
                    on_step(&q);
                    descent_best = f64::INFINITY;
                    since_best = 0;
                    continue;
                }
            }
            let step = self.step(arm, &q, target);
            if matches!(step.status, StepStatus::SolverFailed | StepStatus::InvalidInput) {
                return finish(ReachStatus::SolverFailed, steps, best);
            }
            q += step.dq;
            on_step(&q);
        }
        let last = (q, error_norms(&arm.fk(&q), target));
        let end = if cost(last.1) <= cost(best.1) { last } else { best };
        let (p, r) = end.1;
        if p <= settings.position_tolerance && r <= settings.rotation_tolerance {
            return finish(ReachStatus::Reached, settings.max_steps, end);
        }
        finish(ReachStatus::StepLimit, settings.max_steps, end)
    }
}

/// The outcome of a descent: where it ended and the pose error there.
fn finish<const N: usize>(status: ReachStatus, steps: usize, (q, (p, r)): (JointVector<N>, (f64, f64))) -> Reach<N> {
    Reach { q, status, steps, position_error: p, rotation_error: r }
}

/// A start drawn uniformly from the limits less the margin (continuous joints from
/// [-pi, pi]).
pub fn restart_position<const N: usize>(arm: &Arm<N>, margin: f64, rng: &mut SplitMix64) -> JointVector<N> {
    JointVector::<N>::from_fn(|i, _| match arm.joints()[i].limits.position {
        Some((lo, hi)) => rng.uniform(lo + margin, hi - margin),
        None => rng.uniform(-core::f64::consts::PI, core::f64::consts::PI),
    })
}
