//! What a half takes in and sends out: the link abstraction and its iceoryx2 services.

pub mod ipc;
pub(crate) mod link;
