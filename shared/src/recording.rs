//! The layout of a run's recording (an MCAP file): the channels that carry every
//! message the runtime took in and sent out, exactly as it saw them, and the metadata a
//! replay needs. The runtime writes it, `runtime replay` and the tests read it; viewer
//! channels (Foxglove's well-known schemas) sit beside these and are the runtime's own.
//!
//! Each message on a raw channel is a [`RecordHeader`] followed by the message's bytes
//! ([`crate::messages::Plain`]), both in little-endian order.

/// The message encoding of the raw channels.
pub const RAW_ENCODING: &str = "xnr.repr-c-le";
/// The schema encoding of the raw channels' schemas (their names are the message types).
pub const RAW_SCHEMA_ENCODING: &str = "xnr.repr-c-le";

/// Camera frames in.
pub const FRAMES: &str = "/runtime/in/camera";
/// Joint states in.
pub const JOINT_STATES: &str = "/runtime/in/joint_state";
/// Task requests in.
pub const TASKS: &str = "/runtime/in/task";
/// Joint commands out.
pub const COMMANDS: &str = "/runtime/out/command";
/// Explanations out.
pub const EXPLANATIONS: &str = "/runtime/out/explanation";
/// Status out.
pub const STATUS: &str = "/runtime/out/status";
/// Faults the run injected into itself (a campaign's): replayed at the same place.
pub const INJECTED: &str = "/runtime/in/injected";

/// The process's allocator health as the control cycle read it (system-allocator calls
/// and pool bytes carved, the status reports them), recorded when it changes: what the
/// machine says, not the messages, so a replay reads it back like a message.
pub const POOL: &str = "/runtime/in/pool";

/// Every raw channel, inbound first.
pub const RAW_CHANNELS: [&str; 8] = [FRAMES, JOINT_STATES, TASKS, INJECTED, POOL, COMMANDS, EXPLANATIONS, STATUS];

/// The index of `topic` in [`RAW_CHANNELS`] (`u8::MAX` for another topic), computed at
/// compile time where `topic` is a constant, so a cycle that records pays nothing for it.
pub const fn channel(topic: &str) -> u8 {
    let mut i = 0;
    while i < RAW_CHANNELS.len() {
        let (a, b) = (RAW_CHANNELS[i].as_bytes(), topic.as_bytes());
        if a.len() == b.len() {
            let mut k = 0;
            while k < a.len() && a[k] == b[k] {
                k += 1;
            }
            if k == a.len() {
                return i as u8;
            }
        }
        i += 1;
    }
    u8::MAX
}

/// Inbound raw channels (what a replay feeds the halves).
pub const INBOUND: [&str; 5] = [FRAMES, JOINT_STATES, TASKS, INJECTED, POOL];

/// A [`POOL`] record's payload: 1 (read) or 0 (no pool registered), then the calls and
/// the carved bytes, little-endian.
pub fn pool_bytes(health: Option<(u64, u64)>) -> [u8; 17] {
    let mut b = [0u8; 17];
    if let Some((calls, carved)) = health {
        b[0] = 1;
        b[1..9].copy_from_slice(&calls.to_le_bytes());
        b[9..].copy_from_slice(&carved.to_le_bytes());
    }
    b
}

/// The health a [`POOL`] payload holds; `None` when it is not one.
pub fn pool_from_bytes(b: &[u8]) -> Option<Option<(u64, u64)>> {
    let b: &[u8; 17] = b.try_into().ok()?;
    let word = |i: usize| u64::from_le_bytes([0, 1, 2, 3, 4, 5, 6, 7].map(|k| b[i + k]));
    match b[0] {
        0 => Some(None),
        1 => Some(Some((word(1), word(9)))),
        _ => None,
    }
}

/// The name of the metadata record a replay reads.
pub const METADATA: &str = "xnr.replay";
/// Metadata keys: the configuration as TOML.
pub const KEY_CONFIG: &str = "config_toml";
/// The artifact's path as the runtime was given it.
pub const KEY_ARTIFACT: &str = "artifact_path";
/// The artifact file's FNV-1a 64 hash, 16 hex digits.
pub const KEY_ARTIFACT_HASH: &str = "artifact_fnv1a64";
/// FNV-1a (64 bit) of a file's bytes: what a recording names its artifact by.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The instruction set the kernels ran on.
pub const KEY_ISA: &str = "isa";
/// The source revision the runtime was built from.
pub const KEY_REVISION: &str = "revision";
/// The schedule (`lockstep` or `real-time`).
pub const KEY_CLOCK: &str = "clock";

/// Where a sample came from, as the runtime's inbox classified it.
pub const ARRIVAL_OWNER: u8 = 0;
/// The first publisher heard (a new stream).
pub const ARRIVAL_NEW: u8 = 1;
/// Another publisher while the owner's was on the service.
pub const ARRIVAL_STRANGER: u8 = 2;
/// Another publisher after the owner's had left the service.
pub const ARRIVAL_STRANGER_OWNER_GONE: u8 = 3;
/// Not an inbound message.
pub const ARRIVAL_NONE: u8 = 0xFF;

/// What precedes each raw message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordHeader {
    /// The record's place in the run: one count across every raw channel.
    pub order: u64,
    /// The cycle's time (ns) when the runtime took or sent it.
    pub now_ns: u64,
    /// An `ARRIVAL_*` code.
    pub arrival: u8,
}

impl RecordHeader {
    /// Its size in bytes.
    pub const LEN: usize = 24;

    /// The header's bytes.
    pub fn to_bytes(&self) -> [u8; Self::LEN] {
        let mut b = [0u8; Self::LEN];
        b[..8].copy_from_slice(&self.order.to_le_bytes());
        b[8..16].copy_from_slice(&self.now_ns.to_le_bytes());
        b[16] = self.arrival;
        b
    }

    /// The header at the start of `bytes` and the message after it; `None` when too short.
    pub fn split(bytes: &[u8]) -> Option<(RecordHeader, &[u8])> {
        if bytes.len() < Self::LEN {
            return None;
        }
        let word = |i: usize| u64::from_le_bytes([0, 1, 2, 3, 4, 5, 6, 7].map(|k| bytes[i + k]));
        Some((RecordHeader { order: word(0), now_ns: word(8), arrival: bytes[16] }, &bytes[Self::LEN..]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_comes_back_from_its_bytes() {
        let h = RecordHeader { order: 9, now_ns: u64::MAX - 3, arrival: ARRIVAL_STRANGER };
        let mut b = h.to_bytes().to_vec();
        b.extend_from_slice(&[1, 2]);
        assert_eq!(RecordHeader::split(&b), Some((h, &[1u8, 2][..])));
        assert_eq!(RecordHeader::split(&b[..10]), None);
    }

    #[test]
    fn every_raw_channel_has_its_own_index() {
        for (i, t) in RAW_CHANNELS.iter().enumerate() {
            assert_eq!(channel(t), i as u8);
        }
        assert_eq!(channel("/camera/rgb"), u8::MAX);
    }

    #[test]
    fn a_pool_reading_comes_back_from_its_bytes() {
        for h in [None, Some((3, 1 << 40))] {
            assert_eq!(pool_from_bytes(&pool_bytes(h)), Some(h));
        }
        assert_eq!(pool_from_bytes(&[2; 17]), None);
        assert_eq!(pool_from_bytes(&[0; 3]), None);
    }
}
