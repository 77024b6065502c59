// KeepHeapInHugePages: after it, large allocations come from the brk heap,
// inside a range marked MADV_HUGEPAGE, and freed memory stays mapped. Each
// check runs in a child process (a death-test fork), so the test binary's own
// heap is left as glibc set it.
#include "avslam/core/heap.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace avslam {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif
#else
constexpr bool kAsan = false;
#endif

std::string ThpMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  const auto a = line.find('['), b = line.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? line.substr(a + 1, b - a - 1) : "";
}

struct Vma {
  std::string name;
  std::string flags;  ///< the VmFlags line
  bool found = false;
};

/// The /proc/self/smaps entry containing address a.
Vma VmaOf(std::uintptr_t a) {
  std::ifstream in("/proc/self/smaps");
  std::string line;
  Vma v;
  bool inside = false;
  while (std::getline(in, line)) {
    unsigned long lo = 0, hi = 0;
    char dash = 0;
    std::istringstream ls(line);
    if (line.find("VmFlags:") == 0) {
      if (inside) {
        v.flags = line;
        return v;
      }
      continue;
    }
    if ((ls >> std::hex >> lo >> dash >> hi) && dash == '-' && line.find(':') > line.find(' ')) {
      inside = a >= lo && a < hi;
      if (inside) {
        v.found = true;
        const auto slash = line.find_last_of(' ');
        v.name = line.substr(slash + 1);
      }
    }
  }
  return v;
}

bool HasFlag(const std::string& flags, const std::string& f) { return (" " + flags + " ").find(" " + f + " ") != std::string::npos; }

int Fail(const char* what) {
  std::fprintf(stderr, "FAILED: %s\n", what);
  return 1;
}

/// The checks, in the child; returns its exit code.
int CheckInChild() {
  if (HeapStatus().active || HeapStatus().detail != "not requested by the program")
    return Fail("HeapStatus() before any call should say not requested");
  const HugePageHeap h = KeepHeapInHugePages(std::size_t{96} << 20);
  if (kAsan) {
    if (h.active || h.detail.find("AddressSanitizer") == std::string::npos)
      return Fail("under ASan the heap must be left alone, saying why");
    return 0;
  }
  if (!h.active) return Fail(h.detail.c_str());
  if (h.bytes < (std::size_t{90} << 20)) return Fail("marked range smaller than the reserve");
  if (HeapStatus().detail != h.detail || KeepHeapInHugePages(1).bytes != h.bytes)
    return Fail("a second call must report the first");
  // A 40 MiB block: above the largest mmap threshold glibc ever sets itself (32 MiB).
  const std::size_t n = std::size_t{40} << 20;
  char* big = static_cast<char*>(std::malloc(n));
  if (big == nullptr) return Fail("malloc");
  for (std::size_t i = 0; i < n; i += 4096) big[i] = 1;
  const auto addr = reinterpret_cast<std::uintptr_t>(big) + n / 2;
  const Vma v = VmaOf(addr);
  if (!v.found) return Fail("block not in /proc/self/smaps");
  if (v.name != "[heap]") return Fail(("block not in the brk heap but in '" + v.name + "'").c_str());
  if (!HasFlag(v.flags, "hg")) return Fail(("heap VMA not MADV_HUGEPAGE: " + v.flags).c_str());
  const auto brk_before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::free(big);
  if (reinterpret_cast<std::uintptr_t>(sbrk(0)) != brk_before) return Fail("free handed the heap back");
  return 0;
}

/// Whether KeepHeapInHugePages can take effect in a child of this process
/// (it declines, and says why, under valgrind or a low RLIMIT_DATA, without
/// glibc...); the reason when it cannot.
std::string WhyNotInChild() {
  int fd[2];
  if (pipe(fd) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return "fork failed";
  }
  if (pid == 0) {
    close(fd[0]);
    const HugePageHeap h = KeepHeapInHugePages(std::size_t{96} << 20);
    const std::string why = h.active ? "" : h.detail;
    const ssize_t n = write(fd[1], why.data(), why.size());
    (void)n;
    std::_Exit(0);
  }
  close(fd[1]);
  std::string why;
  char buf[256];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0) why.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return why;
}

TEST(HugePageHeap, LargeBlocksComeFromAMarkedHeapThatIsKept) {
  const std::string mode = ThpMode();
  if (!kAsan && (mode.empty() || mode == "never")) {
    // Huge pages off in the kernel: the call must leave the heap alone.
    EXPECT_EXIT(
        {
          const HugePageHeap h = KeepHeapInHugePages(std::size_t{96} << 20);
          if (h.active || (h.detail.find("never") == std::string::npos &&
                           h.detail.find("unavailable") == std::string::npos))
            std::_Exit(Fail(("should decline, saying why: " + h.detail).c_str()));
          const std::size_t n = std::size_t{40} << 20;
          char* big = static_cast<char*>(std::malloc(n));
          if (big == nullptr) std::_Exit(Fail("malloc"));
          big[n / 2] = 1;
          const Vma v = VmaOf(reinterpret_cast<std::uintptr_t>(big) + n / 2);
          std::_Exit(v.found && v.name != "[heap]" ? 0 : Fail("heap settings changed although declined"));
        },
        ::testing::ExitedWithCode(0), "");
    return;
  }
  if (!kAsan) {
    // On glibc with THP on, only an environment that keeps the reserve off
    // brk (valgrind, RLIMIT_DATA) makes it decline; that is a skip, and the
    // reason must say the defaults were restored.
    const std::string why = WhyNotInChild();
    if (!why.empty()) {
      EXPECT_NE(why.find("defaults restored"), std::string::npos) << why;
      GTEST_SKIP() << "declined here: " << why;
    }
  }
  EXPECT_EXIT(std::_Exit(CheckInChild()), ::testing::ExitedWithCode(0), "");
}

TEST(HugePageHeap, WithoutTheCallLargeBlocksAreMmapped) {
  // The control: the same 40 MiB block in a child that never asked comes from
  // its own mapping, so the check above can tell the two apart.
  if (kAsan) GTEST_SKIP() << "ASan's allocator";
  EXPECT_EXIT(
      {
        const std::size_t n = std::size_t{40} << 20;
        char* big = static_cast<char*>(std::malloc(n));
        if (big == nullptr) std::_Exit(Fail("malloc"));
        big[n / 2] = 1;
        const Vma v = VmaOf(reinterpret_cast<std::uintptr_t>(big) + n / 2);
        const bool mmapped = v.found && v.name != "[heap]";
        std::free(big);
        std::_Exit(mmapped ? 0 : Fail(("default block in '" + v.name + "'").c_str()));
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace avslam
