//! The control half's watchdog: which of its inputs it can trust, as one state.
//!
//! ```text
//! Unsynced --first valid joint state--> Live
//! Live --joint states stop (timeout)--> ArmSilent --valid joint state--> Live
//! Live --frames stop while a goal is tracked--> Blind --frames return--> Live
//! Blind --a new goal--> Live
//! ```
//!
//! In `ArmSilent` and `Blind` the arm is brought to rest and held; a new stream (another
//! joint-state publisher) re-synchronises from any state.

/// What the control half trusts now.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Watchdog {
    /// No joint state yet: nothing is commanded.
    #[default]
    Unsynced,
    /// Joint states and (where a goal needs them) frames are fresh.
    Live,
    /// Frames stopped while a goal was tracked: at rest, holding, until they return.
    Blind,
    /// Joint states stopped: the goal is dropped and the arm held where commanded.
    ArmSilent,
}

impl Watchdog {
    /// Whether the half has a commanded state to hold or move from.
    pub fn synced(self) -> bool {
        self != Watchdog::Unsynced
    }

    /// Whether the arm is held because an input went quiet.
    pub fn holding(self) -> bool {
        matches!(self, Watchdog::Blind | Watchdog::ArmSilent)
    }
}
