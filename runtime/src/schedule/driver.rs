//! The two schedules the runtime's halves run under, over iceoryx2. Each half has one
//! cycle ([`PerceptionHalf::process`], [`ControlHalf::process`]); a schedule only
//! decides when it runs and what `now` is.
//!
//! - Lockstep: one thread; each joint state the simulator publishes is one control
//!   cycle at the state's time stamp. Before the cycle, every frame and task request the
//!   simulator sent before that joint state is taken (they are already in the queues:
//!   iceoryx2 delivers in `send`), so the schedule is the simulator's and exactly
//!   repeatable.
//! - Real time: a control thread wakes at absolute deadlines of `rates.control_hz`
//!   ([`Ticker`]), a perception thread takes the newest frame as it arrives; each
//!   applies its real-time settings (SCHED_FIFO, affinity) and counts overruns.

use shared::messages::{JOINTS, JointState};
use std::sync::Barrier;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::arm::control::Controller;
pub use crate::arm::control_half::STEADY_AFTER;
use crate::arm::control_half::{ControlHalf, JointIntake};
use crate::bus::ipc::{self, ControlPorts, PerceptionPorts};
use crate::bus::link::{Arrival, ControlLink, INJECT_JOINT_PORT, INJECT_TRAJECTORY, IpcError, PerceptionLink};
use crate::config::{ClockMode, Config, ConfigError};
use crate::perception::perception_half::{FrameIntake, PerceptionHalf};
use crate::record::record_tap::RecordTap;
use crate::record::recorded::Recorded;
use crate::schedule::clock::monotonic_ns;
use crate::schedule::handoff::Handoff;
use crate::schedule::injection::FaultInjection;
use crate::schedule::realtime_setup;
use crate::schedule::ticker::Ticker;
use crate::schedule::timings::Timings;
use runtime_core::Model;

/// Why a run stopped short.
#[derive(Debug)]
pub enum RunError {
    /// The robot description or the camera in the configuration.
    Config(ConfigError),
    /// A thread of the real-time schedule could not be started.
    Spawn {
        /// Which thread.
        thread: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// A half's thread panicked (a bug; the run stops instead of going on without it).
    Panicked(&'static str),
    /// iceoryx2.
    Ipc(IpcError),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Config(e) => write!(f, "{e}"),
            RunError::Spawn { thread, source } => write!(f, "spawning the {thread} thread: {source}"),
            RunError::Panicked(thread) => write!(f, "the {thread} thread panicked"),
            RunError::Ipc(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunError::Config(e) => Some(e),
            RunError::Spawn { source, .. } => Some(source),
            RunError::Panicked(_) => None,
            RunError::Ipc(e) => Some(e),
        }
    }
}

impl From<IpcError> for RunError {
    fn from(e: IpcError) -> Self {
        RunError::Ipc(e)
    }
}

/// Waits for work without burning a core once the peer has gone quiet.
struct Backoff(u32);

impl Backoff {
    fn idle(&mut self) {
        self.0 += 1;
        if self.0 < 64 {
            std::hint::spin_loop();
        } else if self.0 < 4096 {
            std::thread::yield_now();
        } else {
            std::thread::sleep(std::time::Duration::from_micros(100));
        }
    }
}

/// How long (wall clock) a stopping runtime keeps cycling for its brake: the longest
/// brake the default limits allow is under a second; in lockstep the simulator must
/// also go on stepping, which it may not.
const STOP_GRACE_NS: u64 = 3_000_000_000;

/// A stop request (SIGINT, SIGTERM, a thread that ended) brakes the arm before the
/// loop ends: the loop goes on until the brake is over or the grace period has passed.
#[derive(Default)]
struct Stopping {
    since: Option<u64>,
}

impl Stopping {
    fn done(&mut self, stop: &AtomicBool, control: &mut ControlHalf) -> bool {
        if !stop.load(Ordering::Relaxed) {
            return false;
        }
        let now = monotonic_ns();
        let since = *self.since.get_or_insert_with(|| {
            control.request_stop();
            now
        });
        !control.braking() || now.saturating_sub(since) > STOP_GRACE_NS
    }
}

/// Start-up milestones a caller can act on.
pub struct Hooks<'a> {
    /// Every port is open and every buffer allocated (the robot process arms its
    /// allocator pool here).
    pub ready: &'a (dyn Fn() + Sync),
    /// [`STEADY_AFTER`] control cycles have run (the allocation count starts here).
    pub steady: &'a (dyn Fn() + Sync),
    /// The cycles have stopped; ports and buffers are not freed yet (what shutdown
    /// frees is not steady state).
    pub stopping: &'a (dyn Fn() + Sync),
    /// Faults to inject (the fault campaign); `None` on the robot.
    pub inject: Option<&'a FaultInjection>,
    /// Where the cycles record what they take in and send out (a recorder's tap);
    /// `None`: no recording.
    pub record: Option<&'a RecordTap>,
}

