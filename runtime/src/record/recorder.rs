//! A run's recording and live view: the cycles push what they take in and send out
//! into two pre-allocated rings ([`RecordRing`]: one per half, so each has one
//! producer); a writer thread, not real-time, drains them into a Foxglove SDK context
//! whose sinks are an MCAP file and/or a Foxglove WebSocket server. On that thread each
//! record goes out on its raw channel (for replay) and is drawn on the viewer
//! channels ([`crate::record::viewer`]).
//!
//! Why the Foxglove SDK rather than the `mcap` crate alone: one context feeds both the
//! file and the live view with the same channels, and it carries Foxglove's well-known
//! schemas as types (the `mcap` crate, which the SDK writes through, reads the file
//! back in [`crate::record::replay`]).

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use foxglove::{ChannelBuilder, Context, McapWriter, McapWriterHandle, PartialMetadata, RawChannel, Schema};
use shared::messages::{CameraFrame, JointCommand, JointState, RuntimeStatus};
use shared::recording::{self, RAW_CHANNELS, RecordHeader};

use crate::record::record_ring::RecordRing;
use crate::record::record_tap::RecordTap;
use crate::record::viewer::Viewer;

/// Frames (and explanations, task requests) the perception ring holds: a second of
/// camera at 30 Hz.
pub const FRAME_SLOTS: usize = 32;
/// Records the control ring holds: 8 s of a 1 kHz cycle's state and command.
pub const CYCLE_SLOTS: usize = 16_384;

const fn max(a: usize, b: usize) -> usize {
    if a > b { a } else { b }
}

/// The largest record the control ring carries.
const CYCLE_PAYLOAD: usize =
    max(max(size_of::<JointState>(), size_of::<JointCommand>()), max(size_of::<RuntimeStatus>(), 1));

/// What to record to and what the file says about the run.
#[derive(Default)]
pub struct RecordOptions {
    /// The MCAP file to write (replaced if it exists).
    pub mcap: Option<PathBuf>,
    /// Serve the viewer channels live over the Foxglove WebSocket protocol here
    /// (`host`, `port`; port 0 picks a free one).
    pub live: Option<(String, u16)>,
    /// The replay metadata ([`recording::METADATA`]'s keys).
    pub metadata: BTreeMap<String, String>,
    /// The arm, to draw its link frames.
    pub arm: Option<kinematics::Arm<{ shared::messages::JOINTS }>>,
    /// The model's `c` width.
    pub groups: usize,
}

/// Why recording could not start or did not finish.
#[derive(Debug)]
pub enum RecordError {
    /// The MCAP file could not be created or written.
    File(PathBuf, String),
    /// The live view's server did not start.
    Live(String),
    /// Recordings store messages in this machine's byte order, which must be little-endian.
    BigEndian,
    /// The writer thread panicked.
    Panicked,
}

impl std::fmt::Display for RecordError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecordError::File(p, e) => write!(f, "recording to {}: {e}", p.display()),
            RecordError::Live(e) => write!(f, "live view: {e}"),
            RecordError::BigEndian => write!(f, "recordings are written only on little-endian machines"),
            RecordError::Panicked => write!(f, "the recording's writer thread panicked"),
        }
    }
}

impl std::error::Error for RecordError {}

/// What a finished recording holds.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecordReport {
    /// Records written per raw channel, in [`RAW_CHANNELS`] order.
    pub per_channel: [u64; RAW_CHANNELS.len()],
    /// Records the cycles dropped because a ring was full.
    pub dropped: u64,
}

struct Rings {
    tap: RecordTap,
    stop: AtomicBool,
}

/// A recording in progress; the cycles reach it through [`crate::schedule::driver::Hooks`].
pub struct Recorder {
    rings: Arc<Rings>,
    writer: Mutex<Option<JoinHandle<Result<RecordReport, RecordError>>>>,
    live_port: Option<u16>,
    /// The live view's server runtime, shut down after the server has stopped.
    tokio_rt: Mutex<Option<tokio::runtime::Runtime>>,
}

struct Sinks {
    mcap: Option<(PathBuf, McapWriterHandle<BufWriter<std::fs::File>>)>,
    live: Option<foxglove::WebSocketServerHandle>,
}

