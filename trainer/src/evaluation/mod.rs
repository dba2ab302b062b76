//! Evaluation the paper's way with the runtime's own code: explanations and their
//! metrics, traces, figures, the burn reference forward pass, precision comparisons, the
//! artifact report.

pub(crate) mod compare;
pub(crate) mod demo_trace;
pub mod eval;
pub(crate) mod inspect;
pub mod plan_metrics;
pub(crate) mod plot;
pub(crate) mod precision;
pub(crate) mod reference;
pub(crate) mod runtime_model;
