//! A global allocator for the robot process: until [`PoolAllocator::arm`] it forwards
//! to the system allocator; after it, every request is served from a pool reserved in
//! the binary's zeroed data segment, in constant time (power-of-two size classes, one
//! free list each, blocks carved once from the pool and recycled), and the system
//! allocator is never called again, except for a request the pool cannot serve, which
//! is counted so a test can fail on it.
//!
//! Why: the dependencies allocate per call on the cycle (clarabel's `solve()` builds a
//! timer map; iceoryx2's `loan_uninit` an `Rc` per message). Those allocations are
//! small and short-lived; served from the pool they cost a few atomic operations and
//! never page-fault or take the system allocator's locks.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::UnsafeCell;
use std::ptr::null_mut;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Smallest block: 16 bytes (class 0).
const MIN_SHIFT: usize = 4;
/// Size classes: 16 B .. 64 KiB.
const CLASSES: usize = 13;
/// Largest alignment the pool serves.
const MAX_ALIGN: usize = 4096;

/// The allocator; `BYTES` is the pool size.
pub struct PoolAllocator<const BYTES: usize> {
    pool: UnsafeCell<[u8; BYTES]>,
    /// Bytes of the pool handed out to blocks so far.
    carved: AtomicUsize,
    /// Free list heads, one per class (a block's first word links to the next).
    free: [UnsafeCell<*mut u8>; CLASSES],
    lock: AtomicBool,
    armed: AtomicBool,
    system_calls: AtomicU64,
    pool_allocations: AtomicU64,
}

// SAFETY: every access to `pool` blocks and `free` happens under `lock` (a spin lock
// with acquire/release ordering), so the allocator may be shared between threads.
unsafe impl<const BYTES: usize> Sync for PoolAllocator<BYTES> {}

impl<const BYTES: usize> Default for PoolAllocator<BYTES> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const BYTES: usize> PoolAllocator<BYTES> {
    /// A disarmed allocator (forwarding to the system's).
    pub const fn new() -> Self {
        PoolAllocator {
            pool: UnsafeCell::new([0; BYTES]),
            carved: AtomicUsize::new(0),
            free: [const { UnsafeCell::new(null_mut()) }; CLASSES],
            lock: AtomicBool::new(false),
            armed: AtomicBool::new(false),
            system_calls: AtomicU64::new(0),
            pool_allocations: AtomicU64::new(0),
        }
    }

    /// From now on, serve every request from the pool (call once start-up is done).
    pub fn arm(&self) {
        self.system_calls.store(0, Ordering::SeqCst);
        self.pool_allocations.store(0, Ordering::SeqCst);
        self.armed.store(true, Ordering::SeqCst);
    }

    /// Zeroes the counters (end of start-up: what was allocated before arming has been
    /// freed or is kept for good).
    pub fn reset_counters(&self) {
        self.system_calls.store(0, Ordering::SeqCst);
        self.pool_allocations.store(0, Ordering::SeqCst);
    }

    /// Calls to the system allocator (allocations and frees) since [`Self::arm`].
    pub fn system_calls(&self) -> u64 {
        self.system_calls.load(Ordering::SeqCst)
    }

    /// Allocations served by the pool since [`Self::arm`].
    pub fn pool_allocations(&self) -> u64 {
        self.pool_allocations.load(Ordering::SeqCst)
    }

    /// Pool bytes carved into blocks so far.
    pub fn carved(&self) -> usize {
        self.carved.load(Ordering::SeqCst)
    }

    fn base(&self) -> *mut u8 {
        self.pool.get().cast::<u8>()
    }

    fn owns(&self, p: *mut u8) -> bool {
        let b = self.base() as usize;
        (b..b + BYTES).contains(&(p as usize))
    }

    fn class(layout: Layout) -> Option<usize> {
        let size = layout.size().max(layout.align()).max(1 << MIN_SHIFT);
        if layout.align() > MAX_ALIGN {
            return None;
        }
        let shift = size.next_power_of_two().trailing_zeros() as usize;
        (shift - MIN_SHIFT < CLASSES).then_some(shift - MIN_SHIFT)
    }

    fn locked<R>(&self, f: impl FnOnce() -> R) -> R {
        while self.lock.compare_exchange_weak(false, true, Ordering::Acquire, Ordering::Relaxed).is_err() {
            std::hint::spin_loop();
        }
        let r = f();
        self.lock.store(false, Ordering::Release);
        r
    }

    fn pool_alloc(&self, class: usize) -> *mut u8 {
        let size = 1usize << (class + MIN_SHIFT);
        self.locked(|| {
            // SAFETY: `free[class]` is only touched under the lock.
            let head = unsafe { &mut *self.free[class].get() };
            if !head.is_null() {
                let block = *head;
                // SAFETY: a free block holds the next block's address in its first word
                // (written by `pool_free`), and blocks are at least 16 bytes and aligned.
                *head = unsafe { block.cast::<*mut u8>().read() };
                return block;
            }
            let align = size.min(MAX_ALIGN);
            let start = self.carved.load(Ordering::Relaxed);
            let offset = (self.base() as usize + start).next_multiple_of(align) - self.base() as usize;
            if offset + size > BYTES {
                return null_mut();
            }
            self.carved.store(offset + size, Ordering::Relaxed);
            // SAFETY: offset + size <= BYTES, so the block lies inside the pool.
            unsafe { self.base().add(offset) }
        })
    }

    fn pool_free(&self, p: *mut u8, class: usize) {
        self.locked(|| {
            // SAFETY: under the lock; `p` is a block of this class no longer in use, at
            // least 16 bytes, so its first word can hold the link.
            unsafe {
                let head = &mut *self.free[class].get();
                p.cast::<*mut u8>().write(*head);
                *head = p;
            }
        })
    }
}

// SAFETY: blocks are disjoint pieces of the pool, at least `layout.size()` long and
// aligned to at least `layout.align()` (the class size is a power of two covering both,
// and blocks are aligned to it up to MAX_ALIGN, beyond which the pool declines); a
// pointer is freed to the allocator that made it (pool range or system).
unsafe impl<const BYTES: usize> GlobalAlloc for PoolAllocator<BYTES> {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if self.armed.load(Ordering::Relaxed)
            && let Some(class) = Self::class(layout)
        {
            let p = self.pool_alloc(class);
            if !p.is_null() {
                self.pool_allocations.fetch_add(1, Ordering::Relaxed);
                return p;
            }
        }
        if self.armed.load(Ordering::Relaxed) {
            self.system_calls.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        if self.owns(p) {
            let class = Self::class(layout).expect("a pool block has a class");
            self.pool_free(p, class);
            return;
        }
        if self.armed.load(Ordering::Relaxed) {
            self.system_calls.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: `p` came from the system allocator with this layout.
        unsafe { System.dealloc(p, layout) }
    }
}
