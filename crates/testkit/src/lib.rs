//! What oaca's tests share.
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
