//! The closed-form jerk-limited brake: from any joint state (position, velocity,
//! acceleration) to rest in the least time the acceleration and jerk limits allow, per
//! joint, with no solver. It is what the command envelope falls back on when Ruckig,
//! the commands or the inputs cannot be trusted, so it has to work where they failed.
//!
//! Per joint the profile is at most three phases of constant jerk: jerk `-J` until the
//! acceleration reaches the braking value `a_p`, a plateau at `a_p` (only when `a_p`
//! would exceed the acceleration limit), then jerk `+J` back to zero acceleration, at
//! which moment the velocity is zero too. With `s` the sign of the velocity left once
//! the acceleration is ramped to zero (`v + a|a|/2J`), the joint is mirrored so that
//! value is positive, and
//!
//! - no plateau: `a_p = -sqrt(J v + a^2/2)`;
//! - plateau (when that is below `-A`): `a_p = -A`, `t2 = (v + a^2/2J - A^2/J) / A`;
//! - `t1 = (a - a_p)/J`, `t3 = -a_p/J`.
//!
//! Each phase is integrated exactly, so sampled positions of the brake have finite
//! differences within the same limits (a divided difference is an average of the
//! derivative it stands for).

/// One joint's brake profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointBrake {
    /// The state the brake starts from (position, velocity, acceleration).
    start: [f64; 3],
    /// +1 or -1: the mirror that makes the residual velocity positive.
    sign: f64,
    jerk: f64,
    /// Phase durations (s).
    phases: [f64; 3],
    /// The mirrored state at the start of each phase (relative position).
    knots: [[f64; 3]; 3],
}

/// A state advanced `t` seconds under constant jerk `j`.
fn advance([x, v, a]: [f64; 3], j: f64, t: f64) -> [f64; 3] {
    [x + v * t + a * t * t / 2.0 + j * t * t * t / 6.0, v + a * t + j * t * t / 2.0, a + j * t]
}

impl JointBrake {
    /// The brake from `(p, v, a)` under acceleration limit `max_acceleration` and jerk
    /// limit `max_jerk` (both > 0). An acceleration already beyond the limit is ramped
    /// down at the jerk limit like any other.
    pub fn new(p: f64, v: f64, a: f64, max_acceleration: f64, max_jerk: f64) -> JointBrake {
        let (big_a, j) = (max_acceleration, max_jerk);
        let residual = v + a * a.abs() / (2.0 * j);
        let sign = if residual >= 0.0 { 1.0 } else { -1.0 };
        let (v, a) = (sign * v, sign * a);
        // Rounding can leave the radicand a hair below zero when the residual is zero.
        let peak = (j * v + a * a / 2.0).max(0.0).sqrt();
        let (a_p, plateau) = if peak > big_a {
            (-big_a, ((v + a * a / (2.0 * j) - big_a * big_a / j) / big_a).max(0.0))
        } else {
            (-peak, 0.0)
        };
        let phases = [((a - a_p) / j).max(0.0), plateau, (-a_p / j).max(0.0)];
        let k0 = [0.0, v, a];
        let k1 = advance(k0, -j, phases[0]);
        let k2 = advance(k1, 0.0, phases[1]);
        JointBrake { start: [p, sign * v, sign * a], sign, jerk: j, phases, knots: [k0, k1, k2] }
    }

    /// How long the brake takes (s).
    pub fn duration(&self) -> f64 {
        self.phases.iter().sum()
    }

    /// Position, velocity and acceleration `t` seconds after the start; from the end
    /// on, the final position at exact rest.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let jerks = [-self.jerk, 0.0, self.jerk];
        let mut t0 = 0.0;
        for ((knot, jerk), phase) in self.knots.iter().zip(jerks).zip(self.phases) {
            if t < t0 + phase {
                return self.unmirror(advance(*knot, jerk, (t - t0).max(0.0)));
            }
            t0 += phase;
        }
        let [x, _, _] = advance(self.knots[2], self.jerk, self.phases[2]);
        self.unmirror([x, 0.0, 0.0])
    }

    fn unmirror(&self, [x, v, a]: [f64; 3]) -> [f64; 3] {
        [self.start[0] + self.sign * x, self.sign * v, self.sign * a]
    }
}

/// A brake for every joint of an arm: each joint on its own time-optimal profile (they
/// need not end together; a braking arm need not keep its path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Brake<const N: usize> {
    joints: [JointBrake; N],
}

impl<const N: usize> Brake<N> {
    /// The brake from state `(p, v, a)` under per-joint limits.
    pub fn new(p: &[f64; N], v: &[f64; N], a: &[f64; N], max_acceleration: &[f64; N], max_jerk: &[f64; N]) -> Brake<N> {
        Brake { joints: std::array::from_fn(|d| JointBrake::new(p[d], v[d], a[d], max_acceleration[d], max_jerk[d])) }
    }