/// Hands a pending injected fault to the control half (the campaign's, or in a replay
/// the recording's, through the link).
fn injected<C: ControlLink>(hooks: &Hooks<'_>, control: &mut ControlHalf, link: &mut C, now_ns: u64) {
    let mut live = 0;
    if hooks.inject.is_some_and(FaultInjection::take_trajectory) {
        live |= INJECT_TRAJECTORY;
    }
    if hooks.inject.is_some_and(FaultInjection::take_joint_port) {
        live |= INJECT_JOINT_PORT;
    }
    let fault = link.injection(now_ns, live);
    if fault & INJECT_TRAJECTORY != 0 {
        control.controller_mut().inject_trajectory_fault();
    }
    if fault & INJECT_JOINT_PORT != 0 {
        control.port_lost(IpcError { what: "joint-state subscriber".into(), error: "injected fault".into() });
    }
}

/// Runs the runtime on `model` until `stop` is set; returns what it measured.
pub fn run<const SIDE: usize, const G: usize>(
    config: &Config,
    model: Model<SIDE, G>,
    stop: &AtomicBool,
    hooks: &Hooks<'_>,
) -> Result<Timings, RunError> {
    let halves = halves(config, model)?;
    let run = Run { config, stop, hooks };
    match config.clock {
        ClockMode::Lockstep => lockstep(&run, halves),
        ClockMode::RealTime => real_time(&run, halves),
    }
}

/// Both halves as `config` sets them up, on `model` (start-up: every buffer allocated).
pub(crate) fn halves<const SIDE: usize, const G: usize>(
    config: &Config,
    model: Model<SIDE, G>,
) -> Result<Halves<SIDE, G>, RunError> {
    let arm = config.arm().map_err(RunError::Config)?;
    let cc = config.control(&arm);
    let dt_ns = (1e9 / config.rates.control_hz).round() as u64;
    let frame_timeout_ns = config.timeouts.frame_ms * 1_000_000;
    let joint_timeout_ns = config.timeouts.joint_state_ms * 1_000_000;
    let camera = config.robot.camera().map_err(RunError::Config)?;
    let camera_period_ns = (1e9 / config.rates.perception_hz) as u64;
    let rules = config.explain.rules();
    let perception = PerceptionHalf::new(
        model,
        frame_timeout_ns,
        camera_period_ns,
        rules,
        config.perception.source(),
        config.repeat.budget(),
        camera,
    )
    .with_body(crate::perception::body_model::BodyModel::new(arm.clone()))
    .with_clear_view(config.repeat.clear_view_isometry());
    let status_every = ((config.rates.control_hz / config.rates.status_hz).round() as u64).max(1);
    let controller = Controller::new(arm, cc, [0.0; JOINTS]);
    let mut control = ControlHalf::new(controller, dt_ns, frame_timeout_ns, joint_timeout_ns, status_every);
    control.set_config_fingerprint(config.fingerprint());
    Ok(Halves { perception, control, handoff: Handoff::default() })
}

/// What a schedule runs under: the configuration, the stop flag and the caller's hooks.
pub(crate) struct Run<'a> {
    pub(crate) config: &'a Config,
    pub(crate) stop: &'a AtomicBool,
    pub(crate) hooks: &'a Hooks<'a>,
}

/// The two halves and what they hand each other.
pub(crate) struct Halves<const SIDE: usize, const G: usize> {
    pub(crate) perception: PerceptionHalf<SIDE, G>,
    pub(crate) control: ControlHalf,
    pub(crate) handoff: Handoff,
}

fn lockstep<const SIDE: usize, const G: usize>(run: &Run<'_>, mut h: Halves<SIDE, G>) -> Result<Timings, RunError> {
    let node = ipc::node("runtime", &run.config.services)?;
    let mut perception = PerceptionPorts::<SIDE>::open(&node, run.config)?;
    let mut control = ControlPorts::open(&node, run.config)?;
    match run.hooks.record {
        Some(rec) => {
            let mut p = Recorded::new(&mut perception, rec.frames_ring(), rec.order());
            let mut c = Recorded::new(&mut control, rec.cycles_ring(), rec.order());
            lockstep_over(run, &mut h, &mut p, &mut c)
        }
        None => lockstep_over(run, &mut h, &mut perception, &mut control),
    }
}

