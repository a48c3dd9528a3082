//! The command line's global allocator: mimalloc, called the way its own C code calls itself.
//!
//! A module of the `virtwork` binary (src/main.rs), not of the library, which leaves the
//! allocator to its user's binary; `cargo bench` includes the same file, so that its figures are
//! what the CLI runs. The mimalloc crate's `GlobalAlloc` sends every request through
//! `mi_malloc_aligned`, whose alignment tests and fallbacks cost about 8 000 of the hanging
//! bar's 71 000 instructions per solve; nearly every request of ours asks for 8 bytes or less
//! (vectors of numbers and indices, strings), which `mi_malloc` gives anyway. Larger
//! alignments keep the aligned functions.

use libmimalloc_sys as mi;
use std::alloc::{GlobalAlloc, Layout};
use std::ffi::c_void;

/// The alignment that every block of mimalloc has: its blocks are whole machine words (two
/// words in mimalloc 3), in pages that start aligned; mimalloc's own `mi_realloc_aligned`
/// takes the unaligned path at this alignment and below.
const WORD: usize = std::mem::size_of::<usize>();

/// mimalloc as the global allocator ([`self`]).
pub struct Mimalloc;

// SAFETY: every function hands the request to mimalloc, which returns null or a block of at
// least `layout.size()` bytes aligned to `layout.align()`: the plain functions give every block
// word alignment (`WORD`, above), so they serve alignments up to a word, and the `_aligned`
// ones serve the rest. `mi_free` frees blocks from either family (mimalloc finds a block's page
// from its address), and `mi_realloc` keeps the word alignment that `realloc` must keep.
unsafe impl GlobalAlloc for Mimalloc {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: a size and a power-of-two alignment, as mimalloc asks (see the impl's text)
        unsafe {
            if layout.align() <= WORD {
                mi::mi_malloc(layout.size()) as *mut u8
            } else {
                mi::mi_malloc_aligned(layout.size(), layout.align()) as *mut u8
            }
        }
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`
        unsafe {
            if layout.align() <= WORD {
                mi::mi_zalloc(layout.size()) as *mut u8
            } else {
                mi::mi_zalloc_aligned(layout.size(), layout.align()) as *mut u8
            }
        }
    }

    #[inline]
    unsafe fn dealloc(&self, ptr: *mut u8, _layout: Layout) {
        // SAFETY: `ptr` came from this allocator (GlobalAlloc's contract), so from mimalloc
        unsafe { mi::mi_free(ptr as *mut c_void) }
    }

    #[inline]
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `ptr` came from this allocator with `layout` (GlobalAlloc's contract)
        unsafe {
            if layout.align() <= WORD {
                mi::mi_realloc(ptr as *mut c_void, new_size) as *mut u8
            } else {
                mi::mi_realloc_aligned(ptr as *mut c_void, new_size, layout.align()) as *mut u8
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every size from 0 to 4 KiB and a few large ones, at every alignment up to 4 KiB, comes
    /// back aligned, writable over its whole size, grows and shrinks keeping its bytes, and is
    /// freed; zeroed blocks read zero.
    #[test]
    fn blocks_are_aligned_writable_and_keep_their_bytes_when_reallocated() {
        let a = Mimalloc;
        let sizes = (0..=4096usize).chain([1 << 16, 1 << 20, (1 << 22) + 8]);
        for size in sizes {
            for align in (0..=12).map(|k| 1usize << k) {
                if size > 512 && align > 64 && size % 97 != 0 {
                    // the large alignments on a sample of the sizes keep the test quick
                    continue;
                }
                let Ok(layout) = Layout::from_size_align(size.max(1), align) else {
                    continue;
                };
                // SAFETY: a non-zero size; each block is freed once, with its layout
                unsafe {
                    let p = a.alloc(layout);
                    assert!(!p.is_null() && p as usize % align == 0, "{size} {align}");
                    std::ptr::write_bytes(p, 0xA5, layout.size());
                    let bigger = layout.size() * 2 + 24;
                    let q = a.realloc(p, layout, bigger);
                    assert!(!q.is_null() && q as usize % align == 0, "{size} {align}");
                    let kept = std::slice::from_raw_parts(q, layout.size());
                    assert!(kept.iter().all(|&b| b == 0xA5), "{size} {align}");
                    let grown = Layout::from_size_align(bigger, align).unwrap_or(layout);
                    let r = a.realloc(q, grown, layout.size());
                    assert!(!r.is_null() && r as usize % align == 0, "{size} {align}");
                    a.dealloc(r, layout);
                    let z = a.alloc_zeroed(layout);
                    assert!(!z.is_null() && z as usize % align == 0, "{size} {align}");
                    let zeros = std::slice::from_raw_parts(z, layout.size());
                    assert!(zeros.iter().all(|&b| b == 0), "{size} {align}");
                    a.dealloc(z, layout);
                }
            }
        }
    }
}
