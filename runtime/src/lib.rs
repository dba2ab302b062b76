//! The robot-PC runtime's library core.
//!
//! - [`kernels`]: 3x3 stride-2 convolution + ReLU and dense layers, portable and
//!   AVX2 / AVX-512 (chosen at run time).
//! - [`model`]: the forward pass at compile-time shapes, weights loaded once.
//! - [`input`]: one object's masked input, straight from a camera frame.
//! - [`explain`]: moving segments, committed symbols, plan steps, online (K's decision is
//!   the artifact's `GroupGaussians::decide`); [`essence`]: the steps all demonstrations share.
//! - [`perception`]: one perception cycle, frame to explanation, without allocation.
//!
//! - [`attempt`]: a task request's attempts: place, release, judge, regrasp (where
//!   [`locate`] finds the target from depth).
//! - [`control`]: the 1 kHz control step (QP IK step + Ruckig), fail-safe hold.
//! - [`perception_half`] and [`control_half`]: the two halves, each with one `process`
//!   cycle, joined by a [`handoff`]; the control half's [`watchdog`].
//! - [`driver`]: the two schedules (lockstep, real time) that run the halves over
//!   iceoryx2 ([`ipc`]); [`ticker`]: absolute deadlines; [`timings`]: what a run
//!   measured; [`config`]: the TOML configuration; [`realtime_setup`], [`clock`]:
//!   real-time hygiene and the monotonic clock.
//! - [`pool`]: the global allocator that makes the steady state allocation-free.

pub mod attempt;
pub mod clock;
pub mod config;
pub mod control;
pub mod control_half;
pub mod driver;
pub mod handoff;
pub mod ipc;
pub mod perception_half;
pub mod pool;
pub mod realtime_setup;
pub mod ticker;
pub mod timings;
pub mod watchdog;

pub use runtime_core::{essence, explain, input, kernels, locate, model, perception};
