//! The control half under the command envelope, without IPC: a Ruckig failure, a stop
//! request, a following error, a second joint-state publisher, a takeover and an
//! out-of-range joint state. Every command the half publishes is checked by a second
//! envelope used as an oracle (finite, in range, within the limits, reachable from the
//! one before by a jerk-limited motion).

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use runtime::Origin;
use runtime::{Breach, ControlConfig, ControlHalf, Controller, Envelope, Handoff, JointUse, worst_stop_time};
use shared::messages::{FaultCode, JOINTS, JointCommand, JointState, Stamp};

const Q0: [f64; JOINTS] = [-0.3, 0.2, -0.5, -1.2, 0.3, -0.8, 0.1];
const DT_NS: u64 = 1_000_000;

struct Rig {
    half: ControlHalf,
    handoff: Handoff,
    oracle: Envelope<JOINTS>,
    config: ControlConfig,
    now: u64,
    seq: u64,
    /// The simulated arm: exactly where it was last commanded.
    q: [f64; JOINTS],
    v: [f64; JOINTS],
}

impl Rig {
    fn new() -> Rig {
        let arm = kinematics::pr2::right_arm(0.1).unwrap();
        let config = ControlConfig::for_arm(&arm);
        let oracle = Envelope::new(config.envelope(&arm));
        let half = ControlHalf::new(Controller::new(arm, config, Q0), DT_NS, 100_000_000, 20_000_000, 10);
        let mut r = Rig { half, handoff: Handoff::default(), oracle, config, now: 0, seq: 0, q: Q0, v: [0.0; JOINTS] };
        assert_eq!(r.state(Origin::New), Ok(JointUse::Accepted));
        r
    }

    fn state(&mut self, origin: Origin) -> Result<JointUse, shared::messages::MessageError> {
        self.seq += 1;
        let s = JointState {
            stamp: Stamp::new(self.seq, self.now.max(1)),
            position: self.q,
            velocity: self.v,
            effort: [0.0; JOINTS],
        };
        self.half.on_joint_state(&self.handoff, &s, origin, self.now.max(1), true)
    }

    /// One period: a frame (fresh), the owner's joint state, one command, checked.
    fn step(&mut self) -> JointCommand {
        self.now += DT_NS;
        self.handoff.accept_frame(self.now);
        self.state(Origin::Owner).unwrap();
        let c = self.half.step(&self.handoff, self.now).expect("a synced half commands");
        if self.oracle.latched().is_none() {
            self.oracle.pass(&c.position, &c.velocity, &c.acceleration);
        }
        assert!(self.oracle.latched().is_none(), "command {:?} broke {:?}", c.stamp, self.oracle.latched());
        self.v = c.velocity;
        self.q = c.position;
        c
    }

    fn moving_fast(&mut self) {
        // A goal 30 cm away: the arm is well under way after 0.3 s.
        let goal = Isometry3::from_parts(Translation3::new(0.55, -0.45, 0.75), UnitQuaternion::identity());
        self.handoff.set_goal(goal);
        for _ in 0..300 {
            self.step();
        }
        assert!(self.speed() > 0.05, "the arm moves ({} rad/s)", self.speed());
    }

