//! The command envelope: the last gate between the controller and the command port.
//! Every command it lets through is finite, within the URDF position and velocity
//! limits and the acceleration limit, and consistent with the one before it: what a
//! jerk-bounded motion from the previous state can reach in one period. The measured
//! arm must follow within a bound. On any breach, on a Ruckig error, a stop request or
//! a lost port it latches the fault with its cause and publishes, from the last good
//! command on, the closed-form jerk-limited [`Brake`] instead; the latch holds the arm
//! at rest until it is cleared (a new goal once the brake has ended). Nothing here
//! allocates.

use shared::messages::FaultCode;

use crate::arm::brake::Brake;

/// What the envelope holds commands to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeLimits<const N: usize> {
    /// Command period (s).
    pub dt: f64,
    /// Lower position limits (rad or m; `-inf` for a continuous joint).
    pub lower: [f64; N],
    /// Upper position limits.
    pub upper: [f64; N],
    /// Velocity limits.
    pub velocity: [f64; N],
    /// Acceleration limits (also the brake's).
    pub acceleration: [f64; N],
    /// Jerk limits (also the brake's).
    pub jerk: [f64; N],
    /// Largest distance between the measured and the commanded position of a joint.
    pub following: f64,
}

/// Why the envelope stopped passing commands (the latched cause).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Breach {
    /// A command value was NaN or infinite.
    NotFinite {
        /// Joint.
        joint: usize,
    },
    /// A commanded position outside the joint's range.
    Position {
        /// Joint.
        joint: usize,
        /// The position.
        value: f64,
    },
    /// A commanded velocity above the limit.
    Velocity {
        /// Joint.
        joint: usize,
        /// The velocity.
        value: f64,
    },
    /// A commanded acceleration above the limit.
    Acceleration {
        /// Joint.
        joint: usize,
        /// The acceleration.
        value: f64,
    },
    /// A command no jerk-limited motion from the previous one reaches in one period.
    Jump {
        /// Joint.
        joint: usize,
        /// Which derivative jumped: 0 position, 1 velocity, 2 acceleration.
        order: u8,
        /// By how much more than a jerk-limited motion allows.
        excess: f64,
    },
    /// The measured arm is too far from where it was commanded.
    Following {
        /// Joint.
        joint: usize,
        /// Measured minus commanded.
        error: f64,
    },
    /// Ruckig refused the limits or the state.
    Trajectory,
    /// The process was asked to stop (SIGINT, SIGTERM).
    Stop,
    /// An inbound port failed.
    PortLost,
    /// No valid frame within the timeout while a goal was tracked.
    FrameTimeout,
    /// No valid joint state within the timeout.
    ArmSilent,
}

impl Breach {
    /// The status message's code for it.
    pub fn code(&self) -> FaultCode {
        match self {
            Breach::NotFinite { .. }
            | Breach::Position { .. }
            | Breach::Velocity { .. }
            | Breach::Acceleration { .. }
            | Breach::Jump { .. } => FaultCode::Envelope,
            Breach::Following { .. } => FaultCode::FollowingError,
            Breach::Trajectory => FaultCode::Trajectory,
            Breach::Stop => FaultCode::Stop,
            Breach::PortLost => FaultCode::PortLost,
            Breach::FrameTimeout => FaultCode::FrameTimeout,
            Breach::ArmSilent => FaultCode::BadJointState,
        }
    }

    /// Whether the latch clears itself once the brake has ended and the input is back
    /// (a watchdog's hold); every other cause waits for a new goal.
    pub fn clears_itself(&self) -> bool {
        matches!(self, Breach::FrameTimeout | Breach::ArmSilent)
    }
}

/// The envelope's state: the last command published, and the brake once tripped.
pub struct Envelope<const N: usize> {
    limits: EnvelopeLimits<N>,
    last: Option<[[f64; N]; 3]>,
    brake: Option<(Brake<N>, u64)>,
    latched: Option<Breach>,
    trips: u64,
}

/// Relative rounding allowance on every bound.
const SLACK: f64 = 1e-6;

fn within(x: f64, bound: f64) -> bool {
    x.abs() <= bound * (1.0 + SLACK) + 1e-12
}

impl<const N: usize> Envelope<N> {
    /// An envelope that has published nothing yet.
    pub fn new(limits: EnvelopeLimits<N>) -> Envelope<N> {
        Envelope { limits, last: None, brake: None, latched: None, trips: 0 }
    }

    /// The limits.
    pub fn limits(&self) -> &EnvelopeLimits<N> {
        &self.limits
    }

    /// The latched fault, if any.
    pub fn latched(&self) -> Option<Breach> {
        self.latched
    }

    /// Times the envelope has tripped.
    pub fn trips(&self) -> u64 {
        self.trips
    }