impl Recorder {
    /// Opens the sinks, advertises every channel and starts the writer thread; every
    /// buffer the cycles use is allocated here. `SIDE` is the model's image side.
    pub fn start<const SIDE: usize>(options: RecordOptions) -> Result<Recorder, RecordError> {
        if cfg!(target_endian = "big") {
            return Err(RecordError::BigEndian);
        }
        let ctx = Context::new();
        let mut sinks = Sinks { mcap: None, live: None };
        if let Some(path) = &options.mcap {
            let file_error = |e: &dyn std::fmt::Display| RecordError::File(path.clone(), e.to_string());
            let handle = McapWriter::new().context(&ctx).create_new_buffered_file(path).map_err(|e| file_error(&e))?;
            handle.write_metadata(recording::METADATA, options.metadata.clone()).map_err(|e| file_error(&e))?;
            sinks.mcap = Some((path.clone(), handle));
        }
        let mut tokio_rt = None;
        if let Some((host, port)) = &options.live {
            let rt = tokio::runtime::Builder::new_multi_thread()
                .worker_threads(1)
                .thread_name("live-view")
                .on_thread_start(crate::schedule::pool::off_cycle)
                .enable_all()
                .build()
                .map_err(|e| RecordError::Live(format!("its runtime: {e}")))?;
            let server = foxglove::WebSocketServer::new()
                .name("xnr runtime")
                .context(&ctx)
                .tokio_runtime(rt.handle())
                .bind(host.clone(), *port)
                // The raw channels are for replay, not for people.
                .channel_filter_fn(|c| !c.topic().starts_with("/runtime/"))
                .start_blocking()
                .map_err(|e| RecordError::Live(e.to_string()))?;
            sinks.live = Some(server);
            tokio_rt = Some(rt);
        }
        let live_port = sinks.live.as_ref().map(|s| s.port());
        let raw = raw_channels(&ctx)?;
        let viewer = Viewer::new(&ctx, options.arm, options.groups);
        let rings = Arc::new(Rings {
            tap: RecordTap::new(
                RecordRing::new(FRAME_SLOTS, size_of::<CameraFrame<SIDE, SIDE>>()),
                RecordRing::new(CYCLE_SLOTS, CYCLE_PAYLOAD),
            ),
            stop: AtomicBool::new(false),
        });
        let r = rings.clone();
        let writer = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                crate::schedule::pool::off_cycle();
                write_loop(&r, &raw, viewer, sinks, ctx)
            })
            .map_err(|e| RecordError::Live(format!("spawning the writer thread: {e}")))?;
        Ok(Recorder { rings, writer: Mutex::new(Some(writer)), live_port, tokio_rt: Mutex::new(tokio_rt) })
    }

    /// The live view's port, when it serves one.
    pub fn live_port(&self) -> Option<u16> {
        self.live_port
    }

    /// Records dropped so far (a full ring).
    pub fn dropped(&self) -> u64 {
        self.rings.tap.dropped()
    }

    /// Writes what is queued, closes the file and stops the live view (after the run:
    /// nothing may push any more).
    pub fn finish(&self) -> Result<RecordReport, RecordError> {
        self.rings.stop.store(true, Ordering::Release);
        let handle = self.writer.lock().map_err(|_| RecordError::Panicked)?.take();
        let Some(handle) = handle else { return Ok(RecordReport::default()) };
        let report = handle.join().map_err(|_| RecordError::Panicked);
        if let Some(rt) = self.tokio_rt.lock().ok().and_then(|mut r| r.take()) {
            rt.shutdown_background();
        }
        let mut report = report??;
        report.dropped = self.dropped();
        Ok(report)
    }

    /// What the cycles record into ([`crate::schedule::driver::Hooks::record`]).
    pub fn tap(&self) -> &RecordTap {
        &self.rings.tap
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// The message type of each raw channel, in [`RAW_CHANNELS`] order (the length is the
/// type's: a channel added there without its type here does not build).
const RAW_TYPES: [&str; RAW_CHANNELS.len()] = [
    "CameraFrame",
    "JointState",
    "TaskRequest",
    "InjectedFault",
    "PoolHealth",
    "JointCommand",
    "Explanation",
    "RuntimeStatus",
];

fn raw_channels(ctx: &Arc<Context>) -> Result<Vec<Arc<RawChannel>>, RecordError> {
    RAW_CHANNELS
        .iter()
        .zip(RAW_TYPES)
        .map(|(topic, ty)| {
            let schema = Schema::new(format!("xnr.{ty}"), recording::RAW_SCHEMA_ENCODING, Vec::new());
            ChannelBuilder::new(*topic)
                .context(ctx)
                .message_encoding(recording::RAW_ENCODING)
                .schema(schema)
                .build_raw()
                .map_err(|e| RecordError::Live(e.to_string()))
        })
        .collect()
}

fn write_loop(
    rings: &Rings,
    raw: &[Arc<RawChannel>],
    mut viewer: Viewer,
    sinks: Sinks,
    _ctx: Arc<Context>,
) -> Result<RecordReport, RecordError> {
    let mut report = RecordReport::default();
    let mut write = |channel: u8, record: &[u8]| {
        let (Some(ch), Some((header, payload))) = (raw.get(usize::from(channel)), RecordHeader::split(record)) else {
            return;
        };
        report.per_channel[usize::from(channel)] += 1;
        ch.log_with_meta(record, PartialMetadata { log_time: Some(header.now_ns) });
        viewer.show(RAW_CHANNELS[usize::from(channel)], &header, payload);
    };
    loop {
        // Bounded batches, so neither ring waits behind the other.
        let mut n = 0;
        while n < 64 && rings.tap.frames_ring().pop(&mut write) {
            n += 1;
        }
        while n < 4096 && rings.tap.cycles_ring().pop(&mut write) {
            n += 1;
        }
        if n == 0 {
            if rings.stop.load(Ordering::Acquire) {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }
    if let Some(server) = sinks.live {
        server.stop().wait_blocking();
    }
    if let Some((path, handle)) = sinks.mcap {
        handle.close().map_err(|e| RecordError::File(path, e.to_string()))?;
    }
    Ok(report)
}

/// What a replay needs to know of a run ([`recording::METADATA`]): its configuration,
/// the artifact's path and hash, the kernels' instruction set, the source revision.
pub fn replay_metadata(
    config: &crate::config::Config,
    artifact: &[u8],
    isa: runtime_core::Isa,
) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert(recording::KEY_CONFIG.into(), toml::to_string(config).unwrap_or_default());
    m.insert(recording::KEY_ARTIFACT.into(), config.model.artifact.display().to_string());
    m.insert(recording::KEY_ARTIFACT_HASH.into(), format!("{:016x}", recording::fnv1a64(artifact)));
    m.insert(recording::KEY_ISA.into(), isa.name().into());
    m.insert(recording::KEY_REVISION.into(), shared::source_revision());
    let clock = match config.clock {
        crate::config::ClockMode::Lockstep => "lockstep",
        crate::config::ClockMode::RealTime => "real-time",
    };
    m.insert(recording::KEY_CLOCK.into(), clock.into());
    m
}
