//! The model at compile-time shapes: the input rule, the kernels, the forward pass, the heads that name objects.

pub(crate) mod input;
pub(crate) mod kernels;
pub(crate) mod model;
pub(crate) mod model_shapes;
pub(crate) mod naming;
