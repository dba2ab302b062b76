//! The runtime's core: what the robot computes from a camera frame, without the process
//! around it (no IPC, no OS real-time calls, no clock, no configuration file), so the
//! trainer evaluates exactly the code the robot runs and builds wherever it builds.
//!
//! | concept | where |
//! |---|---|
//! | 3x3 stride-2 convolution + ReLU, dense layers (portable, AVX2, AVX-512; chosen at run time) | [`kernels`] |
//! | one object's masked input, straight from a camera frame | [`input`] |
//! | encoder `z`, operator `c`, movement test, pose regressor at compile-time shapes | [`model`] |
//! | K's decision: a label or unknown from `c` | `shared::artifact::GroupGaussians::decide` |
//! | moving segments, committed symbols, plan steps, online | [`explain`] |
//! | the steps all demonstrations share | [`essence`] |
//! | one perception cycle, frame to explanation and goal pose, without allocation | [`perception`] |
//! | where an object is, from depth | [`locate`] |

pub mod essence;
pub mod explain;
pub mod input;
pub mod kernels;
pub mod locate;
pub mod model;
pub mod perception;
