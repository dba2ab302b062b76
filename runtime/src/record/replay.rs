//! `runtime replay`: a recording's inbound messages drive both halves again, without
//! IPC, under the lockstep schedule the run used, and every message the halves send is
//! compared bit for bit with the one the run sent. What a replay needs is in the file:
//! the configuration, the artifact's path and hash, the instruction set.
//!
//! Only lockstep runs replay: in real time the two halves meet through the lock-free
//! handoff at moments the recording does not hold.

use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, Plain, RuntimeStatus, TaskRequest};
use shared::recording::{self, RAW_CHANNELS, RecordHeader};

use crate::bus::link::{Arrival, ControlLink, IpcError, PerceptionLink};
use crate::config::{ClockMode, Config};
use crate::schedule::driver::{self, Hooks, Run};
use runtime_core::Model;

/// Why a recording could not be replayed.
#[derive(Debug)]
pub enum ReplayError {
    /// The file could not be read or is not an MCAP file.
    Read(PathBuf, String),
    /// It lacks what a replay needs.
    Incomplete(String),
    /// It was recorded in real time.
    RealTime,
    /// The run could not be set up again.
    Run(String),
}

impl std::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReplayError::Read(p, e) => write!(f, "{}: {e}", p.display()),
            ReplayError::Incomplete(e) => write!(f, "not a replayable recording: {e}"),
            ReplayError::RealTime => write!(f, "a real-time recording: only lockstep runs replay bit for bit"),
            ReplayError::Run(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ReplayError {}

/// One raw record.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawRecord {
    /// Its raw channel, an index into [`RAW_CHANNELS`].
    pub channel: usize,
    /// Its header.
    pub header: RecordHeader,
    /// The message's bytes.
    pub payload: Vec<u8>,
}

/// A recording read back: its replay metadata and raw records in the run's order.
#[derive(Debug, Default)]
pub struct Recording {
    /// [`recording::METADATA`]'s keys and values.
    pub metadata: BTreeMap<String, String>,
    /// The raw records, by `header.order`.
    pub records: Vec<RawRecord>,
    /// Messages per topic, every channel (viewer channels too).
    pub counts: BTreeMap<String, u64>,
}

impl Recording {
    /// Reads `path` (an MCAP file).
    pub fn read(path: &Path) -> Result<Recording, ReplayError> {
        let bytes = std::fs::read(path).map_err(|e| ReplayError::Read(path.into(), e.to_string()))?;
        Recording::parse(&bytes).map_err(|e| ReplayError::Read(path.into(), e))
    }

    /// Parses an MCAP file's bytes.
    pub fn parse(bytes: &[u8]) -> Result<Recording, String> {
        let mut r = Recording::default();
        for record in mcap::read::LinearReader::new(bytes).map_err(|e| e.to_string())? {
            if let mcap::records::Record::Metadata(m) = record.map_err(|e| e.to_string())?
                && m.name == recording::METADATA
            {
                r.metadata = m.metadata;
            }
        }
        for message in mcap::MessageStream::new(bytes).map_err(|e| e.to_string())? {
            let m = message.map_err(|e| e.to_string())?;
            *r.counts.entry(m.channel.topic.clone()).or_default() += 1;
            let Some(channel) = RAW_CHANNELS.iter().position(|t| *t == m.channel.topic) else { continue };
            let (header, payload) = RecordHeader::split(&m.data)
                .ok_or_else(|| format!("a {} message of {} bytes has no header", m.channel.topic, m.data.len()))?;
            r.records.push(RawRecord { channel, header, payload: payload.to_vec() });
        }
        r.records.sort_by_key(|x| x.header.order);
        Ok(r)
    }

    fn key(&self, key: &str) -> Result<&str, ReplayError> {
        self.metadata.get(key).map(String::as_str).ok_or_else(|| ReplayError::Incomplete(format!("no {key:?}")))
    }

