//! A counting global allocator for "nothing allocates on the 1 kHz path" tests.
//!
//! Counts, per thread, the allocations (alloc, alloc_zeroed, realloc) made while that thread has
//! counting switched on, so the test harness's other threads do not disturb the count. A test binary
//! installs it with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: coop_test_support::alloc::Counting = coop_test_support::alloc::Counting;
//! ```
//!
//! and measures with [`allocations`]; [`assert_counts`] checks that the allocator is installed.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The counting allocator (forwards to [`System`]).
pub struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: thread-local storage may already be gone while a thread exits.
    if COUNTING.try_with(|c| c.get()).unwrap_or(false) {
        let _ = ALLOCS.try_with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

/// Allocations made by `f` on this thread, and its result.
pub fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    COUNTING.with(|c| c.set(true));
    let before = ALLOCS.with(|a| a.get());
    let r = f();
    let n = ALLOCS.with(|a| a.get()) - before;
    COUNTING.with(|c| c.set(false));
    (n, r)
}

/// Panics unless [`Counting`] is the global allocator of this binary (a Vec allocation is counted).
pub fn assert_counts() {
    let (n, v) = allocations(|| std::hint::black_box(vec![1u8; 100]));
    assert!(
        n >= 1,
        "a Vec allocation was not counted: install coop_test_support::alloc::Counting as #[global_allocator]"
    );
    drop(v);
}
