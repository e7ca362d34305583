//! The process's allocator policy: keep freed memory for reuse.
//!
//! glibc's malloc hands blocks of 128 KiB and more to the kernel on `free` (they are mmapped
//! below the mmap threshold's dynamic maximum, and rayon's worker threads allocate from arenas
//! that are trimmed with `madvise`). A solver step allocates and frees about 12 MB of
//! per-particle buffers (sums, rates, stress tensors), so every step faulted those pages in and
//! zeroed them anew: 200 steps of the rings scene on one thread took 114 000 page faults and
//! 3.24 s of CPU, against 20 000 and 2.75 s with the thresholds below (`perf stat`, one run
//! each). Freed memory is kept up to 1 GiB before the heap is trimmed; single blocks above
//! 32 MiB (glibc's largest mmap threshold: the dense eigen-solves' matrices) still go back to
//! the kernel at once.

/// Raises glibc's mmap threshold to 32 MiB and its trim threshold to 1 GiB (`mallopt`); does
/// nothing on other platforms. Call it first thing in `main`, before any thread starts.
pub fn retain_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes two tuning parameters of the allocator; it is called before
    // any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
    }
}
