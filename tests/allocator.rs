//! The binary's allocator advises huge pages for large blocks, also after they grow, and keeps
//! their contents (`sphstab::allocator::HugePages`, installed here as in `main.rs`).

use sphstab::allocator::{HUGE_PAGE_MIN_BYTES, HugePages};

#[global_allocator]
static ALLOCATOR: HugePages = HugePages;

/// The `VmFlags` of the mapping holding `address`, from /proc/self/smaps (None off Linux).
fn vm_flags(address: usize) -> Option<Vec<String>> {
    let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
    let mut inside = false;
    for line in smaps.lines() {
        let first = line.split_whitespace().next().unwrap_or("");
        if let Some((lo, hi)) = first.split_once('-')
            && let (Ok(lo), Ok(hi)) = (usize::from_str_radix(lo, 16), usize::from_str_radix(hi, 16))
        {
            inside = (lo..hi).contains(&address);
        } else if inside && let Some(flags) = line.strip_prefix("VmFlags:") {
            return Some(flags.split_whitespace().map(str::to_owned).collect());
        }
    }
    None
}

/// Asserts that the mapping holding `address` carries MADV_HUGEPAGE (`hg` in its VmFlags).
fn assert_advised(address: usize, what: &str) {
    let flags = vm_flags(address).expect("the block's mapping is in /proc/self/smaps");
    assert!(
        flags.iter().any(|f| f == "hg"),
        "no MADV_HUGEPAGE on {what}: {flags:?}"
    );
}

/// Whether this kernel has transparent huge pages at all (the advice is refused otherwise).
fn kernel_has_huge_pages() -> bool {
    std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled")
        .is_ok_and(|s| !s.contains("[never]"))
}

#[test]
fn a_large_block_is_advised_for_huge_pages_and_keeps_its_contents() {
    if !kernel_has_huge_pages() {
        eprintln!("no transparent huge pages on this kernel: nothing to check");
        return;
    }
    // 64 MiB: whole 2 MiB pages lie inside wherever the block starts.
    let mut block = vec![0u8; 64 << 20];
    for (i, b) in block.iter_mut().enumerate().step_by(4096) {
        *b = (i / 4096) as u8;
    }
    assert_advised(block.as_ptr() as usize + block.len() / 2, "the block");
    assert!(
        block
            .iter()
            .enumerate()
            .step_by(4096)
            .all(|(i, &b)| b == (i / 4096) as u8)
    );
}

#[test]
fn a_block_grown_past_the_threshold_is_advised_and_keeps_its_contents() {
    if !kernel_has_huge_pages() {
        eprintln!("no transparent huge pages on this kernel: nothing to check");
        return;
    }
    // Grown by doubling from 1 KiB through `realloc` to 8 × the threshold.
    let mut grown: Vec<u64> = Vec::with_capacity(128);
    let count = 8 * HUGE_PAGE_MIN_BYTES / 8;
    for i in 0..count as u64 {
        grown.push(i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    }
    assert_advised(grown.as_ptr() as usize + grown.len() * 4, "the grown block");
    assert!(
        grown
            .iter()
            .enumerate()
            .all(|(i, &x)| x == (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    );
}