/// The lockstep schedule over any links: the bus's, the bus's recorded, or a replay's.
pub(crate) fn lockstep_over<const SIDE: usize, const G: usize, P: PerceptionLink<SIDE>, C: ControlLink>(
    run: &Run<'_>,
    h: &mut Halves<SIDE, G>,
    perception: &mut P,
    control: &mut C,
) -> Result<Timings, RunError> {
    let Run { stop, hooks, .. } = *run;
    let mut t = Timings::new();
    let mut wait = Backoff(0);
    let mut stopping = Stopping::default();
    let mut last_ns = 0;
    let mut dropped = 0;
    (hooks.ready)();
    while !stopping.done(stop, &mut h.control) && !control.ended() {
        injected(hooks, &mut h.control, control, last_ns);
        if h.control.port_error().is_some() {
            let r = brake_unpaced(&mut h.control, &h.handoff, control, last_ns, &mut t);
            // The error itself is the run's result: the caller reports it, once.
            h.handoff.events.log_all(&mut dropped);
            (hooks.stopping)();
            return Err(r.into());
        }
        let Some(pending) = next_joint_state(control, &mut h.control, &mut wait, last_ns) else {
            continue;
        };
        let now = pending.0.stamp.timestamp_ns;
        // What the simulator sent before this joint state is already queued.
        if let Err(e) = h.perception.process(&h.handoff, perception, FrameIntake::EveryFrame, now, &mut t) {
            h.control.port_lost(e);
            continue;
        }
        let t0 = monotonic_ns();
        let cycles = h.control.process(&h.handoff, control, Some(pending), now, JointIntake::Woken, &mut t)?;
        last_ns = now;
        if h.handoff.events.pending() {
            // Lockstep's thread is paced by the simulator, not a deadline: it may log.
            h.handoff.events.log_all(&mut dropped);
        }
        if cycles == STEADY_AFTER {
            (hooks.steady)();
        }
        t.control.push(monotonic_ns() - t0);
    }
    h.handoff.events.log_all(&mut dropped);
    (hooks.stopping)();
    Ok(t)
}

/// The joint state lockstep wakes on, copied out of shared memory before anything
/// reads it; `None` when none is queued (after a back-off) or the port failed (the
/// control half then brakes).
fn next_joint_state<C: ControlLink>(
    link: &mut C,
    control: &mut ControlHalf,
    wait: &mut Backoff,
    last_ns: u64,
) -> Option<(JointState, Arrival)> {
    match link.joint_state(last_ns) {
        Ok(Some(pending)) => {
            *wait = Backoff(0);
            Some(pending)
        }
        Ok(None) => {
            wait.idle();
            None
        }
        Err(e) => {
            control.port_lost(e);
            None
        }
    }
}

/// Lockstep with an inbound port lost: no joint state will pace the cycles any more,
/// so the brake goes out on the wall clock at the control period, stamped on from the
/// last cycle's `last_ns`, for whoever still listens (the arm, if only its joint-state
/// publisher failed). Returns the port's error once the brake is over or the grace
/// period has passed, or the command port's own error.
fn brake_unpaced<C: ControlLink>(
    control: &mut ControlHalf,
    handoff: &Handoff,
    ports: &mut C,
    last_ns: u64,
    t: &mut Timings,
) -> IpcError {
    let dt = control.dt_ns();
    let start = monotonic_ns();
    let mut ticker = Ticker::new(dt, start + dt);
    let mut now = last_ns;
    loop {
        ticker.wait();
        now = now.saturating_add(dt);
        let r = control.process(handoff, ports, None, now, JointIntake::Woken, t);
        // Paced at the control period: the arm is to execute the brake as stamped.
        ticker.end(monotonic_ns());
        match r {
            Err(e) => return e,
            Ok(_) if monotonic_ns().saturating_sub(start) > STOP_GRACE_NS => {
                return control.port_error().cloned().unwrap_or_else(|| IpcError {
                    what: "lockstep brake".into(),
                    error: "the brake outlasted the grace period".into(),
                });
            }
            Ok(_) => {}
        }
    }
}

