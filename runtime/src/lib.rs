//! The robot-PC runtime's library core.
//!
//! - [`kernels`]: 3x3 stride-2 convolution + ReLU and dense layers, portable and
//!   AVX2 / AVX-512 (chosen at run time).
//! - [`model`]: the forward pass at compile-time shapes, weights loaded once.
//! - [`input`]: one object's masked input, straight from a camera frame.
//! - [`explain`]: moving segments, committed symbols, plan steps, online; [`symbols`]:
//!   K's decision; [`essence`]: the steps all demonstrations share.
//! - [`perception`]: one perception cycle, frame to explanation, without allocation.
//!
//! - [`attempt`]: a task request's attempts: place, release, judge, regrasp (where
//!   [`locate`] finds the target from depth).
//! - [`control`]: the 1 kHz control cycle (QP IK step + Ruckig), fail-safe hold.
//! - [`node`]: the perception and control halves with their watchdogs; [`driver`]:
//!   their cycles over iceoryx2 ([`ipc`]) in lockstep or real time; [`config`]: the
//!   TOML configuration; [`rt`], [`clock`]: real-time hygiene and the monotonic clock.
//! - [`pool`]: the global allocator that makes the steady state allocation-free.

pub mod attempt;
pub mod clock;
pub mod config;
pub mod control;
pub mod driver;
pub mod ipc;
pub mod node;
pub mod pool;
pub mod rt;

pub use runtime_core::{essence, explain, input, kernels, locate, model, perception, symbols};
