//! One differential IK step as a QP solved with clarabel.
//!
//! ```text
//! minimise   1/2 dq' (J' W J + lambda I + mu I) dq - (J' W e + mu k (q_rest - q))' dq
//! subject to max(lower + margin - q, -v dt) <= dq <= min(upper - margin - q, v dt)
//! ```
//!
//! `e` is the 6-D pose error, `W` weighs position against rotation, `lambda` is the
//! Levenberg-Marquardt damping (`lambda_min + lambda_gain * e' W e / 2`, large far
//! from the goal, vanishing near it), `mu` the optional posture weight. Continuous
//! joints have only the velocity bound. The solver is built once; each step overwrites
//! `P`, `q` and `b` in place (same sparsity), so no matrices are rebuilt.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use nalgebra::{Isometry3, SMatrix, Vector6};

use crate::arm::{Arm, JointVector};
use crate::pose::pose_error;

/// Settings of the IK step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings<const N: usize> {
    /// Weight of the position error (per m).
    pub position_weight: f64,
    /// Weight of the rotation error (per rad).
    pub rotation_weight: f64,
    /// Smallest damping.
    pub lambda_min: f64,
    /// Damping per unit of weighted squared error.
    pub lambda_gain: f64,
    /// Fraction of the pose error to remove per step (1 = all of it).
    pub gain: f64,
    /// Distance kept from hard position limits (rad or m).
    pub margin: f64,
    /// Step period (s): the velocity limits times this bound each step.
    pub dt: f64,
    /// Posture term: rest posture and its weight `mu` (0 disables it). It is a penalty in
    /// the same QP, not a null-space projection, so it biases the pose reached by roughly
    /// `mu |q_rest - q|` over the smallest squared singular value of `J`: about 1e-5
    /// keeps 1 mm accuracy on the PR2 (tested), 1e-3 does not.
    pub posture: Option<(JointVector<N>, f64)>,
    /// The largest position (m) and rotation (rad) error one step goes for: a larger
    /// error is scaled down as a whole, keeping its direction, so that a tracking loop
    /// moves the tool near the straight line to the goal (resolved-rate control). Without
    /// it a step goes for the whole error, and a large turn's linearisation swings the
    /// tool wide. `None`: the whole error (what [`IkSolver::reach`] iterates on).
    pub max_error: Option<(f64, f64)>,
}

impl<const N: usize> Default for IkSettings<N> {
    fn default() -> Self {
        IkSettings {
            position_weight: 1.0,
            rotation_weight: 0.5,
            lambda_min: 1e-6,
            lambda_gain: 1e-2,
            gain: 1.0,
            margin: 0.01,
            dt: 0.1,
            posture: None,
            max_error: None,
        }
    }
}

/// How a step went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepStatus {
    /// The QP was solved to tolerance.
    Solved,
    /// The QP stopped near a solution (clarabel's "almost solved" or iteration limit);
    /// the step is used, clamped to the bounds.
    Inaccurate,
    /// The solver failed (numerical error, infeasibility); the step is zero.
    SolverFailed,
    /// `q` or the target was not finite; the step is zero.
    InvalidInput,
}

/// The result of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<const N: usize> {
    /// The joint increment, within the bounds, never NaN.
    pub dq: JointVector<N>,
    /// How the step went.
    pub status: StepStatus,
    /// The 6-D pose error before the step.
    pub error: Vector6<f64>,
}

/// The QP IK step for an `N`-joint arm, set up once and updated in place.
pub struct IkSolver<const N: usize> {
    solver: DefaultSolver<f64>,
    settings: IkSettings<N>,
    p_values: Vec<f64>,
    q_values: Vec<f64>,
    b_values: Vec<f64>,
    lower: JointVector<N>,
    upper: JointVector<N>,
}

impl<const N: usize> IkSolver<N> {
    /// Builds the solver for `arm`: the sparsity of `P` (dense upper triangle) and `A`
    /// (`[I; -I]`) is fixed here.
    pub fn new(arm: &Arm<N>, settings: IkSettings<N>) -> IkSolver<N> {
        let mut colptr = Vec::with_capacity(N + 1);
        let mut rowval = Vec::with_capacity(N * (N + 1) / 2);
        for j in 0..N {
            colptr.push(rowval.len());
            rowval.extend(0..=j);
        }
        colptr.push(rowval.len());
        let mut p0 = vec![0.0; rowval.len()];
        for j in 0..N {
            p0[colptr[j] + j] = 1.0;
        }
        let p = CscMatrix::new(N, N, colptr, rowval, p0.clone());
        let a_colptr: Vec<usize> = (0..=N).map(|j| 2 * j).collect();
        let a_rowval: Vec<usize> = (0..N).flat_map(|j| [j, N + j]).collect();
        let a_values: Vec<f64> = (0..N).flat_map(|_| [1.0, -1.0]).collect();
        let a = CscMatrix::new(2 * N, N, a_colptr, a_rowval, a_values);
        let q0 = vec![0.0; N];
        let b0 = vec![1.0; 2 * N];
        let cones = [NonnegativeConeT(2 * N)];
        let solver_settings = DefaultSettings {
            verbose: false,
            // Data updates are refused once presolve or zero-dropping changed the
            // problem's structure; equilibration is fixed at setup, so it is off to
            // keep every step scaled the same.
            presolve_enable: false,
            input_sparse_dropzeros: false,
            equilibrate_enable: false,
            max_iter: 50,
            ..DefaultSettings::default()
        };
        let solver = DefaultSolver::new(&p, &q0, &a, &b0, &cones, solver_settings)
            .expect("a box-constrained QP of consistent dimensions is always accepted");
        let mut lower = JointVector::<N>::from_element(f64::NEG_INFINITY);
        let mut upper = JointVector::<N>::from_element(f64::INFINITY);
        for (i, j) in arm.joints().iter().enumerate() {
            if let Some((lo, hi)) = j.limits.position {
                lower[i] = lo;
                upper[i] = hi;
            }
        }
        IkSolver { solver, settings, p_values: p0, q_values: q0, b_values: b0, lower, upper }
    }

