//! The simulated PR2 arm: joint-level integration of position commands through a
//! first-order actuator lag, clamped to the URDF limits, and a checker that holds every
//! command to the position, velocity, acceleration and jerk limits and names the first
//! violation (the closed-loop tests fail on any).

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
        SimArm {
            position: q0,
            velocity: [0.0; JOINTS],
            lag,
            lower: std::array::from_fn(|d| j[d].limits.position.map_or(f64::NEG_INFINITY, |l| l.0)),
            upper: std::array::from_fn(|d| j[d].limits.position.map_or(f64::INFINITY, |l| l.1)),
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
    /// Above the jerk limit (from consecutive accelerations).
    Jerk,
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

/// Checks a stream of joint commands (position, velocity, acceleration) at a fixed
/// period against the arm's limits.
pub struct LimitChecker {
    dt: f64,
    lower: [f64; JOINTS],
    upper: [f64; JOINTS],
    velocity: [f64; JOINTS],
    acceleration: [f64; JOINTS],
    jerk: [f64; JOINTS],
    last_acceleration: Option<[f64; JOINTS]>,
    count: u64,
    /// Relative slack for rounding (1e-6).
    pub slack: f64,
}

impl LimitChecker {
    /// A checker for `arm`'s position and velocity limits and the given acceleration and
    /// jerk limits, for commands every `dt` seconds.
    pub fn new(arm: &Arm<JOINTS>, acceleration: [f64; JOINTS], jerk: [f64; JOINTS], dt: f64) -> LimitChecker {
        let j = arm.joints();
        LimitChecker {
            dt,
            lower: std::array::from_fn(|d| j[d].limits.position.map_or(f64::NEG_INFINITY, |l| l.0)),
            upper: std::array::from_fn(|d| j[d].limits.position.map_or(f64::INFINITY, |l| l.1)),
            velocity: std::array::from_fn(|d| j[d].limits.velocity),
            acceleration,
            jerk,
            last_acceleration: None,
            count: 0,
            slack: 1e-6,
        }
    }

    /// Commands checked so far.
    pub fn checked(&self) -> u64 {
        self.count
    }

    /// Checks one command; the first broken limit is the error.
    pub fn check(&mut self, p: &[f64; JOINTS], v: &[f64; JOINTS], a: &[f64; JOINTS]) -> Result<(), Violation> {
        self.check_after(1, p, v, a)
    }

    /// Checks a command `periods` periods after the previous one checked (more than 1
    /// when a subscriber queue dropped some under load): the jerk is then the mean over
    /// the gap, which a jerk-limited stream also keeps within the limit.
    pub fn check_after(
        &mut self,
        periods: u64,
        p: &[f64; JOINTS],
        v: &[f64; JOINTS],
        a: &[f64; JOINTS],
    ) -> Result<(), Violation> {
        let gap = self.dt * periods.max(1) as f64;
        let n = self.count;
        self.count += 1;
        let s = self.slack;
        let bad = |joint, kind, value: f64, limit: f64| Err(Violation { command: n, joint, kind, value, limit });
        for d in 0..JOINTS {
            if !(p[d].is_finite() && v[d].is_finite() && a[d].is_finite()) {
                return bad(d, LimitKind::NotFinite, p[d] + v[d] + a[d], 0.0);
            }
            if p[d] < self.lower[d] - s || p[d] > self.upper[d] + s {
                return bad(
                    d,
                    LimitKind::Position,
                    p[d],
                    if p[d] < self.lower[d] { self.lower[d] } else { self.upper[d] },
                );
            }
            if v[d].abs() > self.velocity[d] * (1.0 + s) + s {
                return bad(d, LimitKind::Velocity, v[d], self.velocity[d]);
            }
            if a[d].abs() > self.acceleration[d] * (1.0 + s) + s {
                return bad(d, LimitKind::Acceleration, a[d], self.acceleration[d]);
            }
            if let Some(last) = self.last_acceleration {
                let jerk = (a[d] - last[d]) / gap;
                if jerk.abs() > self.jerk[d] * (1.0 + s) + s {
                    return bad(d, LimitKind::Jerk, jerk, self.jerk[d]);
                }
            }
        }
        self.last_acceleration = Some(*a);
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

    #[test]
    fn the_checker_names_each_broken_limit() {
        let a = arm();
        let mut c = LimitChecker::new(&a, [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        let p = [0.0, 0.2, 0.0, -1.0, 0.0, -0.5, 0.0];
        assert!(c.check(&p, &[0.0; JOINTS], &[0.0; JOINTS]).is_ok());
        let mut v = [0.0; JOINTS];
        v[2] = 100.0;
        assert_eq!(c.check(&p, &v, &[0.0; JOINTS]).unwrap_err().kind, LimitKind::Velocity);
        let mut acc = [0.0; JOINTS];
        acc[1] = 0.1; // 0.1 per 1 ms = 100 rad/s^3 > 40
        let e = c.check(&p, &[0.0; JOINTS], &acc).unwrap_err();
        assert_eq!((e.kind, e.joint), (LimitKind::Jerk, 1));
        acc[1] = 5.0;
        assert_eq!(c.check(&p, &[0.0; JOINTS], &acc).unwrap_err().kind, LimitKind::Acceleration);
        let mut far = p;
        far[3] = 1.0;
        assert_eq!(c.check(&far, &[0.0; JOINTS], &[0.0; JOINTS]).unwrap_err().kind, LimitKind::Position);
        let mut nan = p;
        nan[0] = f64::NAN;
        assert_eq!(c.check(&nan, &[0.0; JOINTS], &[0.0; JOINTS]).unwrap_err().kind, LimitKind::NotFinite);
    }

    #[test]
    fn a_gap_in_the_stream_is_judged_by_the_mean_jerk_over_it() {
        let arm = arm();
        let mut c = LimitChecker::new(&arm, [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        let p = [0.0, 0.2, 0.0, -1.0, 0.0, -0.5, 0.0];
        let a = |x: f64| std::array::from_fn(|_| x);
        // Acceleration rising at the jerk limit: 0.04 rad/s^2 per 1 ms period.
        c.check(&p, &[0.0; JOINTS], &a(0.0)).unwrap();
        c.check(&p, &[0.0; JOINTS], &a(0.04)).unwrap();
        // Two periods later (one command dropped): 0.08 more is 40 rad/s^3 over the gap...
        c.check_after(2, &p, &[0.0; JOINTS], &a(0.12)).unwrap();
        // ...which, as if it were one period, would be twice the limit.
        let mut d = LimitChecker::new(&arm, [4.0; JOINTS], [40.0; JOINTS], 1e-3);
        d.check(&p, &[0.0; JOINTS], &a(0.04)).unwrap();
        assert_eq!(d.check(&p, &[0.0; JOINTS], &a(0.12)).unwrap_err().kind, LimitKind::Jerk);
        // A real jump is still caught across a gap.
        assert_eq!(c.check_after(2, &p, &[0.0; JOINTS], &a(0.3)).unwrap_err().kind, LimitKind::Jerk);
    }
}
