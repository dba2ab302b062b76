//! The robot-PC runtime's library core.
//!
//! - [`kernels`]: 3x3 stride-2 convolution + ReLU and dense layers, portable and
//!   AVX2 / AVX-512 (chosen at run time).
//! - [`model`]: the forward pass at compile-time shapes, weights loaded once.
//! - [`input`]: one object's masked input, straight from a camera frame.
//! - [`explain`]: movement test, symbols, plan steps, online; [`essence`]: the steps all
//!   demonstrations share.
//! - [`perception`]: one perception cycle, frame to explanation, without allocation.
//!
//! Not built yet (issue "Runtime core" stays open): parity against the trainer (needs
//! the trainer), the paper's evaluation, the control loop.

pub mod control;
pub mod essence;
pub mod explain;
pub mod input;
pub mod kernels;
pub mod model;
pub mod perception;
pub mod pool;
