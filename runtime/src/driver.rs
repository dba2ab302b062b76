//! The runtime's cycles over iceoryx2, under either clock.
//!
//! - Lockstep: one thread; each joint state the simulator publishes is one control
//!   cycle at the state's time stamp. Before the cycle, every frame and task request the
//!   simulator sent before that joint state is taken (they are already in the queues:
//!   iceoryx2 delivers in `send`), so the schedule is the simulator's and exactly
//!   repeatable.
//! - Real time: a control thread wakes at absolute deadlines of `rates.control_hz`
//!   (`clock_nanosleep`), a perception thread takes the newest frame as it arrives; each
//!   applies its real-time settings (SCHED_FIFO, affinity) and counts overruns.
//!
//! Timing series are fixed-size rings allocated at start-up, so recording allocates
//! nothing on the cycle.

use std::sync::Barrier;
use std::sync::atomic::{AtomicBool, Ordering};

use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, Message, RuntimeStatus, TaskRequest};

use crate::clock::{monotonic_ns, sleep_until};
use crate::config::{ClockMode, Config};
use crate::control::Controller;
use crate::ipc::{self, IpcError, RuntimePorts, send};
use crate::model::Model;
use crate::node::{ControlSide, Link, PerceptionSide};
use crate::rt;

/// The most recent `capacity` samples of a duration (ns), in a ring allocated once.
#[derive(Clone, Debug)]
pub struct Series {
    data: Box<[u64]>,
    len: usize,
    next: usize,
}

/// Order statistics of a series (ns).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Samples.
    pub count: usize,
    /// Median.
    pub median: u64,
    /// 99th percentile.
    pub p99: u64,
    /// 99.9th percentile.
    pub p999: u64,
    /// Largest.
    pub max: u64,
}

impl Series {
    /// A ring of `capacity` samples.
    pub fn new(capacity: usize) -> Series {
        Series { data: vec![0; capacity.max(1)].into_boxed_slice(), len: 0, next: 0 }
    }

    /// Records one sample (the oldest is overwritten once full).
    pub fn push(&mut self, ns: u64) {
        self.data[self.next] = ns;
        self.next = (self.next + 1) % self.data.len();
        self.len = (self.len + 1).min(self.data.len());
    }

    /// Samples recorded (at most the capacity).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The samples held, in ring order.
    pub fn values(&self) -> &[u64] {
        &self.data[..self.len]
    }

    /// Median, p99, p99.9 and max (allocates: call after the run).
    pub fn summary(&self) -> Summary {
        let mut v: Vec<u64> = self.data[..self.len].to_vec();
        if v.is_empty() {
            return Summary::default();
        }
        v.sort_unstable();
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Summary { count: v.len(), median: at(0.5), p99: at(0.99), p999: at(0.999), max: v[v.len() - 1] }
    }
}

/// What a run measured.
#[derive(Clone, Debug)]
pub struct Timings {
    /// Control cycle run time.
    pub control: Series,
    /// Control cycle start minus its deadline (real time only).
    pub control_jitter: Series,
    /// Perception cycle run time.
    pub perception: Series,
    /// Frame stamp to the first command published after the frame was explained
    /// (real time only: the stamps and the runtime share `CLOCK_MONOTONIC`).
    pub frame_to_command: Series,
    /// Control cycles that ran past their period (or whose deadline had passed).
    pub control_overruns: u64,
    /// Perception cycles that ran past the camera period.
    pub perception_overruns: u64,
}

impl Timings {
    /// Rings of `capacity` samples each.
    pub fn new(capacity: usize) -> Timings {
        Timings {
            control: Series::new(capacity),
            control_jitter: Series::new(capacity),
            perception: Series::new(capacity),
            frame_to_command: Series::new(capacity),
            control_overruns: 0,
            perception_overruns: 0,
        }
    }
}

/// Why a run stopped short.
#[derive(Debug)]
pub enum RunError {
    /// The robot description or configuration.
    Setup(String),
    /// iceoryx2.
    Ipc(IpcError),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Setup(s) => write!(f, "{s}"),
            RunError::Ipc(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {}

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

/// Control cycles after which the run is in steady state (connections made, warm-up
/// allocations freed).
pub const STEADY_AFTER: u64 = 1000;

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
}

/// Runs the runtime on `model` until `stop` is set; `record` is the capacity of each
/// timing ring.
pub fn run<const SIDE: usize, const G: usize>(
    config: &Config,
    model: Model<SIDE, G>,
    stop: &AtomicBool,
    hooks: &Hooks<'_>,
    record: usize,
) -> Result<Timings, RunError> {
    let arm = config.arm().map_err(RunError::Setup)?;
    let cc = config.control(&arm);
    let dt_ns = (1e9 / config.rates.control_hz).round() as u64;
    let frame_timeout_ns = config.timeouts.frame_ms * 1_000_000;
    let joint_timeout_ns = config.timeouts.joint_state_ms * 1_000_000;
    let camera = config.robot.camera().map_err(RunError::Setup)?;
    let mut perception =
        PerceptionSide::new(model, frame_timeout_ns, config.explain.rules(), config.repeat.budget(), camera);
    let mut control = ControlSide::new(Controller::new(arm, cc, [0.0; 7]), dt_ns, frame_timeout_ns, joint_timeout_ns);
    let link = Link::default();
    let status_every = ((config.rates.control_hz / config.rates.status_hz).round() as u64).max(1);
    let run = Run {
        config,
        perception: &mut perception,
        control: &mut control,
        link: &link,
        stop,
        hooks,
        record,
        status_every,
    };
    match config.clock {
        ClockMode::Lockstep => lockstep(run),
        ClockMode::RealTime => real_time(run),
    }
}

/// What either driver runs on.
struct Run<'a, const SIDE: usize, const G: usize> {
    config: &'a Config,
    perception: &'a mut PerceptionSide<SIDE, G>,
    control: &'a mut ControlSide,
    link: &'a Link,
    stop: &'a AtomicBool,
    hooks: &'a Hooks<'a>,
    record: usize,
    status_every: u64,
}

