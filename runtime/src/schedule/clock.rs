//! The system-wide monotonic clock (`CLOCK_MONOTONIC`, comparable between processes on
//! one machine, which `std::time::Instant` does not promise) and an absolute-deadline
//! sleep, so a periodic cycle does not drift by its own run time.

/// Nanoseconds of `CLOCK_MONOTONIC`.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until `deadline_ns` of `CLOCK_MONOTONIC` (returns at once if it has passed).
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    // An interrupted sleep (EINTR) is resumed to the same absolute deadline.
    // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
    while unsafe { libc::clock_nanosleep(libc::CLOCK_MONOTONIC, libc::TIMER_ABSTIME, &ts, std::ptr::null_mut()) }
        == libc::EINTR
    {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_advances_and_sleep_reaches_its_deadline() {
        let t0 = monotonic_ns();
        sleep_until(t0 + 2_000_000);
        let t1 = monotonic_ns();
        assert!(t1 >= t0 + 2_000_000, "{t0} -> {t1}");
        sleep_until(t0); // passed: returns at once
    }
}
