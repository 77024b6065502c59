// The avslam command line; subcommands live in tools/cli/cmd_*.cc.
#include <cstdlib>
#include <cstring>

#include "avslam/core/heap.h"
#include "avslam/tools/cli.h"

int main(int argc, char** argv) {
  // Large sparse solves (pgo, laser2d, batch smoothing) fault in tens of MB
  // on their first factorisation; huge pages make that ~500x fewer faults.
  // AVSLAM_HUGE_PAGES=0 keeps glibc's default heap; any other value, or none,
  // turns it on (core/include/avslam/core/heap.h).
  const char* e = std::getenv("AVSLAM_HUGE_PAGES");
  if (e == nullptr || std::strcmp(e, "0") != 0) avslam::KeepHeapInHugePages();
  return avslam::cli::Main(argc, argv);
}