    /// The configuration the run used.
    pub fn config(&self) -> Result<Config, ReplayError> {
        Config::parse(self.key(recording::KEY_CONFIG)?, Path::new("the recording's configuration"))
            .map_err(|e| ReplayError::Incomplete(e.to_string()))
    }

    /// The artifact's recorded path and hash.
    pub fn artifact(&self) -> Result<(PathBuf, u64), ReplayError> {
        let path = PathBuf::from(self.key(recording::KEY_ARTIFACT)?);
        let hash = u64::from_str_radix(self.key(recording::KEY_ARTIFACT_HASH)?, 16)
            .map_err(|e| ReplayError::Incomplete(format!("artifact hash: {e}")))?;
        Ok((path, hash))
    }

    /// The instruction set the run's kernels used.
    pub fn isa(&self) -> Result<&str, ReplayError> {
        self.key(recording::KEY_ISA)
    }
}

/// The first output that differs from the recording.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Difference {
    /// The raw channel.
    pub topic: &'static str,
    /// Which of its messages (from 0).
    pub index: usize,
    /// The cycle's time (ns).
    pub now_ns: u64,
    /// The first field that differs, or what is missing.
    pub field: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} message {} at {} ns: {}", self.topic, self.index, self.now_ns, self.field)
    }
}

/// What a replay found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReplayReport {
    /// Inbound records fed to the halves.
    pub inbound: usize,
    /// Outputs compared, per raw channel.
    pub compared: [usize; RAW_CHANNELS.len()],
    /// The first difference; `None`: bit-identical.
    pub first_difference: Option<Difference>,
    /// Outputs that differed.
    pub differences: usize,
}

struct State {
    inbound: VecDeque<RawRecord>,
    pool: Option<(u64, u64)>,
    expected: Vec<VecDeque<RawRecord>>,
    report: ReplayReport,
}

impl State {
    fn next_is(&self, topic: &str) -> bool {
        self.inbound.front().is_some_and(|r| RAW_CHANNELS[r.channel] == topic)
    }

    fn take(&mut self, topic: &str) -> Option<RawRecord> {
        if !self.next_is(topic) {
            return None;
        }
        self.report.inbound += 1;
        self.inbound.pop_front()
    }

    fn differ(&mut self, d: Difference) {
        self.report.differences += 1;
        self.report.first_difference.get_or_insert(d);
    }

    fn compare<T: Plain + Default + std::fmt::Debug>(&mut self, topic: &'static str, now_ns: u64, sent: &T) {
        let channel = RAW_CHANNELS.iter().position(|t| *t == topic).unwrap_or(0);
        let index = self.report.compared[channel];
        self.report.compared[channel] += 1;
        let Some(want) = self.expected[channel].pop_front() else {
            return self.differ(Difference {
                topic,
                index,
                now_ns,
                field: "not in the recording (it sent fewer)".into(),
            });
        };
        if want.payload == sent.as_bytes() && want.header.now_ns == now_ns {
            return;
        }
        let mut recorded = T::default();
        let field = match recorded.copy_from_bytes(&want.payload) {
            Err(e) => e.to_string(),
            Ok(()) if want.header.now_ns != now_ns => {
                format!("sent at {now_ns} ns, recorded at {}", want.header.now_ns)
            }
            Ok(()) => first_field(&format!("{recorded:#?}"), &format!("{sent:#?}")),
        };
        self.differ(Difference { topic, index, now_ns, field });
    }
}

