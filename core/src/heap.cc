#include "avslam/core/heap.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

#if defined(__SANITIZE_ADDRESS__)
#define AVSLAM_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AVSLAM_ASAN 1
#endif
#endif

namespace avslam {
namespace {

/// The kernel's THP mode: the bracketed word of
/// /sys/kernel/mm/transparent_hugepage/enabled ("always", "madvise", "never"),
/// or "" when the file is missing.
[[maybe_unused]] std::string ThpMode() {  // unused without glibc or under ASan
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(in, line)) return "";
  const auto a = line.find('['), b = line.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? line.substr(a + 1, b - a - 1) : "";
}

HugePageHeap Setup(std::size_t reserve_bytes) {
  HugePageHeap r;
#if !defined(__GLIBC__)
  (void)reserve_bytes;
  r.detail = "not glibc: heap left as it is";
  return r;
#elif defined(AVSLAM_ASAN)
  (void)reserve_bytes;
  r.detail = "AddressSanitizer's allocator: heap left as it is";
  return r;
#else
  const std::string mode = ThpMode();
  if (mode.empty() || mode == "never") {
    r.detail = "kernel transparent huge pages " + (mode.empty() ? std::string("unavailable") : "set to never") +
               ": heap left as it is";
    return r;
  }
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  reserve_bytes = std::clamp(reserve_bytes, kHuge, std::size_t{1} << 30);
  // Keep every allocation in the brk heap, and keep freed memory there.
  // The trim threshold must exceed the reserve, or the free below hands it
  // straight back.
  const long trim = std::min<long>(INT_MAX, static_cast<long>(2 * reserve_bytes + (std::size_t{64} << 20)));
  // On any failure below, glibc's defaults come back (65536 mmaps, 128 KiB
  // trim threshold) and the reserve is returned; only the dynamic mmap
  // threshold, which any explicit mallopt switches off, stays off.
  auto undo = [](const char* why) {
    mallopt(M_MMAP_MAX, 65536);
    mallopt(M_TRIM_THRESHOLD, 128 * 1024);
    malloc_trim(0);
    return std::string(why) + "; glibc's mmap and trim defaults restored";
  };
  if (mallopt(M_MMAP_MAX, 0) != 1 || mallopt(M_TRIM_THRESHOLD, static_cast<int>(trim)) != 1) {
    r.detail = undo("mallopt refused M_MMAP_MAX / M_TRIM_THRESHOLD");
    return r;
  }
  // The reserve starts inside the old top chunk, below the old break, and
  // ends at the new one.
  const auto b0 = reinterpret_cast<std::uintptr_t>(sbrk(0));
  void* const p = std::malloc(reserve_bytes);
  const auto b1 = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const auto pa = reinterpret_cast<std::uintptr_t>(p);
  const bool from_brk = pa != 0 && b0 != static_cast<std::uintptr_t>(-1) && b1 > b0 && pa < b1 && pa + reserve_bytes <= b1;
  const std::uintptr_t start = std::min(pa, b0);
  std::free(p);
  if (!from_brk) {
    r.detail = undo("the reserve did not come from the brk heap: no huge pages");
    return r;
  }
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t lo = (start + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t hi = b1 & ~(page - 1);
  if (hi <= lo || madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE) != 0) {
    r.detail = undo("madvise(MADV_HUGEPAGE) failed on the heap: no huge pages");
    return r;
  }
  r.active = true;
  r.bytes = hi - lo;
  std::ostringstream os;
  os << (r.bytes >> 20) << " MiB of heap in transparent huge pages (kernel mode " << mode
     << "); no per-allocation mmap, freed memory kept";
  r.detail = os.str();
  return r;
#endif
}

}  // namespace

namespace {
std::mutex g_mutex;  // guards g_done and g_result
bool g_done = false;
HugePageHeap g_result{false, 0, "not requested by the program"};
}  // namespace

HugePageHeap KeepHeapInHugePages(std::size_t reserve_bytes) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (!g_done) {
    g_result = Setup(reserve_bytes);
    g_done = true;
  }
  return g_result;
}

HugePageHeap HeapStatus() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  return g_result;
}

}  // namespace avslam
