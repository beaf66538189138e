//! A counting global allocator for the allocation tests: every `alloc` and `realloc` bumps one process-wide
//! counter (frees are not counted). A test crate installs it with its own
//! `#[global_allocator] static GLOBAL: Counting = Counting;` (a global allocator is per crate, and each
//! integration test is its own crate) and compares `allocations()` before and after a hot path.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Forwards to `System` and counts the calls that obtain memory.
pub struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// This thread's share of `ALLOCATIONS` (const-initialised: reading it never allocates).
    static THREAD_ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Number of `alloc` + `realloc` calls made by the calling thread (not the test harness's or other
/// tests' threads).
pub fn thread_allocations() -> usize {
    THREAD_ALLOCATIONS.with(|c| c.get())
}

fn count() {
    ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    // try_with: the thread-local may be gone while a thread exits
    let _ = THREAD_ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

/// Number of `alloc` + `realloc` calls since the process started (all threads).
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::SeqCst)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
}
