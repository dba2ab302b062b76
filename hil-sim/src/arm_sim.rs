//! The simulated PR2 arm: joint-level integration of position commands through a
//! first-order actuator lag, clamped to the URDF limits, and a checker that holds every
//! command to the position, velocity, acceleration and jerk limits, derived from the
//! commanded positions themselves, and names the first violation (the closed-loop
//! tests fail on any).

use kinematics::Arm;
use shared::messages::JOINTS;

/// The simulated arm's joint state.
#[derive(Clone, Debug, PartialEq)]
pub struct SimArm {
    position: [f64; JOINTS],
    velocity: [f64; JOINTS],
    /// Actuator time constant (s): the joint follows its command as `1 / (1 + tau s)`.
    pub lag: f64,
    lower: [f64; JOINTS],
    upper: [f64; JOINTS],
    max_velocity: [f64; JOINTS],
}

impl SimArm {
    /// An arm at rest at `q0` with actuator lag `lag` (s).
    pub fn new(arm: &Arm<JOINTS>, q0: [f64; JOINTS], lag: f64) -> SimArm {
        let j = arm.joints();
        let (lower, upper) = runtime::position_limits(arm);
        SimArm {
            position: q0,
            velocity: [0.0; JOINTS],
            lag,
            lower,
            upper,
            max_velocity: std::array::from_fn(|d| j[d].limits.velocity),
        }
    }

    /// Joint positions.
    pub fn position(&self) -> [f64; JOINTS] {
        self.position
    }

    /// Joint velocities.
    pub fn velocity(&self) -> [f64; JOINTS] {
        self.velocity
    }

    /// Advances `dt` seconds toward the commanded positions (exact discretisation of
    /// the lag for a command held over the step), within the position and velocity
    /// limits.
    pub fn step(&mut self, command: &[f64; JOINTS], dt: f64) {
        let alpha = if self.lag > 0.0 { 1.0 - (-dt / self.lag).exp() } else { 1.0 };
        for (d, &c) in command.iter().enumerate() {
            let want = self.position[d] + alpha * (c - self.position[d]);
            let v = ((want - self.position[d]) / dt).clamp(-self.max_velocity[d], self.max_velocity[d]);
            self.position[d] = (self.position[d] + v * dt).clamp(self.lower[d], self.upper[d]);
            self.velocity[d] = v;
        }
    }
}

/// Which limit a command broke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LimitKind {
    /// Outside the joint's position range.
    Position,
    /// Faster than the velocity limit.
    Velocity,
    /// Above the acceleration limit.
    Acceleration,
    /// Above the jerk limit (from successive positions).
    Jerk,
    /// The reported velocity or acceleration disagrees with what the positions do.
    Reported,
    /// Not a finite number.
    NotFinite,
}

/// A broken limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Violation {
    /// Command index.
    pub command: u64,
    /// Joint.
    pub joint: usize,
    /// Which limit.
    pub kind: LimitKind,
    /// The value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "command {}: joint {} {:?} {} exceeds its limit {}",
            self.command, self.joint, self.kind, self.value, self.limit
        )
    }
}

/// How many units in the last place a commanded position may be off by rounding, per
/// unit of its magnitude (Ruckig's few operations per sample).
const ROUNDING_ULPS: f64 = 4.0;

/// Checks a stream of joint commands against the arm's limits from what the commands
/// do, not only what they say: velocity, acceleration and jerk are divided differences
/// of successive commanded positions at their time stamps (a divided difference is an
/// average of the derivative it stands for, so a command stream within the limits has
/// them within the limits too, gaps included), and each command's reported velocity and
/// acceleration must agree with them. Times are integer nanoseconds and the differences
/// are taken from the oldest of the window: an hour's stamp as f64 seconds has an ulp
/// of 4.5e-13 s, which a third difference over 1 ms turns into a jerk error of about
/// 2e-3 rad/s^3 per rad/s of velocity (the hour-long soak's "violations" past 2048 s).
/// One checker lives across runtime and simulator
/// restarts; only a move of the simulated arm by the simulator itself (a new world)
/// re-bases it ([`LimitChecker::rebase`]).
pub struct LimitChecker {
    dt_ns: i128,
    lower: [f64; JOINTS],
    upper: [f64; JOINTS],
    velocity: [f64; JOINTS],
    acceleration: [f64; JOINTS],
    jerk: [f64; JOINTS],
    /// The last commands' times (ns) and positions, oldest first (`len` of them).
    history: [(i128, [f64; JOINTS]); 3],
    len: usize,
    count: u64,
    /// Relative slack for rounding (1e-6).
    pub slack: f64,
}