    /// The last command published: position, velocity, acceleration.
    pub fn last(&self) -> Option<&[[f64; N]; 3]> {
        self.last.as_ref()
    }

    /// Whether the last command published was at rest (no velocity, no acceleration).
    pub fn at_rest(&self) -> bool {
        self.last.as_ref().is_none_or(|[_, v, a]| v.iter().chain(a).all(|x| *x == 0.0))
    }

    /// Whether the brake has been tripped and has not yet brought the arm to rest.
    pub fn braking(&self) -> bool {
        self.brake.is_some_and(|(b, k)| (k as f64) * self.limits.dt < b.duration())
    }

    /// Checks `(p, v, a)` against the limits and against the last command published.
    pub fn check(&self, p: &[f64; N], v: &[f64; N], a: &[f64; N]) -> Result<(), Breach> {
        let l = &self.limits;
        for d in 0..N {
            if !(p[d].is_finite() && v[d].is_finite() && a[d].is_finite()) {
                return Err(Breach::NotFinite { joint: d });
            }
            if p[d] < l.lower[d] - 1e-9 || p[d] > l.upper[d] + 1e-9 {
                return Err(Breach::Position { joint: d, value: p[d] });
            }
            if !within(v[d], l.velocity[d]) {
                return Err(Breach::Velocity { joint: d, value: v[d] });
            }
            if !within(a[d], l.acceleration[d]) {
                return Err(Breach::Acceleration { joint: d, value: a[d] });
            }
        }
        let Some([p0, v0, a0]) = &self.last else { return Ok(()) };
        let dt = l.dt;
        for d in 0..N {
            // A motion whose jerk stays within J for one period moves each derivative at
            // most this far from its Taylor prediction.
            let j = l.jerk[d];
            let off = [
                (p[d] - (p0[d] + v0[d] * dt + a0[d] * dt * dt / 2.0), j * dt * dt * dt / 6.0),
                (v[d] - (v0[d] + a0[d] * dt), j * dt * dt / 2.0),
                (a[d] - a0[d], j * dt),
            ];
            for (order, (x, bound)) in off.into_iter().enumerate() {
                if !within(x, bound) {
                    return Err(Breach::Jump { joint: d, order: order as u8, excess: x.abs() - bound });
                }
            }
        }
        Ok(())
    }

    /// What to publish this period given the controller's candidate: the candidate if
    /// it passes, else (or once tripped) the brake's next sample, then rest. `None` when
    /// a fault is latched before anything was published: there is no state to brake
    /// from, so nothing is sent (the arm's driver holds).
    pub fn pass(&mut self, p: &[f64; N], v: &[f64; N], a: &[f64; N]) -> Option<[[f64; N]; 3]> {
        if self.latched.is_none()
            && let Err(b) = self.check(p, v, a)
        {
            self.trip(b);
        }
        let out = match &mut self.brake {
            Some((brake, k)) => {
                *k += 1;
                let (p, v, a) = brake.at(*k as f64 * self.limits.dt);
                [p, v, a]
            }
            None if self.latched.is_some() => return None,
            None => [*p, *v, *a],
        };
        self.last = Some(out);
        Some(out)
    }

    /// Latches `cause` and starts the brake from the last command published (the first
    /// trip's brake stands; later causes are counted, not restarted).
    pub fn trip(&mut self, cause: Breach) {
        self.trips += 1;
        if self.latched.is_some() {
            return;
        }
        self.latched = Some(cause);
        if let Some([p, v, a]) = &self.last {
            self.brake = Some((Brake::new(p, v, a, &self.limits.acceleration, &self.limits.jerk), 0));
        }
    }

