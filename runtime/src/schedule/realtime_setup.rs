//! Real-time hygiene, applied where the OS allows it and reported where it does not:
//! locked memory (`mlockall`, so the cycle never page-faults), SCHED_FIFO priority and
//! CPU affinity per thread. Each call returns what it did or why not; the caller prints
//! the warnings (an unprivileged process still runs, just without the guarantees).

/// What one hygiene step did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Applied {
    /// Done.
    Done(String),
    /// Not asked for in the configuration.
    Skipped,
    /// Asked for but refused by the OS: the process runs without it.
    Refused(String),
}

impl Applied {
    /// A line for the start-up log, `None` when skipped.
    pub fn line(&self) -> Option<String> {
        match self {
            Applied::Done(s) => Some(format!("real-time: {s}")),
            Applied::Skipped => None,
            Applied::Refused(s) => Some(format!("warning: real-time: {s}")),
        }
    }

    /// Writes the outcome to the log (start-up only: it allocates): done at info,
    /// refused as a warning; `what` names the thread or process.
    pub fn log(&self, what: &str) {
        match self {
            Applied::Done(s) => tracing::info!(what, "real-time: {s}"),
            Applied::Skipped => {}
            Applied::Refused(s) => tracing::warn!(what, "real-time setting refused, running without it: {s}"),
        }
    }
}

fn os_error() -> String {
    std::io::Error::last_os_error().to_string()
}

/// Locks all current and future pages of the process in memory.
pub fn lock_memory(wanted: bool) -> Applied {
    if !wanted {
        return Applied::Skipped;
    }
    // SAFETY: mlockall takes flags only and has no memory-safety preconditions.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        Applied::Done("memory locked (mlockall)".into())
    } else {
        Applied::Refused(format!("mlockall refused ({}); page faults may delay cycles", os_error()))
    }
}

/// Gives the calling thread SCHED_FIFO at `priority` (1..=99); 0 leaves it alone.
pub fn set_fifo(thread: &str, priority: i32) -> Applied {
    if priority == 0 {
        return Applied::Skipped;
    }
    let param = libc::sched_param { sched_priority: priority };
    // SAFETY: `param` is a valid sched_param; pid 0 is the calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
        Applied::Done(format!("{thread} thread at SCHED_FIFO {priority}"))
    } else {
        Applied::Refused(format!("SCHED_FIFO {priority} for the {thread} thread refused ({})", os_error()))
    }
}

/// Pins the calling thread to `cpu`; -1 leaves it free.
pub fn pin(thread: &str, cpu: i32) -> Applied {
    if cpu < 0 {
        return Applied::Skipped;
    }
    if cpu as usize >= libc::CPU_SETSIZE as usize {
        return Applied::Refused(format!("CPU {cpu} is beyond the {} a CPU set holds", libc::CPU_SETSIZE));
    }
    // SAFETY: an all-zero cpu_set_t is the empty set; CPU_SET writes inside it.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    // SAFETY: as above; the index is below CPU_SETSIZE (checked above).
    unsafe { libc::CPU_SET(cpu as usize, &mut set) };
    // SAFETY: `set` is a valid cpu_set_t of the size passed; pid 0 is the calling thread.
    if unsafe { libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) } == 0 {
        Applied::Done(format!("{thread} thread pinned to CPU {cpu}"))
    } else {
        Applied::Refused(format!("pinning the {thread} thread to CPU {cpu} refused ({})", os_error()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skipped_when_not_asked_and_a_clear_answer_when_asked() {
        assert_eq!(lock_memory(false), Applied::Skipped);
        assert_eq!(set_fifo("control", 0), Applied::Skipped);
        assert_eq!(pin("control", -1), Applied::Skipped);
        // Pinning to the CPU the thread runs on is allowed to any process; a CPU that
        // does not exist is not.
        std::thread::spawn(|| {
            // SAFETY: sched_getcpu has no preconditions.
            let here = unsafe { libc::sched_getcpu() };
            assert!(matches!(pin("test", here), Applied::Done(_)));
            assert!(matches!(pin("test", 1023), Applied::Refused(_)));
            assert!(matches!(pin("test", 4095), Applied::Refused(_)));
        })
        .join()
        .unwrap();
    }
}
