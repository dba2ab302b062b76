//! The iceoryx2 services both processes open, with one set of settings (a peer that
//! asked for other settings could not open them): in, camera frames, joint state and
//! task requests; out, joint commands, explanations and status. [`PerceptionPorts`] and
//! [`ControlPorts`] are the runtime's two halves' ends, [`SimPorts`] the simulator's (or the
//! robot driver's) end.
//!
//! Reconnection is iceoryx2's: a subscriber connects to every publisher of its service,
//! also one that appears later (a restarted peer); a peer that died is cleaned up when
//! a node is next created (`cleanup_dead_nodes_on_creation`). What the runtime adds is
//! noticing that a sample comes from a new publisher ([`Inbox`]), so the stream's
//! sequence numbers may start afresh.

use std::fmt::Debug;

use iceoryx2::identifiers::UniquePublisherId;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, RuntimeStatus, TaskRequest};

use crate::bus::link::{Arrival, ControlLink, IpcError, Origin, PerceptionLink};
use crate::config::{Config, Services};

/// Samples a subscriber queues per publisher (the oldest is dropped beyond this).
pub const BUFFER: usize = 8;
/// Publishers a service admits (a restarted peer's new publisher beside a stale one).
pub const MAX_PUBLISHERS: usize = 4;
/// Subscribers a service admits (runtime, simulator, monitors).
pub const MAX_SUBSCRIBERS: usize = 8;

fn err(what: impl Into<String>) -> impl FnOnce(&dyn Debug) -> IpcError {
    let what = what.into();
    move |e| IpcError { what, error: format!("{e:?}") }
}

/// The node type both sides use (inter-process, one thread per port).
pub type IpcNode = Node<ipc::Service>;
/// A publisher of `T`.
pub type Pub<T> = Publisher<ipc::Service, T, ()>;
/// A subscriber of `T`.
pub type Sub<T> = Subscriber<ipc::Service, T, ()>;

/// The most detailed level at which the process's `tracing` filter lets iceoryx2's
/// events through (their target is its tracing logger's module).
fn iceoryx2_level() -> LogLevel {
    use tracing::Level;
    const TARGET: &str = "iceoryx2_bb_loggers::tracing";
    if tracing::enabled!(target: TARGET, Level::TRACE) {
        LogLevel::Trace
    } else if tracing::enabled!(target: TARGET, Level::DEBUG) {
        LogLevel::Debug
    } else if tracing::enabled!(target: TARGET, Level::INFO) {
        LogLevel::Info
    } else if tracing::enabled!(target: TARGET, Level::WARN) {
        LogLevel::Warn
    } else {
        LogLevel::Error
    }
}

/// A node named `name` in the iceoryx2 domain and root folder of `services`; Ctrl-C is
/// left to the caller (the cycles poll a stop flag).
pub fn node(name: &str, services: &Services) -> Result<IpcNode, IpcError> {
    // iceoryx2 logs through `tracing`, after its own level gate: open the gate as far
    // as the process's filter lets its events through (`RUST_LOG=iceoryx2=debug`; the
    // default is errors only, as iceoryx2 warns on every start that no config file
    // exists, and its defaults are ours). IOX2_LOG_LEVEL still overrides.
    set_log_level_from_env_or(iceoryx2_level());
    let n: NodeName = name.try_into().map_err(|e| err(format!("node name {name:?}"))(&e))?;
    let mut config = iceoryx2::config::Config::default();
    config.global.prefix =
        FileName::new(services.domain.as_bytes()).map_err(|e| err(format!("domain {:?}", services.domain))(&e))?;
    if !services.root.is_empty() {
        let root = if services.root.ends_with('/') { services.root.clone() } else { format!("{}/", services.root) };
        let path = Path::new(root.as_bytes()).map_err(|e| err(format!("root {root:?}"))(&e))?;
        config.global.set_root_path(&path);
    }
    NodeBuilder::new()
        .name(&n)
        .config(&config)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| err(format!("node {name}"))(&e))
}