/// The path of the first line where two pretty `Debug` renderings differ, with both
/// values: `pairs[2].c[1]: recorded 0.25, replayed 0.2500001`.
fn first_field(recorded: &str, replayed: &str) -> String {
    // Open structs and arrays above the current line: (label, is an array, children seen).
    let mut open: Vec<(String, bool, usize)> = Vec::new();
    for (a, b) in recorded.lines().zip(replayed.lines()) {
        let line = a.trim().trim_end_matches(',');
        if line.starts_with('}') || line.starts_with(']') {
            open.pop();
            continue;
        }
        let label = match (line.split_once(": "), open.last_mut()) {
            (Some((name, _)), parent) => {
                if let Some(p) = parent {
                    p.2 += 1;
                }
                name.to_string()
            }
            (None, Some(parent)) if parent.1 => {
                parent.2 += 1;
                format!("[{}]", parent.2 - 1)
            }
            // The root's type name.
            (None, _) => String::new(),
        };
        if a != b {
            let mut path: String = open.iter().map(|o| &o.0).chain([&label]).fold(String::new(), |mut p, l| {
                if !p.is_empty() && !l.starts_with('[') && !l.is_empty() {
                    p.push('.');
                }
                p.push_str(l);
                p
            });
            if path.is_empty() {
                path = "the message".into();
            }
            let value = |l: &str| l.trim().trim_end_matches(',').rsplit(": ").next().unwrap_or("").to_string();
            return format!("{path}: recorded {}, replayed {}", value(a), value(b));
        }
        if line.ends_with('{') || line.ends_with('[') {
            open.push((label, line.ends_with('['), 0));
        }
    }
    "lengths differ".into()
}

/// The perception half's end of a replay.
struct PerceptionReplay<'a>(&'a RefCell<State>);
/// The control half's end of a replay.
struct ControlReplay<'a>(&'a RefCell<State>);

fn arrival(r: &RawRecord) -> Arrival {
    Arrival::from_code(r.header.arrival).unwrap_or(Arrival::OWNER)
}

impl<const SIDE: usize> PerceptionLink<SIDE> for PerceptionReplay<'_> {
    fn frame(&mut self, _now_ns: u64, into: &mut CameraFrame<SIDE, SIDE>) -> Result<Option<Arrival>, IpcError> {
        let Some(r) = self.0.borrow_mut().take(recording::FRAMES) else { return Ok(None) };
        into.copy_from_bytes(&r.payload)
            .map_err(|e| IpcError { what: "replayed frame".into(), error: e.to_string() })?;
        Ok(Some(arrival(&r)))
    }

    fn take_over_frames(&mut self) {}

    fn task(&mut self, _now_ns: u64) -> Result<Option<(TaskRequest, Arrival)>, IpcError> {
        let Some(r) = self.0.borrow_mut().take(recording::TASKS) else { return Ok(None) };
        let mut t = TaskRequest::default();
        t.copy_from_bytes(&r.payload).map_err(|e| IpcError { what: "replayed task".into(), error: e.to_string() })?;
        Ok(Some((t, arrival(&r))))
    }

    fn take_over_tasks(&mut self) {}

    fn explanation(&mut self, now_ns: u64, e: &Explanation) -> Result<(), IpcError> {
        self.0.borrow_mut().compare(recording::EXPLANATIONS, now_ns, e);
        Ok(())
    }
}

impl ControlLink for ControlReplay<'_> {
    fn joint_state(&mut self, _now_ns: u64) -> Result<Option<(JointState, Arrival)>, IpcError> {
        let mut state = self.0.borrow_mut();
        let Some(r) = state.take(recording::JOINT_STATES) else {
            if let Some(next) = state.inbound.front() {
                // Lockstep wakes on a joint state; anything else here is out of order.
                let topic = RAW_CHANNELS[next.channel];
                let now_ns = next.header.now_ns;
                state.inbound.clear();
                state.differ(Difference { topic, index: 0, now_ns, field: "out of lockstep order".into() });
            }
            return Ok(None);
        };
        let mut s = JointState::default();
        s.copy_from_bytes(&r.payload)
            .map_err(|e| IpcError { what: "replayed joint state".into(), error: e.to_string() })?;
        Ok(Some((s, arrival(&r))))
    }

    fn take_over_joints(&mut self) {}

    fn status(&mut self, now_ns: u64, s: &RuntimeStatus) -> Result<(), IpcError> {
        self.0.borrow_mut().compare(recording::STATUS, now_ns, s);
        Ok(())
    }

    fn command(&mut self, now_ns: u64, c: &JointCommand) -> Result<(), IpcError> {
        self.0.borrow_mut().compare(recording::COMMANDS, now_ns, c);
        Ok(())
    }

    fn injection(&mut self, _now_ns: u64, _live: u8) -> u8 {
        self.0.borrow_mut().take(recording::INJECTED).and_then(|r| r.payload.first().copied()).unwrap_or(0)
    }

    fn pool_health(&mut self, _now_ns: u64) -> Option<(u64, u64)> {
        let mut state = self.0.borrow_mut();
        if let Some(health) = state.take(recording::POOL).and_then(|r| recording::pool_from_bytes(&r.payload)) {
            state.pool = health;
        }
        state.pool
    }

    fn ended(&self) -> bool {
        self.0.borrow().inbound.is_empty()
    }
}