impl LimitChecker {
    /// A checker for `arm`'s position and velocity limits and the given acceleration and
    /// jerk limits, for commands every `dt` seconds.
    pub fn new(arm: &Arm<JOINTS>, acceleration: [f64; JOINTS], jerk: [f64; JOINTS], dt: f64) -> LimitChecker {
        let j = arm.joints();
        let (lower, upper) = runtime::position_limits(arm);
        LimitChecker {
            dt_ns: (dt * 1e9).round() as i128,
            lower,
            upper,
            velocity: std::array::from_fn(|d| j[d].limits.velocity),
            acceleration,
            jerk,
            history: [(0, [0.0; JOINTS]); 3],
            len: 0,
            count: 0,
            slack: 1e-6,
        }
    }

    /// Commands checked so far.
    pub fn checked(&self) -> u64 {
        self.count
    }

    /// The arm was put at rest at `q` at time `t_ns` (ns) by the simulator (a new
    /// world): the next command is judged as a motion from rest there.
    pub fn rebase(&mut self, t_ns: u64, q: [f64; JOINTS]) {
        let t = i128::from(t_ns);
        self.history = std::array::from_fn(|k| (t - (2 - k) as i128 * self.dt_ns, q));
        self.len = 3;
    }

    /// Checks one command one period after the previous one; the first broken limit is
    /// the error.
    pub fn check(&mut self, p: &[f64; JOINTS], v: &[f64; JOINTS], a: &[f64; JOINTS]) -> Result<(), Violation> {
        self.check_after(1, p, v, a)
    }

    /// Checks a command `periods` periods after the previous one (more than 1 when a
    /// subscriber queue dropped some under load, or across a restart).
    pub fn check_after(
        &mut self,
        periods: u64,
        p: &[f64; JOINTS],
        v: &[f64; JOINTS],
        a: &[f64; JOINTS],
    ) -> Result<(), Violation> {
        let t = self.last_time().map_or(0, |t| t + self.dt_ns * i128::from(periods.max(1)));
        self.judge_and_keep(t, p, v, a)
    }

    /// Checks a command stamped `t_ns` (ns).
    pub fn check_at(
        &mut self,
        t_ns: u64,
        p: &[f64; JOINTS],
        v: &[f64; JOINTS],
        a: &[f64; JOINTS],
    ) -> Result<(), Violation> {
        self.judge_and_keep(i128::from(t_ns), p, v, a)
    }

    fn judge_and_keep(
        &mut self,
        t: i128,
        p: &[f64; JOINTS],
        v: &[f64; JOINTS],
        a: &[f64; JOINTS],
    ) -> Result<(), Violation> {
        let n = self.count;
        self.count += 1;
        let r = self.judge(n, t, p, v, a);
        if self.len == 3 {
            self.history.rotate_left(1);
            self.len = 2;
        }
        self.history[self.len] = (t, *p);
        self.len += 1;
        r
    }

    /// The time (ns) of the last command checked (0 before any).
    pub fn time_ns(&self) -> u64 {
        self.last_time().map_or(0, |t| u64::try_from(t).unwrap_or(0))
    }

    fn last_time(&self) -> Option<i128> {
        self.len.checked_sub(1).map(|k| self.history[k].0)
    }

    fn judge(&self, n: u64, t: i128, p: &[f64; JOINTS], v: &[f64; JOINTS], a: &[f64; JOINTS]) -> Result<(), Violation> {
        self.judge_reported(n, p, v, a)?;
        self.judge_differences(n, t, p, v, a)
    }