    fn speed(&self) -> f64 {
        self.v.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// Periods until the commanded arm is at rest, at most `limit_s`.
    fn periods_to_rest(&mut self, limit_s: f64) -> u64 {
        let mut n = 0;
        while self.speed() > 0.0 || n == 0 {
            self.step();
            n += 1;
            assert!((n as f64) * 1e-3 <= limit_s, "not at rest within {limit_s} s");
        }
        n
    }

    fn worst_brake(&self) -> f64 {
        (0..JOINTS)
            .map(|d| {
                worst_stop_time(self.config.max_velocity[d], self.config.max_acceleration[d], self.config.max_jerk[d])
            })
            .fold(0.0, f64::max)
    }
}

#[test]
fn a_ruckig_failure_brakes_to_rest_within_the_limits_and_latches_until_a_new_goal() {
    let mut r = Rig::new();
    r.moving_fast();
    r.half.controller_mut().inject_trajectory_fault();
    let worst = r.worst_brake();
    r.periods_to_rest(worst + 0.01);
    let st = r.half.status(&r.handoff, r.now);
    assert_eq!(st.latched(), Some(FaultCode::Trajectory));
    assert_eq!((st.faults.trajectory_errors, st.faults.brakes), (1, 1));
    assert_eq!(r.half.envelope().latched(), Some(Breach::Trajectory));
    // It holds: the same set point, at rest, bit for bit.
    let held = r.step();
    assert_eq!(r.step().position, held.position);
    // A new goal once at rest clears the latch and the arm moves again.
    r.moving_fast();
    assert_eq!(r.half.status(&r.handoff, r.now).latched(), Some(FaultCode::None));
    let events: Vec<_> = std::iter::from_fn(|| r.handoff.events.pop()).collect();
    assert!(
        matches!(
            events[..],
            [runtime::RtEvent::Latched { cause: FaultCode::Trajectory, at_ns: a, moving: true }, runtime::RtEvent::Cleared { at_ns: b }] if a < b
        ),
        "{events:?}"
    );
}

#[test]
fn a_stop_request_while_moving_brakes_to_rest() {
    let mut r = Rig::new();
    r.moving_fast();
    r.half.request_stop();
    assert!(r.half.braking());
    r.periods_to_rest(r.worst_brake() + 0.01);
    assert!(!r.half.braking());
    assert_eq!(r.half.status(&r.handoff, r.now).latched(), Some(FaultCode::Stop));
}

#[test]
fn a_lost_inbound_port_brakes_to_rest_and_keeps_its_error() {
    let mut r = Rig::new();
    r.moving_fast();
    let lost = runtime::IpcError { what: "joint-state subscriber".into(), error: "gone".into() };
    r.half.port_lost(lost.clone());
    assert!(r.half.braking());
    r.periods_to_rest(r.worst_brake() + 0.01);
    assert!(!r.half.braking());
    assert_eq!(r.half.status(&r.handoff, r.now).latched(), Some(FaultCode::PortLost));
    assert_eq!(r.half.port_error(), Some(&lost));
    // The log heard of it once, through the allocation-free event ring.
    let events: Vec<_> = std::iter::from_fn(|| r.handoff.events.pop()).collect();
    assert!(
        matches!(events[..], [runtime::RtEvent::Latched { cause: FaultCode::PortLost, moving: true, .. }]),
        "{events:?}"
    );
    // A second failure does not replace the first.
    r.half.port_lost(runtime::IpcError { what: "camera".into(), error: "later".into() });
    assert_eq!(r.half.port_error(), Some(&lost));
    assert_eq!(r.half.status(&r.handoff, r.now).faults.brakes, 1);
}

#[test]
fn an_arm_that_does_not_follow_trips_the_following_error() {
    let mut r = Rig::new();
    r.moving_fast();
    // The arm is stuck 0.3 rad behind on joint 0 (a collision): the next state trips.
    r.q[0] -= 0.3;
    r.step();
    assert!(matches!(r.half.envelope().latched(), Some(Breach::Following { joint: 0, .. })));
    assert_eq!(r.handoff_fault(), FaultCode::FollowingError);
}

impl Rig {
    fn handoff_fault(&mut self) -> FaultCode {
        self.half.status(&self.handoff, self.now).last_fault().unwrap()
    }
}

#[test]
fn a_second_publisher_is_ignored_and_counted_and_takes_over_only_at_rest() {
    let mut r = Rig::new();
    r.moving_fast();
    let before = r.half.envelope().last().copied();
    // A stray publisher at another posture while the owner is live: ignored.
    let keep = r.q;
    r.q = Q0;
    assert_eq!(r.state(Origin::Stranger), Ok(JointUse::Ignored));
    r.q = keep;
    assert_eq!(r.half.envelope().last().copied(), before, "nothing re-synchronised");
    assert_eq!(r.half.status(&r.handoff, r.now).faults.ignored_samples, 1);
    // The owner leaves while the arm moves: no takeover (the set point would jump).
    r.seq += 1;
    let s = JointState { stamp: Stamp::new(r.seq, r.now), position: r.q, velocity: r.v, effort: [0.0; JOINTS] };
    // (its states still pace the cycles, so the brake can run without the owner)
    assert_eq!(r.half.on_joint_state(&r.handoff, &s, Origin::Stranger, r.now, false), Ok(JointUse::Paced));
    // Once the arm is at rest, the stranger of a departed owner takes over, with no jump.
    r.half.request_stop();
    r.periods_to_rest(r.worst_brake() + 0.01);
    r.seq += 1;
    let s = JointState { stamp: Stamp::new(1, r.now), position: r.q, velocity: [0.0; JOINTS], effort: [0.0; JOINTS] };
    assert_eq!(r.half.on_joint_state(&r.handoff, &s, Origin::Stranger, r.now, false), Ok(JointUse::TakenOver));
    let c = r.step();
    assert_eq!(c.position, r.q);
}

#[test]
fn a_joint_state_outside_the_urdf_range_is_refused() {
    let mut r = Rig::new();
    r.step();
    let held = r.half.envelope().last().copied();
    r.q[3] = 1.0; // the elbow's range ends at 0
    assert!(r.state(Origin::Owner).is_err());
    assert_eq!(r.half.envelope().last().copied(), held);
    assert_eq!(r.half.status(&r.handoff, r.now).faults.bad_joint_states, 1);
}

/// Stamps near `u64::MAX` used to overflow (a panic in debug) where the command's stamp
/// and the status' are made; they saturate.
#[test]
fn stamps_near_the_end_of_time_do_not_overflow() {
    let mut r = Rig::new();
    r.now = u64::MAX - 10;
    r.seq = u64::MAX - 10;
    let s = JointState { stamp: Stamp::new(r.seq, r.now), position: r.q, velocity: r.v, effort: [0.0; JOINTS] };
    let _ = r.half.on_joint_state(&r.handoff, &s, Origin::Owner, r.now, true);
    let c = r.half.cycle(&r.handoff, r.now).unwrap();
    assert_eq!(c.stamp.timestamp_ns, u64::MAX);
    let st = r.half.status(&r.handoff, u64::MAX);
    assert_eq!(st.stamp.timestamp_ns, u64::MAX);
    let again = r.half.status(&r.handoff, u64::MAX);
    assert_eq!(again.stamp.timestamp_ns, u64::MAX);
}