    /// The settings.
    pub fn settings(&self) -> &IkSettings<N> {
        &self.settings
    }

    /// The step bounds at `q`: position limits less the margin, velocity limits times
    /// dt. Where `q` is already past a limit the bound pulls it back no faster than the
    /// velocity limit, so the box is never empty.
    pub fn bounds(&self, arm: &Arm<N>, q: &JointVector<N>) -> (JointVector<N>, JointVector<N>) {
        let s = &self.settings;
        let mut lb = JointVector::<N>::zeros();
        let mut ub = JointVector::<N>::zeros();
        for (i, j) in arm.joints().iter().enumerate() {
            let v = j.limits.velocity * s.dt;
            let lo_room = (self.lower[i] + s.margin) - q[i];
            let hi_room = (self.upper[i] - s.margin) - q[i];
            lb[i] = lo_room.max(-v).min(v);
            ub[i] = hi_room.min(v).max(-v).max(lb[i]);
        }
        (lb, ub)
    }

    /// One step from `q` toward `target`.
    pub fn step(&mut self, arm: &Arm<N>, q: &JointVector<N>, target: &Isometry3<f64>) -> Step<N> {
        let zero = JointVector::<N>::zeros();
        let target_ok = target.translation.vector.iter().chain(target.rotation.coords.iter()).all(|v| v.is_finite());
        if !q.iter().all(|v| v.is_finite()) || !target_ok {
            return Step { dq: zero, status: StepStatus::InvalidInput, error: Vector6::zeros() };
        }
        let (pose, jac) = arm.fk_jacobian(q);
        let error = pose_error(&pose, target);
        let (h, g) = self.objective(q, &jac, &error);
        let (lb, ub) = self.bounds(arm, q);
        let status = self.solve(&h, &g, &lb, &ub);
        let x = &self.solver.solution.x;
        if status == StepStatus::SolverFailed || x.len() != N || !x.iter().all(|v| v.is_finite()) {
            return Step { dq: zero, status: StepStatus::SolverFailed, error };
        }
        // An interior-point solution meets the bounds only to its tolerance; clamping
        // makes "never leaves the limits" exact.
        let dq = JointVector::<N>::from_fn(|i, _| x[i].clamp(lb[i], ub[i]));
        Step { dq, status, error }
    }

    /// The QP's cost `0.5 dq' H dq + g' dq`: the weighted, bounded pose error through
    /// the Jacobian, damped (more the larger the error), with the posture pull.
    fn objective(
        &self,
        q: &JointVector<N>,
        jac: &SMatrix<f64, 6, N>,
        error: &Vector6<f64>,
    ) -> (SMatrix<f64, N, N>, JointVector<N>) {
        let s = self.settings;
        let e = error * (s.gain * bounded_scale(error, s.max_error));
        let (pw, rw) = (s.position_weight, s.rotation_weight);
        let w = Vector6::new(pw, pw, pw, rw, rw, rw);
        let we = e.component_mul(&w);
        let lambda = s.lambda_min + s.lambda_gain * 0.5 * e.dot(&we);
        let wj = SMatrix::<f64, 6, N>::from_fn(|r, c| w[r] * jac[(r, c)]);
        let mut h = jac.transpose() * wj;
        let mut g = -(jac.transpose() * we);
        for i in 0..N {
            h[(i, i)] += lambda;
        }
        if let Some((rest, mu)) = s.posture
            && mu > 0.0
        {
            for i in 0..N {
                h[(i, i)] += mu;
                g[i] -= mu * s.gain * (rest[i] - q[i]);
            }
        }
        (h, g)
    }

    /// Loads the cost and the step bounds into the solver's fixed pattern and solves.
    fn solve(
        &mut self,
        h: &SMatrix<f64, N, N>,
        g: &JointVector<N>,
        lb: &JointVector<N>,
        ub: &JointVector<N>,
    ) -> StepStatus {
        let mut k = 0;
        for c in 0..N {
            for r in 0..=c {
                self.p_values[k] = h[(r, c)];
                k += 1;
            }
        }
        for i in 0..N {
            self.q_values[i] = g[i];
            self.b_values[i] = ub[i];
            self.b_values[N + i] = -lb[i];
        }
        let updated = self
            .solver
            .update_P(&self.p_values)
            .and_then(|()| self.solver.update_q(&self.q_values))
            .and_then(|()| self.solver.update_b(&self.b_values));
        if updated.is_err() {
            return StepStatus::SolverFailed;
        }
        self.solver.solve();
        match self.solver.solution.status {
            SolverStatus::Solved => StepStatus::Solved,
            SolverStatus::AlmostSolved | SolverStatus::MaxIterations | SolverStatus::InsufficientProgress => {
                StepStatus::Inaccurate
            }
            _ => StepStatus::SolverFailed,
        }
    }
}

/// The factor (<= 1) that brings `error`'s position part within `bound.0` and its
/// rotation part within `bound.1`, the same for both so the error keeps its direction.
fn bounded_scale(error: &Vector6<f64>, bound: Option<(f64, f64)>) -> f64 {
    let Some((p, r)) = bound else { return 1.0 };
    let (ep, er) = (error.fixed_rows::<3>(0).norm(), error.fixed_rows::<3>(3).norm());
    let k = |bound: f64, norm: f64| if norm > bound { bound / norm } else { 1.0 };
    k(p, ep).min(k(r, er))
}