/// The barriers every real-time cycle thread passes: `started` twice (the caller's
/// `ready` runs between), `ended` twice (the caller's `stopping` runs between, while
/// the threads still hold their ports).
struct Gates {
    started: Barrier,
    ended: Barrier,
}

impl Gates {
    /// The caller's side of the gates, on a thread that is not real-time: `ready`
    /// between the start gates, then what the control cycle reports is written until a
    /// thread ends or the stop is asked, then `stopping` between the end gates.
    fn supervise(&self, handoff: &Handoff, stop: &AtomicBool, hooks: &Hooks<'_>) {
        self.started.wait();
        (hooks.ready)();
        self.started.wait();
        let mut dropped = 0;
        while !stop.load(Ordering::Relaxed) {
            handoff.events.log_all(&mut dropped);
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        // Both threads have left their loops (and hold their ports) between the two waits.
        self.ended.wait();
        handoff.events.log_all(&mut dropped);
        (hooks.stopping)();
        self.ended.wait();
    }
}

/// What every real-time cycle thread shares.
struct Thread<'a> {
    run: &'a Run<'a>,
    gates: &'a Gates,
}

impl Thread<'_> {
    /// One real-time cycle thread: its real-time settings, its ports opened and timing
    /// rings allocated, the start gates, `body` (the loop), then `stop` set and the end
    /// gates. A failed start, an error or a panic in the loop still passes every gate,
    /// so no thread is left waiting; the ports are dropped only after the end gates, so
    /// shutdown's frees are not counted as steady state.
    fn run<P>(
        &self,
        name: &'static str,
        (priority, cpu): (i32, i32),
        open: impl FnOnce(&Config) -> Result<P, IpcError>,
        body: impl FnOnce(&mut P, &mut Timings) -> Result<(), RunError>,
    ) -> Result<Timings, RunError> {
        for a in [realtime_setup::set_fifo(name, priority), realtime_setup::pin(name, cpu)] {
            a.log(name);
        }
        let mut opened = open(self.run.config);
        let mut t = Timings::new();
        self.gates.started.wait();
        self.gates.started.wait();
        let r = match &mut opened {
            Ok(ports) => std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| body(ports, &mut t)))
                .unwrap_or(Err(RunError::Panicked(name))),
            Err(e) => Err(e.clone().into()),
        };
        self.run.stop.store(true, Ordering::Relaxed);
        self.gates.ended.wait();
        self.gates.ended.wait();
        drop(opened);
        r.map(|()| t)
    }
}

/// A half's node and ports, opened on its own thread.
fn open_half<P>(
    name: &'static str,
    config: &Config,
    open: impl FnOnce(&ipc::IpcNode) -> Result<P, IpcError>,
) -> Result<(ipc::IpcNode, P), IpcError> {
    let node = ipc::node(name, &config.services)?;
    let ports = open(&node)?;
    Ok((node, ports))
}

fn control_loop<C: ControlLink>(
    handoff: &Handoff,
    control: &mut ControlHalf,
    ports: &mut C,
    stop: &AtomicBool,
    hooks: &Hooks<'_>,
    t: &mut Timings,
) -> Result<(), RunError> {
    let mut ticker = Ticker::new(control.dt_ns(), monotonic_ns() + control.dt_ns());
    let mut stopping = Stopping::default();
    while !stopping.done(stop, control) {
        let tick = ticker.wait();
        t.control_jitter.push(tick.late_ns);
        injected(hooks, control, ports, tick.start_ns);
        let cycles = control.process(handoff, ports, None, tick.start_ns, JointIntake::Queued, t)?;
        if cycles == STEADY_AFTER {
            (hooks.steady)();
        }
        let end = monotonic_ns();
        t.control.push(end - tick.start_ns);
        if ticker.end(end) > 0 {
            control.note_overrun();
            t.control_overruns += 1;
        }
    }
    Ok(())
}

fn perception_loop<const SIDE: usize, const G: usize, P: PerceptionLink<SIDE>>(
    handoff: &Handoff,
    perception: &mut PerceptionHalf<SIDE, G>,
    ports: &mut P,
    stop: &AtomicBool,
    t: &mut Timings,
) -> Result<(), RunError> {
    while !stop.load(Ordering::Relaxed) {
        if !perception.process(handoff, ports, FrameIntake::Newest, monotonic_ns(), t)? {
            std::thread::sleep(std::time::Duration::from_micros(250));
        }
    }
    Ok(())
}

fn joined(r: std::thread::Result<Result<Timings, RunError>>, name: &'static str) -> Result<Timings, RunError> {
    r.map_err(|_| RunError::Panicked(name))?
}