    /// Until the last joint is at rest (s).
    pub fn duration(&self) -> f64 {
        self.joints.iter().map(JointBrake::duration).fold(0.0, f64::max)
    }

    /// The arm's state `t` seconds after the start.
    pub fn at(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]) {
        let s: [[f64; 3]; N] = std::array::from_fn(|d| self.joints[d].at(t));
        (std::array::from_fn(|d| s[d][0]), std::array::from_fn(|d| s[d][1]), std::array::from_fn(|d| s[d][2]))
    }
}

/// The longest a brake can take from a state a jerk-limited trajectory within these
/// limits can be in (|v| <= `max_velocity`, |a| <= `max_acceleration`, and never a state
/// that must overshoot the velocity limit): the worst of the states on that boundary.
pub fn worst_stop_time(max_velocity: f64, max_acceleration: f64, max_jerk: f64) -> f64 {
    // The worst states accelerate toward the velocity limit: v + a^2/2J <= vmax, a >= 0.
    // The stop time grows with both, so it is largest on that curve; sample it.
    let (vm, am, j) = (max_velocity, max_acceleration, max_jerk);
    let a_top = am.min((2.0 * j * vm).sqrt());
    (0..=1000)
        .map(|k| {
            let a = a_top * k as f64 / 1000.0;
            let v = vm - a * a / (2.0 * j);
            JointBrake::new(0.0, v, a, am, j).duration()
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared::SplitMix64;

    const A: f64 = 4.0;
    const J: f64 = 40.0;
    const DT: f64 = 1e-3;

    /// Samples a brake every DT and checks its finite differences against the limits.
    fn check_samples(b: &JointBrake, prev: [f64; 3], vmax: f64) {
        let n = (b.duration() / DT).ceil() as usize + 3;
        let mut p: Vec<f64> = vec![prev[0] - prev[1] * DT + prev[2] * DT * DT / 2.0, prev[0]];
        for k in 1..=n {
            let [x, v, a] = b.at(k as f64 * DT);
            assert!(a.abs() <= A.max(prev[2].abs()) + 1e-9, "a {a}");
            assert!(v.abs() <= vmax + 1e-9, "v {v}");
            p.push(x);
        }
        for w in p.windows(4).skip(1) {
            let jerk = (w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]) / (DT * DT * DT);
            assert!(jerk.abs() <= J * 1.001 + 1e-3, "jerk {jerk}");
        }
        let end = b.at(b.duration());
        assert_eq!((end[1], end[2]), (0.0, 0.0));
    }

    #[test]
    fn from_rest_it_is_already_at_rest() {
        let b = JointBrake::new(0.3, 0.0, 0.0, A, J);
        assert_eq!(b.duration(), 0.0);
        assert_eq!(b.at(0.0), [0.3, 0.0, 0.0]);
    }

    #[test]
    fn a_fast_joint_brakes_on_the_plateau_and_stops_where_the_formula_says() {
        // From 2 rad/s: 0.1 s ramp, 0.4 s at -4 rad/s^2, 0.1 s ramp back; distance
        // 2 * 0.6 / 2 = 0.6 rad (symmetric trapezoid of deceleration).
        let b = JointBrake::new(1.0, 2.0, 0.0, A, J);
        assert!((b.duration() - 0.6).abs() < 1e-12, "{}", b.duration());
        let [x, v, a] = b.at(10.0);
        assert!((x - 1.6).abs() < 1e-12, "{x}");
        assert_eq!((v, a), (0.0, 0.0));
        check_samples(&b, [1.0, 2.0, 0.0], 2.0);
    }

    #[test]
    fn every_state_within_the_limits_comes_to_rest_within_them() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..2000 {
            let v = rng.uniform(-3.0, 3.0);
            let a = rng.uniform(-A, A);
            let b = JointBrake::new(-0.5, v, a, A, J);
            // The brake may first finish an acceleration that was already under way.
            let vpeak = v.abs() + a * a / (2.0 * J);
            check_samples(&b, [-0.5, v, a], vpeak);
            assert!(b.duration() <= worst_stop_time(vpeak, A, J) + 1e-9);
        }
    }

    #[test]
    fn the_worst_case_is_the_fastest_state() {
        // Worst: still accelerating at 4 rad/s^2 at 2.8 rad/s (just able to level off
        // at 3): 0.2 s to turn the acceleration round, (2.8 + 0.2 - 0.4)/4 = 0.65 s
        // at -4, 0.1 s back to zero: 0.95 s. Level at 3 rad/s it would be 0.85 s.
        let t = worst_stop_time(3.0, A, J);
        assert!((t - 0.95).abs() < 1e-3, "{t}");
        assert!((JointBrake::new(0.0, 3.0, 0.0, A, J).duration() - 0.85).abs() < 1e-12);
        assert!(worst_stop_time(1.0, A, J) < t);
    }
}
