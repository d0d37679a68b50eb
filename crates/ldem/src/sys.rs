//! The engine's calls into the operating system, the only unsafe code of the crate outside the
//! solver's views and SIMD kernels: handing freed memory back to it. No equation of the paper.

/// Hands the memory freed back to the operating system (after the build's transient arrays,
/// and after a process of a run over several frees the others' bars: `crate::parallel::held`): glibc
/// keeps freed blocks of its heap for later allocations, so that the resident memory would
/// stay at the build's peak, and `malloc_trim` returns their pages. Elsewhere the allocator's
/// own policy stands.
pub fn give_back_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only releases free memory of the allocator; it touches no live block.
    unsafe {
        libc::malloc_trim(0);
    }
}
