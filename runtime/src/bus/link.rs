//! What a half's cycle takes in and sends out, apart from how: iceoryx2 ports on the
//! robot ([`crate::bus::ipc`]), the same ports teeing into a recording
//! ([`crate::Recorded`]), or a recording read back ([`crate::record::replay`]). Each inbound
//! message comes with its [`Arrival`]: which publisher it came from, and, for another
//! publisher's, whether the owner's was still on the service at that moment (the one
//! fact about the bus the halves act on), so a replay decides exactly as the run did.

use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, RuntimeStatus, TaskRequest};
use shared::recording::{ARRIVAL_NEW, ARRIVAL_OWNER, ARRIVAL_STRANGER, ARRIVAL_STRANGER_OWNER_GONE};

/// A port failure, naming the service and the step (on the robot, iceoryx2's).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IpcError {
    /// Which service or port.
    pub what: String,
    /// iceoryx2's error.
    pub error: String,
}

impl std::fmt::Display for IpcError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "iceoryx2: {}: {}", self.what, self.error)
    }
}

impl std::error::Error for IpcError {}

/// Where a sample came from, as an inbox that keeps an owner sees it ([`crate::bus::ipc::Inbox`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// The service's owner.
    Owner,
    /// The first publisher heard, now the owner.
    New,
    /// Another publisher: ignored unless the caller lets it take over
    /// (`Inbox::take_over`).
    Stranger,
}

/// An injected fault: the next trajectory step fails.
pub const INJECT_TRAJECTORY: u8 = 1;
/// An injected fault: the joint-state port fails.
pub const INJECT_JOINT_PORT: u8 = 2;

/// How an inbound sample arrived.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Arrival {
    /// Which publisher it came from.
    pub origin: Origin,
    /// Whether the owner's publisher was on the service when it came (always true for
    /// the owner's own samples and a new stream's).
    pub owner_present: bool,
}

impl Arrival {
    /// The owner's sample.
    pub const OWNER: Arrival = Arrival { origin: Origin::Owner, owner_present: true };

    /// Its code in a recording.
    pub fn code(self) -> u8 {
        match (self.origin, self.owner_present) {
            (Origin::Owner, _) => ARRIVAL_OWNER,
            (Origin::New, _) => ARRIVAL_NEW,
            (Origin::Stranger, true) => ARRIVAL_STRANGER,
            (Origin::Stranger, false) => ARRIVAL_STRANGER_OWNER_GONE,
        }
    }

    /// The arrival a recording's code stands for.
    pub fn from_code(code: u8) -> Option<Arrival> {
        let (origin, owner_present) = match code {
            ARRIVAL_OWNER => (Origin::Owner, true),
            ARRIVAL_NEW => (Origin::New, true),
            ARRIVAL_STRANGER => (Origin::Stranger, true),
            ARRIVAL_STRANGER_OWNER_GONE => (Origin::Stranger, false),
            _ => return None,
        };
        Some(Arrival { origin, owner_present })
    }
}

/// The perception half's inputs and output.
pub trait PerceptionLink<const SIDE: usize> {
    /// Copies the next queued frame into `into` (out of shared memory before anything
    /// reads it); `None` when none is queued. `now_ns` is the cycle's time.
    fn frame(&mut self, now_ns: u64, into: &mut CameraFrame<SIDE, SIDE>) -> Result<Option<Arrival>, IpcError>;
    /// Makes the publisher of the last stranger's frame the owner.
    fn take_over_frames(&mut self);
    /// The next queued task request, copied.
    fn task(&mut self, now_ns: u64) -> Result<Option<(TaskRequest, Arrival)>, IpcError>;
    /// Makes the publisher of the last stranger's request the owner.
    fn take_over_tasks(&mut self);
    /// Publishes an explanation.
    fn explanation(&mut self, now_ns: u64, e: &Explanation) -> Result<(), IpcError>;
}

/// The control half's inputs and outputs.
pub trait ControlLink {
    /// The next queued joint state, copied; `None` when none is queued.
    fn joint_state(&mut self, now_ns: u64) -> Result<Option<(JointState, Arrival)>, IpcError>;
    /// Makes the publisher of the last stranger's state the owner.
    fn take_over_joints(&mut self);
    /// Publishes a status.
    fn status(&mut self, now_ns: u64, s: &RuntimeStatus) -> Result<(), IpcError>;
    /// Publishes a command.
    fn command(&mut self, now_ns: u64, c: &JointCommand) -> Result<(), IpcError>;
    /// The faults to inject into this cycle at `now_ns` (`INJECT_*` bits): the
    /// campaign's `live` ones on the robot and in a recording, the recorded ones in a
    /// replay.
    fn injection(&mut self, _now_ns: u64, live: u8) -> u8 {
        live
    }
    /// The process's allocator health now (system-allocator calls, pool bytes carved):
    /// the registered pool's on the bus, recorded on change, the recorded one in a replay.
    fn pool_health(&mut self, _now_ns: u64) -> Option<(u64, u64)> {
        crate::schedule::pool::pool_reading()
    }
    /// Whether the inputs have ended (a replay's recording is used up); never on the bus.
    fn ended(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_arrival_comes_back_from_its_code() {
        for origin in [Origin::Owner, Origin::New, Origin::Stranger] {
            for owner_present in [true, false] {
                let a = Arrival { origin, owner_present: owner_present || origin != Origin::Stranger };
                assert_eq!(Arrival::from_code(a.code()), Some(a));
            }
        }
        assert_eq!(Arrival::from_code(9), None);
    }
}