    /// Checks the measured positions against the last command: a breach trips.
    pub fn follow(&mut self, measured: &[f64; N]) {
        let Some([p, _, _]) = &self.last else { return };
        let worst = (0..N).map(|d| (d, measured[d] - p[d])).max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()));
        if let Some((joint, error)) = worst
            && !within(error, self.limits.following)
        {
            self.trip(Breach::Following { joint, error });
        }
    }

    /// Clears the latch once the brake has ended; returns where the arm rests (the
    /// controller restarts from there). `None` while braking or when nothing is latched.
    pub fn clear(&mut self) -> Option<[f64; N]> {
        if self.latched.is_none() || self.braking() {
            return None;
        }
        self.latched = None;
        self.brake = None;
        self.last.map(|[p, _, _]| p)
    }

    /// Re-synchronises to a measured position at rest: the next command is checked
    /// against rest there. Refused (false) while the last command moves or a fault is
    /// latched: the set point may not jump under a moving arm.
    pub fn rebase(&mut self, p: &[f64; N]) -> bool {
        if !self.at_rest() || self.latched.is_some() {
            return false;
        }
        self.last = Some([*p, [0.0; N], [0.0; N]]);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: usize = 2;

    fn limits() -> EnvelopeLimits<N> {
        EnvelopeLimits {
            dt: 1e-3,
            lower: [-1.0, f64::NEG_INFINITY],
            upper: [1.0, f64::INFINITY],
            velocity: [2.0; N],
            acceleration: [4.0; N],
            jerk: [40.0; N],
            following: 0.1,
        }
    }

    /// Publishes a jerk-limited ramp up to speed and returns the envelope.
    fn moving() -> Envelope<N> {
        let mut e = Envelope::new(limits());
        let (mut p, mut v, mut a) = ([0.0; N], [0.0; N], [0.0; N]);
        for _ in 0..100 {
            let j = 40.0;
            let dt = 1e-3;
            for d in 0..N {
                p[d] += v[d] * dt + a[d] * dt * dt / 2.0 + j * dt * dt * dt / 6.0;
                v[d] += a[d] * dt + j * dt * dt / 2.0;
                a[d] += j * dt;
            }
            let out = e.pass(&p, &v, &a);
            assert_eq!(out, Some([p, v, a]), "a jerk-limited ramp passes unchanged");
        }
        assert!(e.latched().is_none());
        e
    }

    #[test]
    fn each_kind_of_bad_command_is_named() {
        let e = moving();
        let [p, v, a] = *e.last().unwrap();
        let mut q = p;
        q[0] = f64::NAN;
        assert_eq!(e.check(&q, &v, &a), Err(Breach::NotFinite { joint: 0 }));
        let mut fast = v;
        fast[1] = 3.0;
        assert_eq!(e.check(&p, &fast, &a), Err(Breach::Velocity { joint: 1, value: 3.0 }));
        // Holding the position still while moving: the position jumped back.
        assert!(matches!(e.check(&p, &v, &a), Err(Breach::Jump { order: 0, .. })));
        // Zeroing the acceleration in one period: a jerk of 4 / 1e-3.
        let next: [f64; N] = std::array::from_fn(|d| p[d] + v[d] * 1e-3 + a[d] * 5e-7);
        let vn: [f64; N] = std::array::from_fn(|d| v[d] + a[d] * 1e-3);
        assert!(matches!(e.check(&next, &vn, &[0.0; N]), Err(Breach::Jump { order: 2, .. })));
    }

    #[test]
    fn a_breach_latches_and_the_brake_brings_the_arm_to_rest_within_the_limits() {
        let mut e = moving();
        let [p, v, a] = *e.last().unwrap();
        let mut outs = vec![[p, v, a]];
        // The candidate repeats the last command (the old TrajectoryFailed behaviour).
        for _ in 0..2000 {
            outs.push(e.pass(&p, &v, &a).unwrap());
        }
        assert!(matches!(e.latched(), Some(Breach::Jump { order: 0, .. })));
        assert!(!e.braking());
        let [_, vr, ar] = outs.last().unwrap();
        assert_eq!((*vr, *ar), ([0.0; N], [0.0; N]));
        // Every brake sample is within reach of the one before, as a check would see it.
        let mut check = Envelope::new(limits());
        for o in &outs {
            check.check(&o[0], &o[1], &o[2]).unwrap();
            check.last = Some(*o);
        }
        // A further trip is counted but does not restart the brake.
        e.trip(Breach::Stop);
        assert_eq!(e.trips(), 2);
        assert!(matches!(e.latched(), Some(Breach::Jump { .. })));
        let rest = e.clear().unwrap();
        assert_eq!(rest, outs.last().unwrap()[0]);
        assert!(e.latched().is_none());
    }

    #[test]
    fn the_following_error_trips_and_a_moving_set_point_is_not_rebased() {
        let mut e = moving();
        let [p, _, _] = *e.last().unwrap();
        e.follow(&p);
        assert!(e.latched().is_none());
        assert!(!e.rebase(&[0.5, 0.5]), "moving: no re-sync");
        let mut far = p;
        far[1] += 0.2;
        e.follow(&far);
        assert!(matches!(e.latched(), Some(Breach::Following { joint: 1, .. })));
        assert!(e.braking());
        assert_eq!(e.clear(), None, "no clearing while braking");
    }

    #[test]
    fn at_rest_the_set_point_may_move_to_the_measured_arm() {
        let mut e = Envelope::new(limits());
        assert!(e.rebase(&[0.2, 0.3]));
        assert!(e.check(&[0.2, 0.3], &[0.0; N], &[0.0; N]).is_ok());
        assert!(e.check(&[0.0, 0.0], &[0.0; N], &[0.0; N]).is_err());
    }

    #[test]
    fn a_bad_first_command_sends_nothing() {
        let mut e = Envelope::new(limits());
        assert_eq!(e.pass(&[f64::NAN, 0.0], &[0.0; N], &[0.0; N]), None);
        assert_eq!(e.latched(), Some(Breach::NotFinite { joint: 0 }));
    }
}