fn real_time<const SIDE: usize, const G: usize>(run: &Run<'_>, h: Halves<SIDE, G>) -> Result<Timings, RunError> {
    let Run { config, stop, hooks, .. } = *run;
    let gates = Gates { started: Barrier::new(3), ended: Barrier::new(3) };
    let thread = Thread { run, gates: &gates };
    let rtc = &config.realtime;
    let Halves { mut perception, mut control, handoff } = h;
    let (handoff, thread) = (&handoff, &thread);
    std::thread::scope(|scope| {
        let spawn_error = |thread: &'static str, source: std::io::Error| RunError::Spawn { thread, source };
        let control_thread = std::thread::Builder::new()
            .name("control".into())
            .spawn_scoped(scope, move || {
                thread.run(
                    "control",
                    (rtc.control_priority, rtc.control_cpu),
                    |c| open_half("runtime-control", c, |n| ControlPorts::open(n, c)),
                    |(_node, ports), t| match hooks.record {
                        Some(rec) => {
                            let mut link = Recorded::new(ports, rec.cycles_ring(), rec.order());
                            control_loop(handoff, &mut control, &mut link, stop, hooks, t)
                        }
                        None => control_loop(handoff, &mut control, ports, stop, hooks, t),
                    },
                )
            })
            .map_err(|e| spawn_error("control", e))?;
        let perception_thread = std::thread::Builder::new()
            .name("perception".into())
            .spawn_scoped(scope, move || {
                thread.run(
                    "perception",
                    (rtc.perception_priority, rtc.perception_cpu),
                    |c| open_half("runtime-perception", c, |n| PerceptionPorts::<SIDE>::open(n, c)),
                    |(_node, ports), t| match hooks.record {
                        Some(rec) => {
                            let mut link = Recorded::new(ports, rec.frames_ring(), rec.order());
                            perception_loop(handoff, &mut perception, &mut link, stop, t)
                        }
                        None => perception_loop(handoff, &mut perception, ports, stop, t),
                    },
                )
            })
            .map_err(|e| spawn_error("perception", e))?;
        gates.supervise(handoff, stop, hooks);
        let c = joined(control_thread.join(), "control")?;
        let p = joined(perception_thread.join(), "perception")?;
        Ok(Timings {
            control: c.control,
            control_jitter: c.control_jitter,
            perception: p.perception,
            frame_to_command: c.frame_to_command,
            control_overruns: c.control_overruns,
            perception_overruns: p.perception_overruns,
        })
    })
}

#[cfg(test)]
mod tests {
    use shared::ROBOT_GROUPS;
    use shared::artifact::{Artifact, OwnedArtifact};
    use shared::messages::{CameraFrame, Intrinsics, Stamp};

    use super::*;
    use crate::config::PerceptionSource;
    use runtime_core::Isa;

    const S: usize = 32;

    /// Four blocks standing on a table, as a real camera sends them: colour and depth,
    /// no object table, no instance image.
    fn raw_frame() -> Box<CameraFrame<S, S>> {
        let mut f = Box::new(CameraFrame::<S, S>::zeroed());
        f.stamp = Stamp::new(1, 1_000_000);
        f.intrinsics = Intrinsics { fx: 40.0, fy: 40.0, cx: 16.0, cy: 16.0 };
        for row in f.depth.iter_mut() {
            row.fill(0.9);
        }
        for (x0, y0) in [(3, 3), (19, 3), (3, 19), (19, 19)] {
            for y in y0..y0 + 8 {
                for x in x0..x0 + 8 {
                    f.depth[y][x] = 0.86;
                    f.rgb[y][x] = [200, 40, 30];
                }
            }
        }
        f
    }

    #[test]
    fn the_configured_perception_source_is_the_one_the_half_runs() {
        let bytes = OwnedArtifact::random(S, &ROBOT_GROUPS, true, 5).view().encode_to_vec().unwrap();
        let pairs = |source| {
            let model = Model::<S, 3>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
            let mut config = Config::default();
            config.perception.source = source;
            let mut h = halves(&config, model).unwrap();
            h.perception.on_frame(&h.handoff, &raw_frame(), true, 1_000_000).unwrap().pair_count
        };
        assert_eq!(pairs(PerceptionSource::Segmenter), 12, "the segmenter finds the four blocks itself");
        assert_eq!(pairs(PerceptionSource::Given), 0, "given masks: a frame with no table has no objects");
    }
}