fn service<T: Debug + ZeroCopySend + 'static>(
    node: &IpcNode,
    name: &str,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>, IpcError> {
    let sn: ServiceName = name.try_into().map_err(|e| err(format!("service name {name:?}"))(&e))?;
    node.service_builder(&sn)
        .publish_subscribe::<T>()
        .max_publishers(MAX_PUBLISHERS)
        .max_subscribers(MAX_SUBSCRIBERS)
        .subscriber_max_buffer_size(BUFFER)
        .history_size(0)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| err(format!("service {name}"))(&e))
}

/// A publisher on the service `name`.
pub fn publisher<T: Debug + ZeroCopySend + 'static>(node: &IpcNode, name: &str) -> Result<Pub<T>, IpcError> {
    service::<T>(node, name)?.publisher_builder().create().map_err(|e| err(format!("publisher on {name}"))(&e))
}

/// A subscriber on the service `name`.
pub fn subscriber<T: Debug + ZeroCopySend + 'static>(node: &IpcNode, name: &str) -> Result<Sub<T>, IpcError> {
    service::<T>(node, name)?
        .subscriber_builder()
        .buffer_size(BUFFER)
        .create()
        .map_err(|e| err(format!("subscriber on {name}"))(&e))
}

/// Sends `value`, copied once, straight into a loaned shared-memory sample (no copy on
/// the stack: a 128 x 128 frame is 128 KiB).
pub fn send<T: Debug + ZeroCopySend + Copy + 'static>(p: &Pub<T>, value: &T) -> Result<(), IpcError> {
    let mut sample = p.loan_uninit().map_err(|e| err("loan")(&e))?;
    // SAFETY: the sample's payload is a properly aligned, writable `MaybeUninit<T>` that
    // does not overlap `value`; `T: Copy` so a bitwise copy is a valid value.
    let sample = unsafe {
        std::ptr::copy_nonoverlapping(value as *const T, sample.payload_mut().as_mut_ptr(), 1);
        sample.assume_init()
    };
    sample.send().map_err(|e| err("send")(&e))?;
    Ok(())
}

/// Sends a camera frame (not `Copy`: too large to copy by accident), copied once into
/// a loaned sample.
pub fn send_frame<const W: usize, const H: usize>(
    p: &Pub<CameraFrame<W, H>>,
    frame: &CameraFrame<W, H>,
) -> Result<(), IpcError> {
    let mut sample = p.loan_uninit().map_err(|e| err("loan")(&e))?;
    // SAFETY: the payload is an aligned, writable `MaybeUninit<CameraFrame>` that does
    // not overlap `frame`; a frame is plain data (integers, floats and arrays of them,
    // no pointers, no `Drop`), so its bitwise copy is a valid frame.
    let sample = unsafe {
        std::ptr::copy_nonoverlapping(frame as *const CameraFrame<W, H>, sample.payload_mut().as_mut_ptr(), 1);
        sample.assume_init()
    };
    sample.send().map_err(|e| err("send")(&e))?;
    Ok(())
}

/// A received sample (the payload stays in shared memory until it is dropped).
pub type Received<T> = Sample<ipc::Service, T, ()>;

/// A subscriber that knows which publisher its samples come from: either the last
/// one heard ([`Inbox::receive`], for streams where a new publisher is a new stream)
/// or one owner ([`Inbox::receive_owned`], for inputs a stray publisher must not
/// steer).
pub struct Inbox<T: Debug + ZeroCopySend + 'static> {
    sub: Sub<T>,
    service: Option<Factory<T>>,
    origin: Option<UniquePublisherId>,
    stranger: Option<UniquePublisherId>,
}

type Factory<T> = iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>;

