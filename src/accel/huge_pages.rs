//! Large acceleration arrays in transparent huge pages, where the OS offers them.
//!
//! Rays through the BVH of a big mesh read nodes and triangles all over tens of megabytes: with
//! 4 KiB pages nearly every node is a TLB miss, with 2 MiB pages few are. Embree backs its BVH
//! memory with huge pages for the same reason. On Linux a buffer's huge pages are advised
//! (`MADV_HUGEPAGE`) before it is written, so that pages faulted in fresh come huge when
//! transparent huge pages are in `madvise` mode (the default of Ubuntu and others), and then
//! collapsed (`MADV_COLLAPSE`, Linux 6.1), for the parts of the buffer that the allocator
//! handed out already faulted in as small pages. Both are only hints: where the kernel has no
//! huge page to give, the memory stays as it was.

/// Size of a huge page (x86-64 and most aarch64 kernels).
const HUGE_PAGE: usize = 2 << 20;

/// `items` collected into a vector whose buffer is backed by huge pages where possible.
/// Small vectors (under two huge pages) are collected as usual.
pub fn collect<T>(items: impl ExactSizeIterator<Item = T>) -> Vec<T> {
    let mut v = Vec::with_capacity(items.len());
    advise(&mut v, Advice::BeforeWriting);
    v.extend(items);
    advise(&mut v, Advice::AfterWriting);
    v
}

/// When [`advise`] is called.
#[derive(Clone, Copy)]
enum Advice {
    BeforeWriting,
    AfterWriting,
}

/// Advises the huge pages that lie wholly inside `v`'s buffer.
fn advise<T>(v: &mut Vec<T>, when: Advice) {
    let bytes = v.capacity() * size_of::<T>();
    if bytes < 2 * HUGE_PAGE {
        return;
    }
    let start = v.as_mut_ptr() as usize;
    let (lo, hi) = (start.next_multiple_of(HUGE_PAGE), (start + bytes) / HUGE_PAGE * HUGE_PAGE);
    #[cfg(target_os = "linux")]
    {
        let advice = match when {
            Advice::BeforeWriting => libc::MADV_HUGEPAGE,
            #[cfg(target_env = "gnu")]
            Advice::AfterWriting => libc::MADV_COLLAPSE,
            #[cfg(not(target_env = "gnu"))]
            Advice::AfterWriting => return,
        };
        // SAFETY: [lo, hi) is page-aligned and lies inside the vector's live allocation, which
        // nothing else uses while we hold `&mut v`. Both advices only choose how those pages
        // are backed (MADV_COLLAPSE copies their contents into huge pages): neither changes
        // the contents nor their validity. The result is ignored: a kernel without
        // transparent huge pages, or without a free huge page, says so and leaves the memory
        // as it was.
        if hi > lo {
            unsafe {
                libc::madvise(lo as *mut libc::c_void, hi - lo, advice);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (lo, hi, when);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collects_every_item_in_order_small_and_large() {
        for n in [0usize, 3, 3 * HUGE_PAGE / 8 + 5] {
            let v = collect((0..n).map(|i| i as u64 * 3));
            assert_eq!(v.len(), n);
            assert!(v.iter().enumerate().all(|(i, &x)| x == i as u64 * 3));
        }
    }
}