fn lockstep<const SIDE: usize, const G: usize>(run: Run<'_, SIDE, G>) -> Result<Timings, RunError> {
    let Run { config, perception, control, link, stop, hooks, record, status_every } = run;
    let node = ipc::node("runtime")?;
    let mut ports = RuntimePorts::<SIDE>::open(&node, config)?;
    let mut t = Timings::new(record);
    let mut cycles = 0u64;
    let mut wait = Backoff(0);
    (hooks.ready)();
    while !stop.load(Ordering::Relaxed) {
        let Some((state, new_stream)) = ports.joints.receive()? else {
            wait.idle();
            continue;
        };
        wait = Backoff(0);
        let now = state.stamp().timestamp_ns;
        // What the simulator sent before this joint state is already queued.
        while let Some((frame, new)) = ports.frames.receive()? {
            let t0 = monotonic_ns();
            let r = perception.on_frame(link, &frame, new, frame.stamp.timestamp_ns);
            if let Ok(e) = r {
                send(&ports.explanations, e)?;
            }
            t.perception.push(monotonic_ns() - t0);
        }
        while let Some((task, _)) = ports.tasks.receive()? {
            let _ = perception.on_task(link, &task);
        }
        let t0 = monotonic_ns();
        // A rejected state is counted; the cycle still answers (holding, if stale).
        let _ = control.on_joint_state(link, &state, new_stream, now);
        drop(state);
        let cmd = control.cycle(link, now);
        cycles += 1;
        if cycles == STEADY_AFTER {
            (hooks.steady)();
        }
        // Status before the command: when the simulator has the command, it has the
        // status of the same cycle too.
        if cycles.is_multiple_of(status_every) {
            send(&ports.status, &control.status(link, now))?;
        }
        if let Some(cmd) = cmd {
            send(&ports.commands, &cmd)?;
        }
        t.control.push(monotonic_ns() - t0);
    }
    (hooks.stopping)();
    Ok(t)
}

/// The barriers every real-time cycle thread passes: `started` twice (the caller's
/// `ready` runs between), `ended` twice (the caller's `stopping` runs between, while
/// the threads still hold their ports).
struct Gates {
    started: Barrier,
    ended: Barrier,
}

/// One real-time cycle thread: its real-time settings, its ports opened and timing
/// rings allocated, the start gates, `body` (the loop), then `stop` set and the end
/// gates. A failed start, an error or a panic in the loop still passes every gate, so
/// no thread is left waiting; the ports are dropped only after the end gates, so
/// shutdown's frees are not counted as steady state.
#[allow(clippy::too_many_arguments)]
fn cycle_thread<P>(
    name: &str,
    priority: i32,
    cpu: i32,
    gates: &Gates,
    stop: &AtomicBool,
    record: usize,
    open: impl FnOnce() -> Result<P, IpcError>,
    body: impl FnOnce(&mut P, &mut Timings) -> Result<(), RunError>,
) -> Result<Timings, RunError> {
    for a in [rt::set_fifo(name, priority), rt::pin(name, cpu)] {
        if let Some(l) = a.line() {
            eprintln!("{l}");
        }
    }
    let mut opened = open();
    let mut t = Timings::new(record);
    gates.started.wait();
    gates.started.wait();
    let r = match &mut opened {
        Ok(ports) => std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| body(ports, &mut t)))
            .unwrap_or_else(|_| Err(RunError::Setup(format!("the {name} thread panicked")))),
        Err(e) => Err(e.clone().into()),
    };
    stop.store(true, Ordering::Relaxed);
    gates.ended.wait();
    gates.ended.wait();
    drop(opened);
    r.map(|()| t)
}

