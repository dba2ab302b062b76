//! The robot-PC runtime (issues "Runtime core" and "Closed loop"): fixed-shape kernels,
//! movement detection, symbols, task essence, pose regression and the control cycle.
//! Not built yet; this crate only reserves its place in the workspace.
