//! Fault injection for the fault campaign and its tests: switches a caller can flip
//! from another thread, read by the control cycle once per period. Without a campaign
//! nothing flips them, and reading one is a relaxed atomic swap.

use std::sync::atomic::{AtomicBool, Ordering};

/// Faults to inject into a running runtime.
#[derive(Debug, Default)]
pub struct FaultInjection {
    trajectory: AtomicBool,
    joint_port: AtomicBool,
}

impl FaultInjection {
    /// Nothing injected.
    pub const fn new() -> FaultInjection {
        FaultInjection { trajectory: AtomicBool::new(false), joint_port: AtomicBool::new(false) }
    }

    /// The next control cycle's Ruckig update fails, as an infeasible state would.
    pub fn trajectory_fault(&self) {
        self.trajectory.store(true, Ordering::Relaxed);
    }

    /// Whether a trajectory fault is pending (and clears it).
    pub(crate) fn take_trajectory(&self) -> bool {
        self.trajectory.swap(false, Ordering::Relaxed)
    }

    /// The joint-state subscriber fails before the next control cycle, as a receive
    /// error from iceoryx2 would.
    pub fn joint_port_fault(&self) {
        self.joint_port.store(true, Ordering::Relaxed);
    }

    /// Whether a joint-port fault is pending (and clears it).
    pub(crate) fn take_joint_port(&self) -> bool {
        self.joint_port.swap(false, Ordering::Relaxed)
    }
}
