//! Large output buffers that the kernel may back with 2 MiB pages (no physics).
//!
//! A fresh multi-megabyte `Vec` costs one page fault per 4 KiB page on its first write: for the
//! two 16 MB outputs of 10⁶ closed-form actuator points that is ~8 000 faults, measured at ~35 ms
//! against ~3 ms of arithmetic (criterion, one thread: 39.4 ms in all before this module, 7.9 ms
//! with it; the first one or two calls of a process still take 10–50 ms while the kernel
//! assembles the huge pages). Where Transparent Huge Pages are enabled in `madvise` mode (the
//! default of many distributions: `/sys/kernel/mm/transparent_hugepage/enabled`), advising the
//! buffer with `madvise(MADV_HUGEPAGE)` before the first write lets the kernel fault it in 2 MiB
//! at a time (512 times fewer faults; the zeroing of the memory remains). numpy does the same for
//! every array of ≥ 4 MiB (`numpy._core.multiarray._get_madvise_hugepage()` is `True` by
//! default), so a comparison with numpy's fresh arrays is like for like.
//!
//! The advice changes neither the contents nor the validity of the memory, only how the kernel
//! backs it; it is best effort (ignored where THP is off or unsupported) and a no-op on targets
//! other than Linux.

/// Allocations of at least this many bytes are advised (numpy's threshold, 4 MiB): below it the
/// fault count is small and the call not worth making.
pub const HUGE_PAGE_MIN_BYTES: usize = 4 << 20;

/// The transparent huge page size on x86-64 and the usual aarch64 configurations.
#[cfg(target_os = "linux")]
const HUGE_PAGE_BYTES: usize = 2 << 20;

/// An empty `Vec` with room for `n` elements; when `n · size_of::<T>()` ≥
/// [`HUGE_PAGE_MIN_BYTES`] (on Linux), the 2 MiB-aligned interior of its buffer is advised
/// `MADV_HUGEPAGE` before anything is written to it. Fill it by `push`/`extend` (or rayon's
/// `collect_into_vec`/`unzip_into_vecs`, which write into the reserved capacity) without
/// exceeding `n`, or the buffer is reallocated without the advice.
pub fn vec_with_capacity_huge<T>(n: usize) -> Vec<T> {
    let v = Vec::with_capacity(n);
    advise_huge_pages(&v);
    v
}

#[cfg(target_os = "linux")]
fn advise_huge_pages<T>(v: &Vec<T>) {
    let bytes = v.capacity().saturating_mul(std::mem::size_of::<T>());
    if bytes < HUGE_PAGE_MIN_BYTES {
        return;
    }
    let start = v.as_ptr() as usize;
    let Some(end) = start.checked_add(bytes) else {
        return;
    };
    // The whole 2 MiB pages inside [start, end): madvise needs a page-aligned start, and a huge
    // page that reached outside the buffer would be advice about someone else's memory.
    let lo = start.div_ceil(HUGE_PAGE_BYTES) * HUGE_PAGE_BYTES;
    let hi = end / HUGE_PAGE_BYTES * HUGE_PAGE_BYTES;
    if hi <= lo {
        return;
    }
    // SAFETY: [lo, hi) lies inside the live allocation owned by `v` (lo ≥ start, hi ≤ end =
    // start + capacity in bytes) and is aligned to 2 MiB, hence to the base page size, as
    // madvise(2) requires. MADV_HUGEPAGE only sets a flag on the mapping telling the kernel it
    // may back the range with huge pages; it does not read, write, free or remap the memory,
    // so no Rust reference or invariant is affected. The return value is ignored on purpose:
    // the advice is optional (EINVAL where THP is unavailable), and the buffer is valid either way.
    unsafe {
        libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages<T>(_v: &Vec<T>) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_and_small_buffers_hold_what_is_written() {
        // 6 MiB of f64 (advised on Linux) and 10 elements (not): capacity as asked, contents as
        // written, after growth within the capacity.
        for n in [6 << 17, 10] {
            let mut v: Vec<f64> = vec_with_capacity_huge(n);
            assert!(v.capacity() >= n && v.is_empty());
            let ptr = v.as_ptr();
            v.extend((0..n).map(|i| i as f64 * 0.5));
            assert_eq!(v.as_ptr(), ptr, "filled within the capacity: no reallocation");
            assert!(v.iter().enumerate().all(|(i, &x)| x == i as f64 * 0.5));
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn large_buffer_is_advised_where_the_kernel_reports_it() {
        // /proc/self/smaps lists the mapping that holds the buffer with "VmFlags: … hg" once
        // MADV_HUGEPAGE is set. The flag is set whether or not THP is enabled, as long as the
        // kernel was built with THP (then /sys/kernel/mm/transparent_hugepage exists).
        if !std::path::Path::new("/sys/kernel/mm/transparent_hugepage/enabled").exists() {
            return;
        }
        let v: Vec<u8> = vec_with_capacity_huge(8 << 20);
        let mid = v.as_ptr() as usize + (4 << 20);
        let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
        let mut inside = false;
        let mut flags = None;
        for line in smaps.lines() {
            if let Some((range, _)) = line.split_once(' ') {
                if let Some((a, b)) = range.split_once('-') {
                    if let (Ok(a), Ok(b)) = (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16)) {
                        inside = a <= mid && mid < b;
                        continue;
                    }
                }
            }
            if inside {
                if let Some(f) = line.strip_prefix("VmFlags:") {
                    flags = Some(f.to_string());
                }
            }
        }
        let flags = flags.expect("the buffer's mapping is in /proc/self/smaps");
        assert!(flags.split_whitespace().any(|f| f == "hg"), "VmFlags:{flags}");
        drop(v);
    }
}
