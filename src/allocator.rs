//! The process's allocator policy: keep freed memory for reuse, and back large blocks with
//! transparent huge pages.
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

/// Blocks of at least this size are advised to the kernel as huge-page candidates (numpy's
/// threshold for the same advice, 4 MiB: below it a 2 MiB page would be mostly waste).
pub const HUGE_PAGE_MIN_BYTES: usize = 4 << 20;

/// The x86-64 and aarch64 transparent huge page: 2 MiB.
const HUGE_PAGE_BYTES: usize = 2 << 20;

/// The system allocator, with `madvise(MADV_HUGEPAGE)` on the whole 2 MiB pages inside every
/// block of [`HUGE_PAGE_MIN_BYTES`] or more (Linux; elsewhere exactly the system allocator).
///
/// Where the kernel's transparent huge pages are in `madvise` mode (Debian's default), only
/// advised memory gets them. The dense eigen-solves stream their matrix once per column (the
/// Hessenberg and tridiagonal reductions' matrix–vector products), and 4 KiB pages put a TLB
/// miss on every 512 numbers of a column; numpy gives its arrays, and so scipy's LAPACK, the
/// same advice. Measured (A/B of two builds, run alternately twice, one thread): faer's
/// general eigenvalues took 2.58 and 2.54 s instead of 2.73 and 2.65 s at n = 2000, 19.9 and
/// 18.7 s instead of 20.9 and 20.5 s at n = 4000; the solver's rings and fluid scenes ran
/// 2–3 % and 5–10 % faster (two threads). The advice is only advice: where huge pages are off or none are free, the
/// kernel falls back to small pages and nothing else changes.
pub struct HugePages;

/// MEASURING ONLY: cleared by `main` when SPHSTAB_ALLOC=system.
pub static ADVISE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Advises the whole huge pages inside `[ptr, ptr + size)` when the block is large enough.
fn advise(ptr: *mut u8, size: usize) {
    #[cfg(target_os = "linux")]
    if size >= HUGE_PAGE_MIN_BYTES
        && !ptr.is_null()
        && ADVISE.load(std::sync::atomic::Ordering::Relaxed)
    {
        let start = (ptr as usize).next_multiple_of(HUGE_PAGE_BYTES);
        let end = (ptr as usize + size) / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
        if end > start {
            // SAFETY: the range lies inside a block this allocator just returned; MADV_HUGEPAGE
            // changes only how the kernel backs those pages, never their contents. A refusal
            // (huge pages compiled out) leaves small pages, so the result is not needed.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, size);
}

// SAFETY: every block comes from and returns to `System` with the caller's layout; `advise`
// neither moves nor writes memory.
unsafe impl std::alloc::GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's guarantees.
        let ptr = unsafe { std::alloc::System.alloc(layout) };
        advise(ptr, layout.size());
        ptr
    }

    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's guarantees.
        let ptr = unsafe { std::alloc::System.alloc_zeroed(layout) };
        advise(ptr, layout.size());
        ptr
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: `ptr` came from `System` with this layout.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `ptr` came from `System` with this layout; the caller's guarantees hold.
        let ptr = unsafe { std::alloc::System.realloc(ptr, layout, new_size) };
        advise(ptr, new_size);
        ptr
    }
}
