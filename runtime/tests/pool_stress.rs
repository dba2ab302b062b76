//! The pool allocator under contention: two threads pinned to one core (so each is
//! preempted in the middle of its allocator calls, the case a lock would turn into a
//! stall), allocating blocks of every size class, handing them to each other through
//! shared slots and freeing what the other allocated. Every block holds its size in
//! every word; a block handed out twice, or freed into the wrong class, breaks that.
//! This shows the pool correct under preemption; a locked pool would pass it too, so it
//! does not show the pool lock-free (that is `pool.rs`'s compare-and-swap design:
//! no thread ever waits on another's progress).

use std::alloc::{GlobalAlloc, Layout};
use std::sync::atomic::{AtomicPtr, Ordering};

use runtime::PoolAllocator;

static POOL: PoolAllocator<{ 4 << 20 }> = PoolAllocator::new();
const SLOTS: usize = 64;
static SLOT: [AtomicPtr<u8>; SLOTS] = [const { AtomicPtr::new(std::ptr::null_mut()) }; SLOTS];
const OPS: usize = 200_000;

fn layout(size: usize) -> Layout {
    Layout::from_size_align(size, 8).unwrap()
}

/// Checks a block's pattern (its size in every word) and frees it.
fn check_and_free(p: *mut u8) {
    // SAFETY: `p` is a live block from `worker`, 8-aligned, whose first word is its size.
    let size = unsafe { p.cast::<u64>().read() } as usize;
    assert!(size.is_power_of_two() && (16..=65536).contains(&size), "block {p:?}: size word {size}");
    for w in 0..size / 8 {
        // SAFETY: inside the block, written by `worker`.
        let v = unsafe { p.cast::<u64>().add(w).read() };
        assert_eq!(v, size as u64, "block {p:?} of {size} bytes was changed at word {w}");
    }
    // SAFETY: allocated from POOL with this layout, freed once (taken out of its slot).
    unsafe { POOL.dealloc(p, layout(size)) };
}

fn worker(seed: u64) {
    let pinned = runtime::pin("stress", 0);
    assert!(!matches!(pinned, runtime::Applied::Refused(_)), "{:?}", pinned.line());
    let mut rng = shared::SplitMix64::new(seed);
    for _ in 0..OPS {
        let size = 16usize << (rng.next_u64() % 13);
        // SAFETY: a valid layout; the block is filled within its size.
        let p = unsafe { POOL.alloc(layout(size)) };
        assert!(!p.is_null());
        for w in 0..size / 8 {
            // SAFETY: inside the block just allocated.
            unsafe { p.cast::<u64>().add(w).write(size as u64) };
        }
        // Into a random slot; what was there (often the other thread's) is freed here.
        let old = SLOT[(rng.next_u64() % SLOTS as u64) as usize].swap(p, Ordering::AcqRel);
        if !old.is_null() {
            check_and_free(old);
        }
    }
}

#[test]
fn two_threads_preempting_each_other_on_one_core_keep_every_block_intact() {
    POOL.arm();
    let a = std::thread::spawn(|| worker(1));
    let b = std::thread::spawn(|| worker(2));
    a.join().unwrap();
    b.join().unwrap();
    for s in &SLOT {
        let p = s.swap(std::ptr::null_mut(), Ordering::AcqRel);
        if !p.is_null() {
            check_and_free(p);
        }
    }
    assert_eq!(POOL.system_calls(), 0, "every request served by the pool");
    assert_eq!(POOL.pool_allocations(), 2 * OPS as u64);
}