/// Replays `recording` on `model` (loaded for the instruction set to replay on) under
/// `config` (the recording's, as [`Recording::config`] gives it).
pub fn replay<const SIDE: usize, const G: usize>(
    config: &Config,
    model: Model<SIDE, G>,
    recording: Recording,
) -> Result<ReplayReport, ReplayError> {
    if config.clock != ClockMode::Lockstep {
        return Err(ReplayError::RealTime);
    }
    let mut halves = driver::halves(config, model).map_err(|e| ReplayError::Run(e.to_string()))?;
    let mut expected = vec![VecDeque::new(); RAW_CHANNELS.len()];
    let mut inbound = VecDeque::new();
    for r in recording.records {
        if recording::INBOUND.contains(&RAW_CHANNELS[r.channel]) {
            inbound.push_back(r);
        } else {
            expected[r.channel].push_back(r);
        }
    }
    let state = RefCell::new(State { inbound, pool: None, expected, report: ReplayReport::default() });
    let stop = AtomicBool::new(false);
    let hooks = Hooks { ready: &|| {}, steady: &|| {}, stopping: &|| {}, inject: None, record: None };
    let run = Run { config, stop: &stop, hooks: &hooks };
    let r = driver::lockstep_over(&run, &mut halves, &mut PerceptionReplay(&state), &mut ControlReplay(&state));
    let mut state = state.into_inner();
    if let Err(e) = r {
        // A run that ended on an error (a lost port, replayed) ends its replay the same way.
        tracing::info!("the replayed run ended: {e}");
    }
    let left: Vec<(usize, usize, u64)> = (state.expected.iter().enumerate())
        .filter_map(|(channel, left)| left.front().map(|r| (channel, left.len(), r.header.now_ns)))
        .collect();
    for (channel, n, now_ns) in left {
        let index = state.report.compared[channel];
        let field = format!("{n} more in the recording (the replay sent fewer)");
        state.differ(Difference { topic: RAW_CHANNELS[channel], index, now_ns, field });
    }
    Ok(state.report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_differing_field_is_named_with_both_values() {
        let mut a = JointCommand::default();
        a.position[2] = 0.5;
        let mut b = a;
        b.position[2] = 0.25;
        let f = first_field(&format!("{a:#?}"), &format!("{b:#?}"));
        assert_eq!(f, "position[2]: recorded 0.5, replayed 0.25");
        let mut s = RuntimeStatus::default();
        let mut t = s;
        t.faults.brakes = 3;
        s.faults.brakes = 1;
        assert_eq!(first_field(&format!("{s:#?}"), &format!("{t:#?}")), "faults.brakes: recorded 1, replayed 3");
        let mut e = Explanation::default();
        e.pair_count = 2;
        let mut f = e;
        f.pairs[1].c[4] = 1.5;
        assert_eq!(first_field(&format!("{e:#?}"), &format!("{f:#?}")), "pairs[1].c[4]: recorded 0.0, replayed 1.5");
    }
}
