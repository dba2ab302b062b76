//! The sequence number and time stamp every message starts with.

use super::MessageError;

/// Sequence number and time stamp (nanoseconds of the sender's monotonic clock, or of
/// the simulated clock in lockstep runs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(C)]
pub struct Stamp {
    /// Increases by at least one per message on a service.
    pub sequence: u64,
    /// Strictly increasing on a service.
    pub timestamp_ns: u64,
}

impl Stamp {
    /// A stamp.
    pub const fn new(sequence: u64, timestamp_ns: u64) -> Stamp {
        Stamp { sequence, timestamp_ns }
    }

    /// Refuses a stamp that does not come strictly after `previous`.
    pub fn check_after(self, previous: Option<Stamp>) -> Result<(), MessageError> {
        let Some(p) = previous else { return Ok(()) };
        if self.sequence <= p.sequence {
            return Err(MessageError::NonIncreasing { field: "sequence", previous: p.sequence, found: self.sequence });
        }
        if self.timestamp_ns <= p.timestamp_ns {
            return Err(MessageError::NonIncreasing {
                field: "timestamp_ns",
                previous: p.timestamp_ns,
                found: self.timestamp_ns,
            });
        }
        Ok(())
    }
}