    /// The command's own values: finite, within the position limits, its reported
    /// velocity and acceleration within theirs.
    fn judge_reported(&self, n: u64, p: &[f64; JOINTS], v: &[f64; JOINTS], a: &[f64; JOINTS]) -> Result<(), Violation> {
        let s = self.slack;
        let bad = |joint, kind, value: f64, limit: f64| Err(Violation { command: n, joint, kind, value, limit });
        let over = |x: f64, limit: f64| x.abs() > limit * (1.0 + s) + s;
        for d in 0..JOINTS {
            if !(p[d].is_finite() && v[d].is_finite() && a[d].is_finite()) {
                return bad(d, LimitKind::NotFinite, p[d] + v[d] + a[d], 0.0);
            }
            if p[d] < self.lower[d] - s || p[d] > self.upper[d] + s {
                let limit = if p[d] < self.lower[d] { self.lower[d] } else { self.upper[d] };
                return bad(d, LimitKind::Position, p[d], limit);
            }
            if over(v[d], self.velocity[d]) {
                return bad(d, LimitKind::Velocity, v[d], self.velocity[d]);
            }
            if over(a[d], self.acceleration[d]) {
                return bad(d, LimitKind::Acceleration, a[d], self.acceleration[d]);
            }
        }
        Ok(())
    }

    /// The times `x` (s from the oldest, exact for any window under 2^53 ns) and
    /// positions `y` of the last commands and this one, and how many there are.
    fn samples(&self, t: i128, p: &[f64; JOINTS]) -> ([f64; 4], [[f64; JOINTS]; 4], usize) {
        let k = self.len;
        let t0 = if k == 0 { t } else { self.history[0].0 };
        let secs = |ti: i128| (ti - t0) as f64 * 1e-9;
        let mut x = [0.0; 4];
        let mut y = [[0.0; JOINTS]; 4];
        for (i, (ti, pi)) in self.history[..k].iter().enumerate() {
            x[i] = secs(*ti);
            y[i] = *pi;
        }
        x[k] = secs(t);
        y[k] = *p;
        (x, y, k + 1)
    }