fn real_time<const SIDE: usize, const G: usize>(run: Run<'_, SIDE, G>) -> Result<Timings, RunError> {
    let Run { config, perception, control, link, stop, hooks, record, status_every } = run;
    let gates = Gates { started: Barrier::new(3), ended: Barrier::new(3) };
    let (rtc, s) = (&config.realtime, &config.services);
    let camera_period_ns = (1e9 / config.rates.perception_hz) as u64;
    std::thread::scope(|scope| {
        let control_thread = std::thread::Builder::new()
            .name("control".into())
            .spawn_scoped(scope, || {
                let open = || {
                    let node = ipc::node("runtime-control")?;
                    let joints =
                        ipc::Inbox::new(ipc::subscriber::<JointState>(&node, &config.service_name(&s.joint_state))?);
                    let commands = ipc::publisher::<JointCommand>(&node, &config.service_name(&s.command))?;
                    let status = ipc::publisher::<RuntimeStatus>(&node, &config.service_name(&s.status))?;
                    Ok((node, joints, commands, status))
                };
                let (priority, cpu) = (rtc.control_priority, rtc.control_cpu);
                cycle_thread(
                    "control",
                    priority,
                    cpu,
                    &gates,
                    stop,
                    record,
                    open,
                    |(_node, joints, commands, status), t| {
                        let period = control.dt_ns();
                        let mut next = monotonic_ns() + period;
                        let mut cycles = 0u64;
                        while !stop.load(Ordering::Relaxed) {
                            sleep_until(next);
                            let start = monotonic_ns();
                            t.control_jitter.push(start.saturating_sub(next));
                            while let Some((state, new)) = joints.receive()? {
                                let _ = control.on_joint_state(link, &state, new, start);
                            }
                            if let Some(cmd) = control.cycle(link, start) {
                                send(commands, &cmd)?;
                                if let Some(stamp) = control.new_frame(link) {
                                    t.frame_to_command.push(monotonic_ns().saturating_sub(stamp));
                                }
                            }
                            cycles += 1;
                            if cycles == STEADY_AFTER {
                                (hooks.steady)();
                            }
                            if cycles.is_multiple_of(status_every) {
                                send(status, &control.status(link, start))?;
                            }
                            let end = monotonic_ns();
                            t.control.push(end - start);
                            next += period;
                            if end > next {
                                // Overran: count it and skip the deadlines already missed
                                // rather than running them back to back.
                                control.note_overrun();
                                t.control_overruns += 1;
                                next = end + period - (end - next) % period;
                            }
                        }
                        Ok(())
                    },
                )
            })
            .map_err(|e| RunError::Setup(format!("spawning the control thread: {e}")))?;
        let perception_thread = std::thread::Builder::new()
            .name("perception".into())
            .spawn_scoped(scope, || {
                let open = || {
                    let node = ipc::node("runtime-perception")?;
                    let frames = ipc::Inbox::new(ipc::subscriber::<CameraFrame<SIDE, SIDE>>(
                        &node,
                        &config.service_name(&s.camera),
                    )?);
                    let tasks = ipc::Inbox::new(ipc::subscriber::<TaskRequest>(&node, &config.service_name(&s.task))?);
                    let explanations = ipc::publisher::<Explanation>(&node, &config.service_name(&s.explanation))?;
                    Ok((node, frames, tasks, explanations))
                };
                let (priority, cpu) = (rtc.perception_priority, rtc.perception_cpu);
                cycle_thread(
                    "perception",
                    priority,
                    cpu,
                    &gates,
                    stop,
                    record,
                    open,
                    |(_node, frames, tasks, explanations), t| {
                        while !stop.load(Ordering::Relaxed) {
                            // The newest frame only; a new publisher anywhere in the backlog
                            // still restarts the stream.
                            let mut newest = None;
                            let mut restarted = false;
                            while let Some((f, new)) = frames.receive()? {
                                restarted |= new;
                                newest = Some(f);
                            }
                            let mut worked = false;
                            if let Some(f) = newest {
                                let t0 = monotonic_ns();
                                if let Ok(e) = perception.on_frame(link, &f, restarted, t0) {
                                    send(explanations, e)?;
                                }
                                let d = monotonic_ns() - t0;
                                t.perception.push(d);
                                if d > camera_period_ns {
                                    link.note_perception_overrun();
                                    t.perception_overruns += 1;
                                }
                                worked = true;
                            }
                            while let Some((task, _)) = tasks.receive()? {
                                let _ = perception.on_task(link, &task);
                                worked = true;
                            }
                            if !worked {
                                std::thread::sleep(std::time::Duration::from_micros(250));
                            }
                        }
                        Ok(())
                    },
                )
            })
            .map_err(|e| RunError::Setup(format!("spawning the perception thread: {e}")))?;
        gates.started.wait();
        (hooks.ready)();
        gates.started.wait();
        // Both threads have left their loops (and hold their ports) between the two waits.
        gates.ended.wait();
        (hooks.stopping)();
        gates.ended.wait();
        let c = control_thread.join().map_err(|_| RunError::Setup("the control thread panicked".into()))??;
        let p = perception_thread.join().map_err(|_| RunError::Setup("the perception thread panicked".into()))??;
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
