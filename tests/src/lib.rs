//! The testkit: what the crates' tests and benches share. It depends on no product
//! crate, so any of them can take it as a dev-dependency (as `testkit`).
//!
//! - [`CountingAllocator`]: the one allocation probe (a global allocator that counts
//!   allocations and frees while switched on).
//! - [`TempDir`]: a fresh directory per test, removed when dropped.
//! - [`reference_dir`]: `../shared/reference/...` beside the repository, with the skip
//!   rule for a user's clone (CI turns the skip into a failure).
//! - [`crate_sources`]: every crate's `src/` in the workspace, for the tests that read
//!   the sources (import loops, function length).
//! - [`conv3x3_s2_relu_f64`]: the encoder's convolution written plainly in f64, the
//!   oracle the kernels and the model forward are checked against.
//!
//! ```
//! let dir = tests::TempDir::new("doc");
//! std::fs::write(dir.path().join("x"), b"1").unwrap();
//! assert!(dir.path().join("x").is_file());
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicIsize, AtomicU64, AtomicUsize, Ordering};

/// A global allocator that forwards to the system's and counts, while on, every
/// allocation (a `realloc` counts as one) and every free.
///
/// ```text
/// #[global_allocator]
/// static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();
/// PROBE.start();
/// // ... the code that must not allocate ...
/// assert_eq!(PROBE.stop(), (0, 0));
/// ```
#[derive(Debug)]
pub struct CountingAllocator {
    on: AtomicBool,
    allocs: AtomicUsize,
    frees: AtomicUsize,
    /// Bytes allocated and not freed, counted always (on or off).
    live: AtomicIsize,
}

impl CountingAllocator {
    /// Off, at zero.
    pub const fn new() -> CountingAllocator {
        CountingAllocator {
            on: AtomicBool::new(false),
            allocs: AtomicUsize::new(0),
            frees: AtomicUsize::new(0),
            live: AtomicIsize::new(0),
        }
    }

    /// Zeroes the counts and starts counting.
    pub fn start(&self) {
        self.allocs.store(0, Ordering::Relaxed);
        self.frees.store(0, Ordering::Relaxed);
        self.on.store(true, Ordering::Relaxed);
    }

    /// Stops counting; returns (allocations, frees) since [`CountingAllocator::start`].
    pub fn stop(&self) -> (usize, usize) {
        self.on.store(false, Ordering::Relaxed);
        self.counts()
    }

    /// Bytes live on the heap through this allocator (a leak keeps it growing).
    pub fn live_bytes(&self) -> isize {
        self.live.load(Ordering::Relaxed)
    }

    /// (allocations, frees) so far.
    pub fn counts(&self) -> (usize, usize) {
        (self.allocs.load(Ordering::Relaxed), self.frees.load(Ordering::Relaxed))
    }

    fn count(&self, n: &AtomicUsize) {
        if self.on.load(Ordering::Relaxed) {
            n.fetch_add(1, Ordering::Relaxed);
        }
    }
}

impl Default for CountingAllocator {
    fn default() -> Self {
        CountingAllocator::new()
    }
}

// SAFETY: forwards every call to the system allocator unchanged; the counters are
// relaxed atomics and change nothing about the memory handed out.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        self.count(&self.allocs);
        self.live.fetch_add(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        self.count(&self.frees);
        self.live.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        self.count(&self.allocs);
        self.live.fetch_add(new_size as isize - layout.size() as isize, Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// A directory of its own under the system's temp dir, removed (with what is in it)
/// when dropped.
#[derive(Debug)]
pub struct TempDir(PathBuf);

impl TempDir {
    /// `xnr-<name>-<pid>-<n>`, created empty.
    pub fn new(name: &str) -> TempDir {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("xnr-{name}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("creating {}: {e}", dir.display()));
        TempDir(dir)
    }

    /// The directory, kept after this is gone (for data a whole test binary shares).
    pub fn keep(self) -> PathBuf {
        let dir = self.0.clone();
        std::mem::forget(self);
        dir
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for TempDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Every crate's `src/` under `root` (nested crates included; `target`, `fuzz` and
/// hidden folders left out), sorted: what the source-reading tests walk.
pub fn crate_sources(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if p.is_dir() && !name.starts_with('.') && name != "target" && name != "fuzz" && name != "src" {
                stack.push(p);
            } else if name == "Cargo.toml" && dir.join("src").is_dir() {
                out.push(dir.join("src"));
            }
        }
    }
    out.sort();
    out
}

/// `shared/reference/<sub>` beside the repository when `probe` exists in it; `None`
/// (with a message) in a user's clone that lacks it. CI sets `XNR_REQUIRE_REFERENCE`,
/// which turns the skip into a failure.
pub fn reference_dir(sub: &str, probe: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/reference").join(sub);
    if dir.join(probe).is_file() {
        return Some(dir);
    }
    if std::env::var_os("XNR_REQUIRE_REFERENCE").is_some() {
        panic!("reference data missing at {} and XNR_REQUIRE_REFERENCE is set", dir.display());
    }
    eprintln!("skipping: no reference data at {} (a user's clone has no ../shared)", dir.display());
    None
}

/// `n` floats in [-1, 1) from a linear congruential generator seeded with `seed`: the
/// kernels' tests' operands (the same sequence everywhere, no dependency).
pub fn rand_vec(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        })
        .collect()
}

/// `relu(conv(x))` for a 3x3, stride-2, pad-1 convolution, in f64 and in the plainest
/// loop order, as the oracle for the runtime's kernels. `input(c, y, x)` reads the
/// `ci x side x side` input, `weight(o, c, ky, kx)` and `bias(o)` the parameters in the
/// artifact's order; the result is CHW, `co x os x os` with `os = ceil(side / 2)`.
pub fn conv3x3_s2_relu_f64(
    side: usize,
    (ci, co): (usize, usize),
    input: impl Fn(usize, usize, usize) -> f64,
    weight: impl Fn(usize, usize, usize, usize) -> f64,
    bias: impl Fn(usize) -> f64,
) -> Vec<f64> {
    let os = side.div_ceil(2);
    let mut y = vec![0.0f64; co * os * os];
    for o in 0..co {
        for oy in 0..os {
            for ox in 0..os {
                let mut s = bias(o);
                for c in 0..ci {
                    for ky in 0..3 {
                        for kx in 0..3 {
                            let (iy, ix) = ((2 * oy + ky) as isize - 1, (2 * ox + kx) as isize - 1);
                            if iy < 0 || ix < 0 || iy >= side as isize || ix >= side as isize {
                                continue;
                            }
                            s += input(c, iy as usize, ix as usize) * weight(o, c, ky, kx);
                        }
                    }
                }
                y[(o * os + oy) * os + ox] = s.max(0.0);
            }
        }
    }
    y
}
