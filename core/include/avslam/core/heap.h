#pragma once
/// \file
/// Opt-in heap set-up for programs that run large sparse solves.
///
/// A sparse Cholesky factorisation touches tens of megabytes the first time
/// it runs (CHOLMOD's supernodal factor of torus3D, 5000 poses, is most of an
/// 86 MB peak). With the kernel's 4 KiB pages every first touch is a page
/// fault, and on a virtual machine those faults are a third of a cold solve.
/// Transparent huge pages (2 MiB) cut the fault count by ~500x.
///
/// glibc can do this itself (`GLIBC_TUNABLES=glibc.malloc.hugetlb=1`), but
/// tunables are read only at process start. `KeepHeapInHugePages` does the
/// equivalent from inside the program, for the main heap:
/// - `mallopt(M_MMAP_MAX, 0)`: every allocation comes from the brk heap (no
///   per-allocation mmap, whose pages are returned and faulted again on every
///   solve);
/// - `mallopt(M_TRIM_THRESHOLD, ...)`: freed memory stays in the process;
/// - the heap is grown once by `reserve_bytes` of address space (untouched,
///   so it is not resident, though it counts against RLIMIT_AS / RLIMIT_DATA
///   and, with overcommit disabled, the commit charge) and that range is
///   marked `madvise(MADV_HUGEPAGE)`.
///
/// It is a decision for the program, not the library: the process keeps its
/// peak heap until it exits, and resident memory grows in 2 MiB steps. The
/// `avslam` command line and the pose-graph harness call it at start-up; the
/// library never does. Call it first thing in `main`, before any thread
/// starts. The two mallopt settings apply to the whole process, thread
/// arenas included (their large blocks then come from the arena, and arenas
/// no longer trim); only the huge-page marking is limited to the main heap.
/// It does nothing, and says why, on non-glibc systems, under
/// AddressSanitizer (its own allocator) or when the kernel's THP mode is
/// `never`. When it fails part-way (the reserve does not come from brk, as
/// under valgrind or a low RLIMIT_DATA; madvise refused), glibc's mmap and
/// trim defaults are restored and `detail` says so. See docs/pose-graphs.md
/// for measured effects.

#include <cstddef>
#include <string>

namespace avslam {

struct HugePageHeap {
  bool active = false;    ///< the heap range is marked MADV_HUGEPAGE
  std::size_t bytes = 0;  ///< size of the marked range
  std::string detail;     ///< what was done, or why nothing was
};

/// See the file comment. Idempotent: a second call reports the first one.
HugePageHeap KeepHeapInHugePages(std::size_t reserve_bytes = std::size_t{512} << 20);

/// What KeepHeapInHugePages did, without calling it ("not requested by the
/// program" when it never ran).
HugePageHeap HeapStatus();

}  // namespace avslam
