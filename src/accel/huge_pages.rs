//! Large acceleration arrays in transparent huge pages, where the OS offers them.
//!
//! Rays through the BVH of a big mesh read nodes and triangles all over tens of megabytes: with
//! 4 KiB pages nearly every node is a TLB miss, with 2 MiB pages few are. Embree backs its BVH
//! memory with huge pages for the same reason. A [`HugeVec`] of 2 MiB or more is allocated
//! whole huge pages, 2 MiB-aligned; on Linux they are advised (`MADV_HUGEPAGE`) before they are
//! written, so that pages faulted in fresh come huge when transparent huge pages are in
//! `madvise` mode (the default of Ubuntu and others), and then collapsed (`MADV_COLLAPSE`,
//! Linux 6.1), for pages the allocator handed out already faulted in as small ones. Both are
//! only hints: where the kernel has no huge page to give, the memory stays as it was.

use std::alloc::{Layout, alloc, dealloc, handle_alloc_error};
use std::fmt;
use std::ops::Deref;
use std::ptr::NonNull;

/// Size of a huge page (x86-64 and most aarch64 kernels).
const HUGE_PAGE: usize = 2 << 20;

/// A fixed-length array of plain data, in huge pages when it is large.
pub struct HugeVec<T: Copy> {
    ptr: NonNull<T>,
    len: usize,
    /// The allocation (`None`: nothing allocated, for an empty array).
    layout: Option<Layout>,
}

// SAFETY: a HugeVec owns its elements as a Vec does (no sharing, no interior mutability), so
// it may move to or be shared with another thread whenever its elements may.
unsafe impl<T: Copy + Send> Send for HugeVec<T> {}
// SAFETY: as above; `&HugeVec` gives out only `&[T]`.
unsafe impl<T: Copy + Sync> Sync for HugeVec<T> {}

impl<T: Copy> HugeVec<T> {
    /// The items of `items`, in order (as many as it says it has, or fewer if it ends first).
    pub fn collect(items: impl ExactSizeIterator<Item = T>) -> Self {
        let cap = items.len();
        let bytes = cap.checked_mul(size_of::<T>()).expect("HugeVec size overflows");
        let mut v = Self::default();
        if bytes == 0 {
            return v;
        }
        let huge = bytes >= HUGE_PAGE;
        let layout = if huge {
            Layout::from_size_align(bytes.next_multiple_of(HUGE_PAGE), HUGE_PAGE.max(align_of::<T>()))
        } else {
            Layout::array::<T>(cap)
        }
        .expect("HugeVec layout");
        // SAFETY: the layout has a non-zero size.
        let Some(ptr) = NonNull::new(unsafe { alloc(layout) }.cast::<T>()) else { handle_alloc_error(layout) };
        (v.ptr, v.layout) = (ptr, Some(layout));
        if huge {
            advise(ptr.as_ptr().cast(), layout.size(), Advice::BeforeWriting);
        }
        for item in items.take(cap) {
            // SAFETY: `v.len < cap`, and the allocation holds `cap` elements of T, aligned.
            // `len` counts the written ones, so a panic in the iterator leaves a valid
            // HugeVec for Drop (T: Copy has nothing to drop itself).
            unsafe { v.ptr.as_ptr().add(v.len).write(item) };
            v.len += 1;
        }
        if huge {
            advise(ptr.as_ptr().cast(), layout.size(), Advice::AfterWriting);
        }
        v
    }
}

impl<T: Copy> Default for HugeVec<T> {
    fn default() -> Self {
        Self { ptr: NonNull::dangling(), len: 0, layout: None }
    }
}

impl<T: Copy> Drop for HugeVec<T> {
    fn drop(&mut self) {
        if let Some(layout) = self.layout {
            // SAFETY: `ptr` came from `alloc(layout)` and is freed once, here.
            unsafe { dealloc(self.ptr.as_ptr().cast(), layout) };
        }
    }
}

impl<T: Copy> Deref for HugeVec<T> {
    type Target = [T];

    #[inline(always)]
    fn deref(&self) -> &[T] {
        // SAFETY: the first `len` elements are written, and `ptr` is aligned for T (dangling
        // but aligned when `len` is 0).
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<'a, T: Copy> IntoIterator for &'a HugeVec<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<T: Copy + fmt::Debug> fmt::Debug for HugeVec<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// When [`advise`] is called.
#[derive(Clone, Copy)]
enum Advice {
    BeforeWriting,
    AfterWriting,
}

/// Advises the `bytes` of huge pages from `start` (2 MiB-aligned).
fn advise(start: *mut u8, bytes: usize, when: Advice) {
    #[cfg(target_os = "linux")]
    {
        let advice = match when {
            Advice::BeforeWriting => libc::MADV_HUGEPAGE,
            #[cfg(target_env = "gnu")]
            Advice::AfterWriting => libc::MADV_COLLAPSE,
            #[cfg(not(target_env = "gnu"))]
            Advice::AfterWriting => return,
        };
        // SAFETY: [start, start + bytes) is page-aligned and is one live allocation of the
        // caller's, which nothing else uses. Both advices only choose how those pages are
        // backed (MADV_COLLAPSE copies their contents into huge pages): neither changes the
        // contents nor their validity. The result is ignored: a kernel without transparent
        // huge pages, or without a free huge page, says so and leaves the memory as it was.
        unsafe {
            libc::madvise(start.cast(), bytes, advice);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (start, bytes, when);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_every_item_in_order_empty_small_and_huge() {
        for n in [0usize, 3, 3 * HUGE_PAGE / 8 + 5] {
            let v = HugeVec::collect((0..n).map(|i| i as u64 * 3));
            assert_eq!(v.len(), n);
            assert!(v.iter().enumerate().all(|(i, &x)| x == i as u64 * 3));
            if n >= HUGE_PAGE / 8 {
                assert_eq!(v.as_ptr() as usize % HUGE_PAGE, 0, "huge arrays start on a huge page");
            }
        }
    }

    #[test]
    fn an_iterator_shorter_than_it_said_gives_what_it_had() {
        // An ExactSizeIterator may lie about its length; the array is then shorter.
        struct Liar(u32);
        impl Iterator for Liar {
            type Item = u32;
            fn next(&mut self) -> Option<u32> {
                (self.0 < 5).then(|| {
                    self.0 += 1;
                    self.0
                })
            }
        }
        impl ExactSizeIterator for Liar {
            fn len(&self) -> usize {
                1000
            }
        }
        let v = HugeVec::collect(Liar(0));
        assert_eq!(&v[..], &[1, 2, 3, 4, 5]);
    }
}
