//! A global allocator that counts the allocations and reallocations of each thread, shared by
//! the allocation tests: each test crate installs it with
//! `#[global_allocator] static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;`
//! and compares [`allocations`] before and after the calls under test.
//!
//! The count is per thread: the test harness's own threads (output capture, the runner) may
//! allocate while a test runs, and a process-wide count made those tests fail at random under
//! `cargo test --workspace`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting.
pub struct Counting;

thread_local! {
    // const-initialised: reading and writing it never allocates
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // during thread teardown the slot may be gone: nothing to count then
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations and reallocations made so far by the calling thread.
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}
