//! A counting global allocator, so that tests and `vfc bench` can prove that a
//! control cycle allocates nothing.
//!
//! One of the crate's two uses of `unsafe` (the other is the dense solver's
//! 256-bit kernels, `optimizer/dense/simd.rs`): implementing [`GlobalAlloc`] is an
//! unsafe trait by definition. Each method forwards unchanged to [`System`] and only
//! bumps a per-thread counter, so it adds no invariant of its own.
//!
//! ```
//! #[global_allocator]
//! static ALLOC: vfc::alloc_counter::CountingAllocator = vfc::alloc_counter::CountingAllocator;
//!
//! let before = vfc::alloc_counter::allocations();
//! let v = vec![1.0f64; 8];
//! assert_eq!(vfc::alloc_counter::allocations() - before, 1);
//! drop(v);
//! ```
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static COUNT: Cell<u64> = const { Cell::new(0) };
    static FREES: Cell<u64> = const { Cell::new(0) };
}

fn bump() {
    // `try_with` because the allocator also runs while thread-locals are torn down.
    let _ = COUNT.try_with(|c| c.set(c.get() + 1));
}

fn bump_frees() {
    let _ = FREES.try_with(|c| c.set(c.get() + 1));
}

/// Heap blocks freed so far by the current thread, when [`CountingAllocator`]
/// is the global allocator; always 0 otherwise. A free takes the allocator's
/// locks as an allocation does, so a control cycle should make none either.
pub fn deallocations() -> u64 {
    FREES.try_with(|c| c.get()).unwrap_or(0)
}

/// Heap allocations (including reallocations) made so far by the current thread,
/// when [`CountingAllocator`] is the global allocator; always 0 otherwise.
pub fn allocations() -> u64 {
    COUNT.try_with(|c| c.get()).unwrap_or(0)
}

/// The system allocator with a per-thread count of allocations.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAllocator;

// SAFETY: every method forwards its arguments unchanged to `System`, which upholds
// the `GlobalAlloc` contract; the counter touches no allocator state.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        bump_frees();
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}