    /// What the positions do (divided differences over the last commands and this
    /// one: velocity, acceleration, jerk), then whether the reports agree with it.
    fn judge_differences(
        &self,
        n: u64,
        t: i128,
        p: &[f64; JOINTS],
        v: &[f64; JOINTS],
        a: &[f64; JOINTS],
    ) -> Result<(), Violation> {
        let s = self.slack;
        let bad = |joint, kind, value: f64, limit: f64| Err(Violation { command: n, joint, kind, value, limit });
        let over = |x: f64, limit: f64| x.abs() > limit * (1.0 + s) + s;
        let (x, y, m) = self.samples(t, p);
        for d in 0..JOINTS {
            let f1 = |i: usize| (y[i + 1][d] - y[i][d]) / (x[i + 1] - x[i]);
            let f2 = |i: usize| (f1(i + 1) - f1(i)) / (x[i + 2] - x[i]);
            let (dv, da, dj) = (
                (m >= 2).then(|| f1(m - 2)),
                (m >= 3).then(|| 2.0 * f2(m - 3)),
                (m == 4).then(|| 6.0 * (f2(1) - f2(0)) / (x[3] - x[0])),
            );
            // Rounding of the positions themselves, amplified by each difference: 2^k
            // terms of k! / h^k (a 1e-15 rad error is 3e-5 rad/s^3 at 1 ms).
            let scale = 1.0 + y[..m].iter().fold(0.0f64, |a, q| a.max(q[d].abs()));
            let h = (1..m).map(|i| x[i] - x[i - 1]).fold(f64::INFINITY, f64::min);
            let rounding = |k: i32, fact: f64| ROUNDING_ULPS * f64::EPSILON * scale * 2f64.powi(k) * fact / h.powi(k);
            // What the positions do first, then whether the reports agree with it.
            for (x_d, limit, kind) in [
                (dv, self.velocity[d] + rounding(1, 1.0), LimitKind::Velocity),
                (da, self.acceleration[d] + rounding(2, 2.0), LimitKind::Acceleration),
                (dj, self.jerk[d] + rounding(3, 6.0), LimitKind::Jerk),
            ] {
                if let Some(x_d) = x_d
                    && over(x_d, limit)
                {
                    return bad(d, kind, x_d, limit);
                }
            }
            if let Some(dv) = dv {
                // The reported velocity is the end of the period the difference averages.
                let band = self.acceleration[d] * (x[m - 1] - x[m - 2]) / 2.0;
                if over(v[d] - dv, band) {
                    return bad(d, LimitKind::Reported, v[d] - dv, band);
                }
            }
            if let Some(da) = da {
                let band = self.jerk[d] * (x[m - 1] - x[m - 3]);
                if over(a[d] - da, band) {
                    return bad(d, LimitKind::Reported, a[d] - da, band);
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Arm<JOINTS> {
        kinematics::pr2::right_arm(0.1).unwrap()
    }

    #[test]
    fn the_lagged_joint_converges_to_a_held_command() {
        let mut s = SimArm::new(&arm(), [0.0, 0.2, 0.0, -1.0, 0.0, -0.5, 0.0], 0.02);
        // Small steps, so the velocity limit does not bind.
        let cmd = [-0.01, 0.21, 0.01, -0.99, 0.02, -0.49, 0.01];
        s.step(&cmd, 1e-3);
        // One time constant's worth after 20 steps of 1 ms: about 63 % of the way.
        for _ in 1..20 {
            s.step(&cmd, 1e-3);
        }
        let frac = s.position()[4] / 0.02;
        assert!((frac - 0.632).abs() < 0.01, "{frac}");
        for _ in 0..1000 {
            s.step(&cmd, 1e-3);
        }
        assert!(s.position().iter().zip(&cmd).all(|(a, b)| (a - b).abs() < 1e-9));
    }

    #[test]
    fn position_and_velocity_limits_bind() {
        let a = arm();
        let mut s = SimArm::new(&a, [0.0, 0.2, 0.0, -1.0, 0.0, -0.5, 0.0], 0.0);
        s.step(&[0.0, 0.2, 0.0, 5.0, 0.0, -0.5, 0.0], 1e-3);
        let vmax = a.joints()[3].limits.velocity;
        assert!((s.velocity()[3] - vmax).abs() < 1e-12, "velocity not clamped");
        let hi = a.joints()[3].limits.position.unwrap().1;
        for _ in 0..10_000 {
            s.step(&[0.0, 0.2, 0.0, 5.0, 0.0, -0.5, 0.0], 1e-3);
        }
        assert_eq!(s.position()[3], hi);
    }

    /// A jerk-limited stream: jerk `j` from rest at `p0`, exactly integrated.
    fn ramp(p0: [f64; JOINTS], j: f64, n: usize) -> Vec<[[f64; JOINTS]; 3]> {
        profile(p0, &vec![j; n])
    }

    /// A stream from rest at `p0` with jerk `jerks[k]` in period `k`.
    fn profile(p0: [f64; JOINTS], jerks: &[f64]) -> Vec<[[f64; JOINTS]; 3]> {
        let dt = 1e-3;
        let (mut p, mut v, mut a) = (p0, [0.0; JOINTS], [0.0; JOINTS]);
        let mut out = vec![[p, v, a]];
        for &j in jerks {
            for d in 0..JOINTS {
                p[d] += v[d] * dt + a[d] * dt * dt / 2.0 + j * dt * dt * dt / 6.0;
                v[d] += a[d] * dt + j * dt * dt / 2.0;
                a[d] += j * dt;
            }
            out.push([p, v, a]);
        }
        out
    }

    const P: [f64; JOINTS] = [0.0, 0.2, 0.0, -1.0, 0.0, -0.5, 0.0];

    #[test]
    fn a_jerk_limited_stream_passes() {
        let mut c = LimitChecker::new(&arm(), [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        for [p, v, a] in ramp(P, 40.0, 99) {
            c.check(&p, &v, &a).unwrap_or_else(|e| panic!("{e}"));
        }
        assert_eq!(c.checked(), 100);
    }

    #[test]
    fn a_stream_an_hour_in_is_judged_as_at_the_start() {
        // Jerk at the limit, a long ramp to 0.65 rad/s, jerk at the limit again: stamps
        // as f64 seconds 3500 s in made this a "violation" of 6e-4 rad/s^3.
        let jerks: Vec<f64> =
            [(40.0, 50), (0.0, 300), (-40.0, 50)].iter().flat_map(|&(j, n)| std::iter::repeat_n(j, n)).collect();
        for start_s in [0, 2050, 3500] {
            let mut c = LimitChecker::new(&arm(), [4.0; JOINTS], [40.0; JOINTS], 1e-3);
            c.slack = 0.0;
            let t0: u64 = start_s * 1_000_000_000;
            c.rebase(t0, P);
            for (k, [p, v, a]) in profile(P, &jerks).into_iter().enumerate().skip(1) {
                c.check_at(t0 + k as u64 * 1_000_000, &p, &v, &a).unwrap_or_else(|e| panic!("{start_s} s in: {e}"));
            }
        }
    }

    #[test]
    fn the_checker_names_each_broken_limit() {
        let a = arm();
        let new = || LimitChecker::new(&a, [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        let zero = [0.0; JOINTS];
        let mut c = new();
        let mut v = zero;
        v[2] = 100.0;
        assert_eq!(c.check(&P, &v, &zero).unwrap_err().kind, LimitKind::Velocity);
        let mut acc = zero;
        acc[1] = 5.0;
        assert_eq!(new().check(&P, &zero, &acc).unwrap_err().kind, LimitKind::Acceleration);
        let mut far = P;
        far[3] = 1.0;
        assert_eq!(new().check(&far, &zero, &zero).unwrap_err().kind, LimitKind::Position);
        let mut nan = P;
        nan[0] = f64::NAN;
        assert_eq!(new().check(&nan, &zero, &zero).unwrap_err().kind, LimitKind::NotFinite);
    }

    #[test]
    fn a_jump_that_reports_rest_is_seen_in_the_positions() {
        let mut c = LimitChecker::new(&arm(), [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        c.rebase(0, P);
        // 1 mm in one period at "zero" velocity: the positions move at 1 rad/s from rest.
        let mut q = P;
        q[4] += 1e-3;
        let e = c.check(&q, &[0.0; JOINTS], &[0.0; JOINTS]).unwrap_err();
        assert_eq!((e.kind, e.joint), (LimitKind::Acceleration, 4));
        // A tiny step (1e-7 rad) stays under the acceleration limit but not the jerk's.
        let mut c = LimitChecker::new(&arm(), [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        c.rebase(0, P);
        q = P;
        q[4] += 1e-7;
        assert_eq!(c.check(&q, &[0.0; JOINTS], &[0.0; JOINTS]).unwrap_err().kind, LimitKind::Jerk);
    }

    #[test]
    fn reported_motion_must_match_the_positions() {
        let mut c = LimitChecker::new(&arm(), [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        c.rebase(0, P);
        let mut v = [0.0; JOINTS];
        v[1] = 0.5;
        let e = c.check(&P, &v, &[0.0; JOINTS]).unwrap_err();
        assert_eq!((e.kind, e.joint), (LimitKind::Reported, 1));
    }

    #[test]
    fn a_gap_in_the_stream_is_judged_over_the_gap() {
        let arm = arm();
        let s = ramp(P, 40.0, 60);
        // Every third command only: the divided differences span the gaps.
        let mut c = LimitChecker::new(&arm, [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        for [p, v, a] in s.iter().step_by(3) {
            c.check_after(3, p, v, a).unwrap_or_else(|e| panic!("{e}"));
        }
        // The same commands judged as one period apart are a jerk far over the limit.
        let mut d = LimitChecker::new(&arm, [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        let r: Result<Vec<()>, Violation> = s.iter().step_by(3).map(|[p, v, a]| d.check(p, v, a)).collect();
        assert!(r.is_err());
    }
}
