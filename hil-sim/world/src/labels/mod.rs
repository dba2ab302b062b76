//! What holds between objects (the labeller), the BlocksWorld dataset it labels, and a
//! look at data sets.

pub(crate) mod dataset;
pub(crate) mod inspect;
pub(crate) mod labeller;
