//! What oaca's tests share.
//!
//! [`SMALL_EXPERIMENT`] is the small experiment that the config and CLI tests vary.
//!
//! [`Counting`] is a global allocator that counts the allocations of each thread. A test
//! binary installs it once,
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOCATOR: oaca_testkit::Counting = oaca_testkit::Counting;
//! ```
//!
//! and asserts that [`allocations`] does not move across the code under test. Counting per
//! thread keeps the test harness's own threads out of the count.

/// The small experiment's TOML: OACA on the two-link arm, half a second of the article's
/// circle, from inside the overshoot region.
pub const SMALL_EXPERIMENT: &str = include_str!("../small.toml");

/// The path of [`SMALL_EXPERIMENT`]'s file, for tests that hand the CLI a path.
pub const SMALL_EXPERIMENT_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/small.toml");

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting every allocation of the calling thread.
pub struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded to `System` unchanged; the count is a thread-local
// `Cell` that never allocates (`try_with` skips it while the thread is torn down).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The allocations the calling thread has made so far, under [`Counting`].
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// How many allocations `f` makes on this thread, with its result.
pub fn count<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let start = allocations();
    let value = f();
    (allocations() - start, value)
}
