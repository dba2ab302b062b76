//! A global allocator for the robot process: until [`PoolAllocator::arm`] it forwards
//! to the system allocator; after it, every request is served from a pool reserved in
//! the binary's zeroed data segment (power-of-two size classes 16 B .. 64 KiB, one free
//! list each, blocks carved once from the pool and recycled), and the system allocator
//! is never called again, except for a request the pool cannot serve (larger than
//! 64 KiB, aligned beyond 8 KiB, or the pool exhausted), which is counted:
//! [`PoolAllocator::system_calls`] is the health figure the status message carries.
//!
//! Lock-free, so the real-time threads share no lock: each free list is a Treiber
//! stack whose head packs a block's offset with a tag that every change increments
//! (a pop that read a head some other thread changed in between fails its
//! compare-and-swap instead of linking a block twice, the ABA case), and carving is a
//! compare-and-swap on the carved length. A thread preempted in the middle of either
//! holds nothing another thread waits on; the others retry at most once per change
//! they lose to. Nothing here can unwind: a free of a pool pointer with no size class
//! aborts the process (unwinding out of a global allocator is undefined behaviour).
//!
//! Why a pool: the dependencies allocate per call on the cycle (clarabel's `solve()`
//! builds a timer map; iceoryx2's `loan_uninit` an `Rc` per message). Those
//! allocations are small and short-lived; served from the pool they cost a few atomic
//! operations and never page-fault or take the system allocator's locks.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::UnsafeCell;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};

/// What the status message reports of the process's pool: the allocator is the
/// binary's (`#[global_allocator]`), so the binary registers it ([`report_pool`]).
pub trait PoolHealth: Sync {
    /// System-allocator calls since the pool was armed (or its counters reset).
    fn system_calls(&self) -> u64;
    /// Pool bytes carved into blocks.
    fn carved(&self) -> usize;
}

static HEALTH: OnceLock<&'static dyn PoolHealth> = OnceLock::new();

