//! Recording (MCAP), the live view (Foxglove WebSocket) and replay: the rings the cycles
//! record into, the recorded link, the writer and the reader.

pub(crate) mod record_ring;
pub(crate) mod record_tap;
pub(crate) mod recorded;
#[cfg(feature = "record")]
pub(crate) mod recorder;
#[cfg(feature = "record")]
pub mod replay;
#[cfg(feature = "record")]
pub(crate) mod viewer;