impl<T: Debug + ZeroCopySend + 'static> Inbox<T> {
    /// Wraps a subscriber.
    pub fn new(sub: Sub<T>) -> Inbox<T> {
        Inbox { sub, service: None, origin: None, stranger: None }
    }

    /// A subscriber on the service `name` that can tell whether its owner still has a
    /// publisher there.
    pub fn owned(node: &IpcNode, name: &str) -> Result<Inbox<T>, IpcError> {
        let service = service::<T>(node, name)?;
        let sub = service
            .subscriber_builder()
            .buffer_size(BUFFER)
            .create()
            .map_err(|e| err(format!("subscriber on {name}"))(&e))?;
        Ok(Inbox { sub, service: Some(service), origin: None, stranger: None })
    }

    /// The next sample, and whether its publisher differs from the previous sample's.
    pub fn receive(&mut self) -> Result<Option<(Received<T>, bool)>, IpcError> {
        match self.sub.receive().map_err(|e| err("receive")(&e))? {
            None => Ok(None),
            Some(s) => {
                let origin = s.origin();
                let new = self.origin != Some(origin);
                self.origin = Some(origin);
                Ok(Some((s, new)))
            }
        }
    }

    /// The next sample and where it came from; the first publisher heard becomes the
    /// owner, and only [`Inbox::take_over`] changes it.
    pub fn receive_owned(&mut self) -> Result<Option<(Received<T>, Origin)>, IpcError> {
        match self.sub.receive().map_err(|e| err("receive")(&e))? {
            None => Ok(None),
            Some(s) => {
                let origin = s.origin();
                let o = match self.origin {
                    None => {
                        self.origin = Some(origin);
                        Origin::New
                    }
                    Some(owner) if owner == origin => Origin::Owner,
                    Some(_) => {
                        self.stranger = Some(origin);
                        Origin::Stranger
                    }
                };
                Ok(Some((s, o)))
            }
        }
    }

    /// Makes the publisher of the last stranger's sample the owner.
    pub fn take_over(&mut self) {
        if let Some(s) = self.stranger.take() {
            self.origin = Some(s);
        }
    }

    /// Whether the owner still has a publisher on the service (true when unknown: an
    /// inbox made by [`Inbox::new`], or no owner yet).
    pub fn owner_present(&self) -> bool {
        let (Some(service), Some(owner)) = (&self.service, self.origin) else { return true };
        let mut present = false;
        service.dynamic_config().list_publishers(|p| {
            present |= p.publisher_id == owner;
            CallbackProgression::Continue
        });
        present
    }
}

/// The perception half's end of the services, for a model of image side `SIDE`.
pub struct PerceptionPorts<const SIDE: usize> {
    /// Camera frames in.
    pub frames: Inbox<CameraFrame<SIDE, SIDE>>,
    /// Task requests in.
    pub tasks: Inbox<TaskRequest>,
    /// Explanations out.
    pub explanations: Pub<Explanation>,
}

impl<const SIDE: usize> PerceptionPorts<SIDE> {
    /// Opens (or creates) the perception services named by `config`.
    pub fn open(node: &IpcNode, config: &Config) -> Result<Self, IpcError> {
        let s = &config.services;
        let n = |x: &str| config.service_name(x);
        Ok(PerceptionPorts {
            frames: Inbox::owned(node, &n(&s.camera))?,
            tasks: Inbox::owned(node, &n(&s.task))?,
            explanations: publisher(node, &n(&s.explanation))?,
        })
    }
}

/// The control half's end of the services.
pub struct ControlPorts {
    /// Joint state in.
    pub joints: Inbox<JointState>,
    /// Joint commands out.
    pub commands: Pub<JointCommand>,
    /// Status out.
    pub status: Pub<RuntimeStatus>,
}

impl ControlPorts {
    /// Opens (or creates) the control services named by `config`.
    pub fn open(node: &IpcNode, config: &Config) -> Result<Self, IpcError> {
        let s = &config.services;
        let n = |x: &str| config.service_name(x);
        Ok(ControlPorts {
            joints: Inbox::owned(node, &n(&s.joint_state))?,
            commands: publisher(node, &n(&s.command))?,
            status: publisher(node, &n(&s.status))?,
        })
    }
}

/// The other end: what a simulator (or an arm driver and camera) opens.
pub struct SimPorts<const SIDE: usize> {
    /// Camera frames out.
    pub frames: Pub<CameraFrame<SIDE, SIDE>>,
    /// Joint state out.
    pub joints: Pub<JointState>,
    /// Task requests out.
    pub tasks: Pub<TaskRequest>,
    /// Joint commands in.
    pub commands: Inbox<JointCommand>,
    /// Explanations in.
    pub explanations: Inbox<Explanation>,
    /// Status in.
    pub status: Inbox<RuntimeStatus>,
}