thread_local! {
    // Const-initialised and without `Drop`: reading it never allocates, so the
    // allocator itself may.
    static OFF_CYCLE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Marks the calling thread as off the cycles (the recording's writer, the live
/// view's server): from now on its allocations go to the system allocator and are
/// not counted, since neither its timing nor its memory is the cycles'. A cycle
/// thread must never call it.
pub fn off_cycle() {
    OFF_CYCLE.with(|c| c.set(true));
}

fn is_off_cycle() -> bool {
    OFF_CYCLE.try_with(std::cell::Cell::get).unwrap_or(false)
}

/// Registers the process's pool, so the status carries its health (first call wins).
pub fn report_pool(pool: &'static dyn PoolHealth) {
    let _ = HEALTH.set(pool);
}

/// The registered pool's system-allocator calls and carved bytes.
pub(crate) fn pool_health() -> Option<(u64, usize)> {
    HEALTH.get().map(|p| (p.system_calls(), p.carved()))
}

/// The registered pool's reading as the control cycle takes it (system-allocator calls,
/// bytes carved); `None` when no pool is registered.
pub fn pool_reading() -> Option<(u64, u64)> {
    pool_health().map(|(calls, carved)| (calls, carved as u64))
}

/// Smallest block: 16 bytes (class 0).
const MIN_SHIFT: usize = 4;
/// Size classes: 16 B .. 64 KiB.
const CLASSES: usize = 13;
/// Largest alignment the pool serves.
const MAX_ALIGN: usize = 8192;

/// The allocator; `BYTES` is the pool size (below 4 GiB: blocks are named by a 32-bit
/// offset in the free lists).
#[repr(C, align(8192))]
pub struct PoolAllocator<const BYTES: usize> {
    pool: UnsafeCell<[u8; BYTES]>,
    /// Bytes of the pool handed out to blocks so far.
    carved: AtomicUsize,
    /// Free list heads, one per class: the low 32 bits are the first block's offset
    /// plus one (0: empty), the high 32 bits a tag bumped by every change.
    free: [AtomicU64; CLASSES],
    armed: AtomicBool,
    system_calls: AtomicU64,
    pool_allocations: AtomicU64,
}

// SAFETY: the pool's bytes are only reached through blocks, each owned by one caller
// between its allocation and its free; the free lists and the carved length are
// atomics; a free block's link word is accessed as an `AtomicU32`.
unsafe impl<const BYTES: usize> Sync for PoolAllocator<BYTES> {}

impl<const BYTES: usize> Default for PoolAllocator<BYTES> {
    fn default() -> Self {
        Self::new()
    }
}

/// The offset+1 and tag of a free-list head.
fn unpack(head: u64) -> (u32, u32) {
    (head as u32, (head >> 32) as u32)
}

fn pack(link: u32, tag: u32) -> u64 {
    u64::from(link) | (u64::from(tag) << 32)
}

impl<const BYTES: usize> PoolAllocator<BYTES> {
    /// A disarmed allocator (forwarding to the system's).
    pub const fn new() -> Self {
        assert!(BYTES < u32::MAX as usize, "the pool is named by 32-bit offsets");
        PoolAllocator {
            pool: UnsafeCell::new([0; BYTES]),
            carved: AtomicUsize::new(0),
            free: [const { AtomicU64::new(0) }; CLASSES],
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

    /// The link word of the block at `offset` (its first four bytes).
    fn link(&self, offset: usize) -> &AtomicU32 {
        // SAFETY: `offset` is a block's start inside the pool, blocks are at least 16
        // bytes and aligned to at least 16, so four aligned bytes lie there; while the
        // block is free nobody else writes it, and a stale read by a losing pop is
        // discarded by its failing compare-and-swap.
        unsafe { &*self.base().add(offset).cast::<AtomicU32>() }
    }

    fn pop(&self, class: usize) -> Option<*mut u8> {
        let head = &self.free[class];
        let mut h = head.load(Ordering::Acquire);
        loop {
            let (link, tag) = unpack(h);
            if link == 0 {
                return None;
            }
            let offset = link as usize - 1;
            let next = self.link(offset).load(Ordering::Relaxed);
            match head.compare_exchange_weak(h, pack(next, tag.wrapping_add(1)), Ordering::AcqRel, Ordering::Acquire) {
                // SAFETY: `offset` is a block inside the pool.
                Ok(_) => return Some(unsafe { self.base().add(offset) }),
                Err(now) => h = now,
            }
        }
    }

    fn push(&self, p: *mut u8, class: usize) {
        let offset = p as usize - self.base() as usize;
        let head = &self.free[class];
        let mut h = head.load(Ordering::Acquire);
        loop {
            let (link, tag) = unpack(h);
            self.link(offset).store(link, Ordering::Relaxed);
            match head.compare_exchange_weak(
                h,
                pack(offset as u32 + 1, tag.wrapping_add(1)),
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => return,
                Err(now) => h = now,
            }
        }
    }

    fn carve(&self, class: usize) -> *mut u8 {
        let size = 1usize << (class + MIN_SHIFT);
        let align = size.min(MAX_ALIGN);
        let base = self.base() as usize;
        let mut start = self.carved.load(Ordering::Relaxed);
        loop {
            let offset = (base + start).next_multiple_of(align) - base;
            if offset + size > BYTES {
                return std::ptr::null_mut();
            }
            match self.carved.compare_exchange_weak(start, offset + size, Ordering::AcqRel, Ordering::Relaxed) {
                // SAFETY: offset + size <= BYTES, so the block lies inside the pool.
                Ok(_) => return unsafe { self.base().add(offset) },
                Err(now) => start = now,
            }
        }
    }
}

impl<const BYTES: usize> PoolHealth for PoolAllocator<BYTES> {
    fn system_calls(&self) -> u64 {
        PoolAllocator::system_calls(self)
    }

    fn carved(&self) -> usize {
        PoolAllocator::carved(self)
    }
}

// SAFETY: blocks are disjoint pieces of the pool, at least `layout.size()` long and
// aligned to at least `layout.align()` (the class size is a power of two covering both,
// blocks are aligned to it up to MAX_ALIGN, and the pool itself is aligned to
// MAX_ALIGN; beyond it the pool declines); a pointer is freed to the allocator that
// made it (pool range or system).
unsafe impl<const BYTES: usize> GlobalAlloc for PoolAllocator<BYTES> {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let armed = self.armed.load(Ordering::Relaxed) && !is_off_cycle();
        if armed && let Some(class) = Self::class(layout) {
            let p = self.pop(class).unwrap_or_else(|| self.carve(class));
            if !p.is_null() {
                self.pool_allocations.fetch_add(1, Ordering::Relaxed);
                return p;
            }
        }
        if armed {
            self.system_calls.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        if self.owns(p) {
            match Self::class(layout) {
                Some(class) => self.push(p, class),
                // A pool block always has a class; anything else is memory corruption,
                // and a global allocator must not unwind.
                None => std::process::abort(),
            }
            return;
        }
        if self.armed.load(Ordering::Relaxed) && !is_off_cycle() {
            self.system_calls.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: `p` came from the system allocator with this layout.
        unsafe { System.dealloc(p, layout) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(size: usize, align: usize) -> Layout {
        Layout::from_size_align(size, align).unwrap()
    }

    #[test]
    fn every_size_class_is_served_aligned_and_recycled() {
        static POOL: PoolAllocator<{ 256 << 10 }> = PoolAllocator::new();
        let pool = &POOL;
        pool.arm();
        for class in 0..CLASSES {
            let size = 1usize << (class + MIN_SHIFT);
            let l = layout(size, 8);
            // SAFETY: a valid layout; the block is written within its size and freed once.
            unsafe {
                let p = pool.alloc(l);
                assert!(pool.owns(p), "class {class}");
                assert_eq!(p as usize % size.min(MAX_ALIGN), 0, "class {class}");
                p.write_bytes(0xAB, size);
                pool.dealloc(p, l);
                // The freed block is the next one of its class.
                let q = pool.alloc(l);
                assert_eq!(p, q, "class {class} recycles");
                pool.dealloc(q, l);
            }
        }
        assert_eq!(pool.system_calls(), 0);
    }

    #[test]
    fn alignment_up_to_8_kib_is_served_and_beyond_it_goes_to_the_system() {
        static POOL: PoolAllocator<{ 64 << 10 }> = PoolAllocator::new();
        let pool = &POOL;
        pool.arm();
        for align in [1, 8, 64, 4096, 8192] {
            let l = layout(24, align);
            // SAFETY: valid layouts, freed once.
            unsafe {
                let p = pool.alloc(l);
                assert!(pool.owns(p));
                assert_eq!(p as usize % align, 0, "align {align}");
                pool.dealloc(p, l);
            }
        }
        assert_eq!(pool.system_calls(), 0);
        let l = layout(24, 16384);
        // SAFETY: a valid layout, freed once.
        unsafe {
            let p = pool.alloc(l);
            assert!(!pool.owns(p) && !p.is_null());
            assert_eq!(p as usize % 16384, 0);
            pool.dealloc(p, l);
        }
        assert_eq!(pool.system_calls(), 2, "the alloc and the free are counted");
    }

    #[test]
    fn exhaustion_is_counted_not_silent() {
        static POOL: PoolAllocator<{ 64 << 10 }> = PoolAllocator::new();
        let pool = &POOL;
        pool.arm();
        let l = layout(16 << 10, 8);
        let mut held = Vec::new();
        // SAFETY: valid layouts; every block freed once below.
        unsafe {
            for _ in 0..5 {
                held.push(pool.alloc(l));
            }
            assert_eq!(held.iter().filter(|p| pool.owns(**p)).count(), 4, "64 KiB holds four 16 KiB blocks");
            assert_eq!(pool.system_calls(), 1);
            for p in held {
                pool.dealloc(p, l);
            }
        }
        assert_eq!(pool.system_calls(), 2);
    }

    #[test]
    fn realloc_across_classes_keeps_the_bytes() {
        static POOL: PoolAllocator<{ 64 << 10 }> = PoolAllocator::new();
        let pool = &POOL;
        pool.arm();
        let small = layout(40, 8);
        // SAFETY: valid layouts; realloc's result replaces the old pointer.
        unsafe {
            let p = pool.alloc(small);
            for i in 0..40 {
                p.add(i).write(i as u8);
            }
            let q = pool.realloc(p, small, 3000);
            assert!(pool.owns(q));
            assert!((0..40).all(|i| q.add(i).read() == i as u8));
            let big = layout(3000, 8);
            let r = pool.realloc(q, big, 20);
            assert!((0..20).all(|i| r.add(i).read() == i as u8));
            pool.dealloc(r, layout(20, 8));
        }
        assert_eq!(pool.system_calls(), 0);
    }
}
