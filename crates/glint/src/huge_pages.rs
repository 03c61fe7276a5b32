//! The allocator of glint's programs: the system's, which on Linux also asks for
//! transparent huge pages (`madvise(MADV_HUGEPAGE)`) for every block of 2 MiB or more,
//! before anything touches it.
//!
//! Why: a build's fresh memory (the tree's nodes, the triangle packets, the builder's
//! lists) is first touched page by page, and each 4 KiB page is a fault into the kernel.
//! One `glint bench` of the 1.1M-triangle mesh (three builds) took about 196,000 of them
//! (`perf stat -e page-faults`), and with this allocator 49,507: its builds on two
//! threads went from 384.5 to 250.9 ms (medians of four alternating invocations; the
//! README's "Builds" has the rest). Embree asks the same for its large blocks. Only the
//! 2 MiB-aligned middle of a block is advised, so nothing outside it changes, and a block
//! that is never touched takes no memory. The library does not install it: a program
//! chooses its allocator, as `glint` and `glint-vs-embree` do with
//! `#[global_allocator] static ALLOC: HugePages = HugePages;`.

use std::alloc::{GlobalAlloc, Layout, System};

/// A transparent huge page on x86_64 and aarch64 with 4 KiB base pages.
const HUGE_PAGE: usize = 2 << 20;

/// [`System`], with large blocks advised for huge pages on Linux (elsewhere it is
/// [`System`] alone).
#[derive(Clone, Copy, Debug, Default)]
pub struct HugePages;

// SAFETY: every call is `System`'s; the advice changes neither the block nor its contents.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is passed on unchanged.
        let p = unsafe { System.alloc(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as in `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        advise(p, layout.size());
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as in `alloc`; the block came from `System`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as in `dealloc`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        advise(p, new_size);
        p
    }
}

/// The huge pages that lie wholly inside the block of `size` bytes at address `at`, as a
/// range of addresses; `None` where there is none.
#[cfg_attr(not(target_os = "linux"), allow(dead_code))]
fn advised_range(at: usize, size: usize) -> Option<std::ops::Range<usize>> {
    let start = at.checked_next_multiple_of(HUGE_PAGE)?;
    let end = at.checked_add(size)? / HUGE_PAGE * HUGE_PAGE;
    (start < end).then_some(start..end)
}

/// Asks for huge pages in the block `p` of `size` bytes; a hint whose failure (a kernel
/// without transparent huge pages) changes nothing.
#[inline]
fn advise(p: *mut u8, size: usize) {
    if p.is_null() || size < HUGE_PAGE {
        return;
    }
    #[cfg(target_os = "linux")]
    if let Some(r) = advised_range(p as usize, size) {
        // SAFETY: the range lies inside the block just allocated, and `MADV_HUGEPAGE`
        // changes no contents and no mapping's access.
        unsafe {
            libc::madvise(r.start as *mut libc::c_void, r.end - r.start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_whole_huge_pages_inside_the_block_are_advised() {
        const M: usize = 1 << 20;
        // 5 MiB from 16 bytes past a 256 MiB boundary: the one page from 258 to 260 MiB.
        let at = 256 * M + 16;
        assert_eq!(advised_range(at, 5 * M), Some(258 * M..260 * M));
        // Aligned at both ends: all of it.
        assert_eq!(advised_range(256 * M, 4 * M), Some(256 * M..260 * M));
        // 3 MiB that straddle one boundary hold no whole page.
        assert_eq!(advised_range(256 * M + M, 3 * M - 1), None);
        // Nothing near the top of the address space overflows.
        assert_eq!(advised_range(usize::MAX - M, 4 * M), None);
    }

    /// The `VmFlags` of the mapping of this process that holds address `at`.
    #[cfg(target_os = "linux")]
    fn vm_flags(at: usize) -> Option<String> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
        let mut inside = false;
        for line in smaps.lines() {
            if let Some((range, _)) = line.split_once(' ')
                && let Some((a, b)) = range.split_once('-')
                && let (Ok(a), Ok(b)) = (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16))
            {
                inside = (a..b).contains(&at);
            } else if inside && let Some(flags) = line.strip_prefix("VmFlags:") {
                return Some(flags.trim().to_string());
            }
        }
        None
    }

    /// Whether `VmFlags` hold `hg`: the mapping was advised with `MADV_HUGEPAGE` (proc(5)).
    #[cfg(target_os = "linux")]
    fn shows_hugepage(flags: &str) -> bool {
        flags.split(' ').any(|f| f == "hg")
    }

    /// Whether `/proc/self/smaps` shows a direct `madvise(MADV_HUGEPAGE)` of a fresh
    /// mapping: not on a kernel without transparent huge pages, nor under qemu's user
    /// mode, which does not pass the advice on.
    #[cfg(target_os = "linux")]
    fn advice_shows() -> bool {
        let len = 4 * HUGE_PAGE;
        let (prot, flags) =
            (libc::PROT_READ | libc::PROT_WRITE, libc::MAP_PRIVATE | libc::MAP_ANONYMOUS);
        // SAFETY: a fresh private mapping, advised, read back and unmapped; never touched.
        unsafe {
            let p = libc::mmap(std::ptr::null_mut(), len, prot, flags, -1, 0);
            if p == libc::MAP_FAILED {
                return false;
            }
            let advised = libc::madvise(p, len, libc::MADV_HUGEPAGE) == 0;
            let shown = vm_flags(p as usize + HUGE_PAGE).is_some_and(|f| shows_hugepage(&f));
            libc::munmap(p, len);
            advised && shown
        }
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_large_block_is_advised_and_keeps_its_contents_when_it_grows() {
        // Where a direct madvise does not show, neither can the allocator's: nothing to
        // compare with.
        if !advice_shows() {
            eprintln!("skipped: madvise(MADV_HUGEPAGE) does not show in /proc/self/smaps here");
            return;
        }
        let layout = Layout::from_size_align(16 << 20, 64).unwrap();
        // SAFETY: a non-zero size; the block is freed below with its layout.
        let p = unsafe { HugePages.alloc(layout) };
        assert!(!p.is_null());
        let middle = p as usize + (8 << 20);
        let flags = vm_flags(middle).expect("the block's mapping is in /proc/self/smaps");
        assert!(shows_hugepage(&flags), "VmFlags of the block: {flags}");
        // SAFETY: p holds 16 MiB; the grown block is freed with its new layout.
        unsafe {
            for i in (0..16 << 20).step_by(4096) {
                *p.add(i) = (i / 4096) as u8;
            }
            let q = HugePages.realloc(p, layout, 32 << 20);
            assert!(!q.is_null());
            for i in (0..16 << 20).step_by(4096) {
                assert_eq!(*q.add(i), (i / 4096) as u8);
            }
            let grown = vm_flags(q as usize + (24 << 20)).unwrap();
            assert!(shows_hugepage(&grown), "VmFlags of the grown block: {grown}");
            HugePages.dealloc(q, Layout::from_size_align(32 << 20, 64).unwrap());
        }
    }
}
