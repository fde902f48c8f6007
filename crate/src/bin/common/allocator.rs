//! The two binaries' allocator setting, shared (`#[path]`-included by `popup` and
//! `popup-bench`): mimalloc never gives freed memory back to the system (crate/Cargo.toml says
//! why). The binaries are native; clippy also builds them for wasm32, where this does nothing.

/// mimalloc's option `purge_delay` (its index in `mi_option_t`, mimalloc.h of the version in
/// Cargo.lock: the same in mimalloc 2 and 3; `libmimalloc-sys` has no constant for it, so
/// check it when that crate is upgraded).
#[cfg(not(target_arch = "wasm32"))]
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// Tells the allocator never to give freed memory back. Call it first thing in `main`.
#[allow(unsafe_code)]
pub fn keep_freed_memory() {
    // SAFETY: called first thing in main, before any other thread exists (the option setter
    // is not thread-safe); -1 is a documented value of the option.
    #[cfg(not(target_arch = "wasm32"))]
    unsafe {
        libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, -1);
    }
}