impl<const SIDE: usize> SimPorts<SIDE> {
    /// Opens (or creates) every service named by `config`.
    pub fn open(node: &IpcNode, config: &Config) -> Result<Self, IpcError> {
        let s = &config.services;
        let n = |x: &str| config.service_name(x);
        Ok(SimPorts {
            frames: publisher(node, &n(&s.camera))?,
            joints: publisher(node, &n(&s.joint_state))?,
            tasks: publisher(node, &n(&s.task))?,
            commands: Inbox::new(subscriber(node, &n(&s.command))?),
            explanations: Inbox::new(subscriber(node, &n(&s.explanation))?),
            status: Inbox::new(subscriber(node, &n(&s.status))?),
        })
    }

    /// A fresh joint-state publisher (a restarted arm: the runtime re-synchronises).
    pub fn restart_joint_stream(&mut self, node: &IpcNode, config: &Config) -> Result<(), IpcError> {
        let name = config.service_name(&config.services.joint_state);
        self.joints = publisher(node, &name)?;
        Ok(())
    }

    /// A fresh camera publisher (a restarted camera: a new demonstration).
    pub fn restart_frame_stream(&mut self, node: &IpcNode, config: &Config) -> Result<(), IpcError> {
        let name = config.service_name(&config.services.camera);
        self.frames = publisher(node, &name)?;
        Ok(())
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Inbox<T> {
    /// The next sample, copied out of shared memory, and how it arrived.
    pub fn receive_copy(&mut self) -> Result<Option<(T, Arrival)>, IpcError> {
        match self.receive_owned()? {
            None => Ok(None),
            Some((sample, origin)) => {
                let value: T = *sample;
                drop(sample);
                Ok(Some((value, self.arrival(origin))))
            }
        }
    }
}

impl<T: Debug + ZeroCopySend + 'static> Inbox<T> {
    /// A stranger's arrival asks whether the owner is still on the service (a scan of its
    /// publishers); the owner's, every cycle, need not.
    fn arrival(&self, origin: Origin) -> Arrival {
        Arrival { origin, owner_present: origin != Origin::Stranger || self.owner_present() }
    }
}

impl<const SIDE: usize> PerceptionLink<SIDE> for PerceptionPorts<SIDE> {
    fn frame(&mut self, _now_ns: u64, into: &mut CameraFrame<SIDE, SIDE>) -> Result<Option<Arrival>, IpcError> {
        let Some((sample, origin)) = self.frames.receive_owned()? else { return Ok(None) };
        // SAFETY: both are valid, aligned frames that do not overlap (`into` is ours, the
        // sample is in shared memory); a frame is plain data, so a bitwise copy is a
        // valid frame.
        unsafe { std::ptr::copy_nonoverlapping(&*sample as *const CameraFrame<SIDE, SIDE>, into, 1) };
        drop(sample);
        Ok(Some(self.frames.arrival(origin)))
    }

    fn take_over_frames(&mut self) {
        self.frames.take_over();
    }

    fn task(&mut self, _now_ns: u64) -> Result<Option<(TaskRequest, Arrival)>, IpcError> {
        self.tasks.receive_copy()
    }

    fn take_over_tasks(&mut self) {
        self.tasks.take_over();
    }

    fn explanation(&mut self, _now_ns: u64, e: &Explanation) -> Result<(), IpcError> {
        send(&self.explanations, e)
    }
}

impl ControlLink for ControlPorts {
    fn joint_state(&mut self, _now_ns: u64) -> Result<Option<(JointState, Arrival)>, IpcError> {
        self.joints.receive_copy()
    }

    fn take_over_joints(&mut self) {
        self.joints.take_over();
    }

    fn status(&mut self, _now_ns: u64, s: &RuntimeStatus) -> Result<(), IpcError> {
        send(&self.status, s)
    }

    fn command(&mut self, _now_ns: u64, c: &JointCommand) -> Result<(), IpcError> {
        send(&self.commands, c)
    }
}
