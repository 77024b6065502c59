#include "avslam/core/openmp_scope.h"

#include <ceres/problem.h>
#include <dlfcn.h>

namespace avslam {
namespace {

using GetLevels = int (*)();
using SetLevels = void (*)(int);
using ParallelEntry = void (*)(void (*)(void*), void*, unsigned, unsigned);

struct OpenMpRuntime {
  GetLevels get_levels = nullptr;
  SetLevels set_levels = nullptr;
  ParallelEntry parallel = nullptr;  ///< the runtime's own GOMP_parallel
};

/// The entry points of whatever OpenMP runtime the process has loaded
/// (libgomp, with CHOLMOD), resolved once. RTLD_NEXT skips the GOMP_parallel
/// below and finds the runtime's.
const OpenMpRuntime& Runtime() {
  static const OpenMpRuntime runtime = [] {
    OpenMpRuntime r;
    r.get_levels = reinterpret_cast<GetLevels>(dlsym(RTLD_DEFAULT, "omp_get_max_active_levels"));
    r.set_levels = reinterpret_cast<SetLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
    if (r.get_levels == nullptr || r.set_levels == nullptr) r.get_levels = nullptr, r.set_levels = nullptr;
    r.parallel = reinterpret_cast<ParallelEntry>(dlsym(RTLD_NEXT, "GOMP_parallel"));
    return r;
  }();
  return runtime;
}

thread_local int serial_depth = 0;  ///< open SerialOpenMpScopes on this thread

}  // namespace

SerialOpenMpScope::SerialOpenMpScope(bool active) : active_(active) {
  if (!active_) return;
  ++serial_depth;
  const OpenMpRuntime& r = Runtime();
  if (r.set_levels != nullptr) {
    previous_levels_ = r.get_levels();
    r.set_levels(0);
  }
}

SerialOpenMpScope::~SerialOpenMpScope() {
  if (!active_) return;
  --serial_depth;
  if (previous_levels_ >= 0) Runtime().set_levels(previous_levels_);
}

bool SerialOpenMpScope::Serial() { return serial_depth > 0; }

void SolveCeres(const ceres::Solver::Options& options, ceres::Problem* problem, ceres::Solver::Summary* summary) {
  SerialOpenMpScope serial(options.num_threads == 1);
  ceres::Solve(options, problem, summary);
}

}  // namespace avslam

/// GCC's entry point for `#pragma omp parallel` (libgomp ABI, GOMP_4.0),
/// defined here so that it precedes the runtime's in the process' symbol
/// lookup. Inside a SerialOpenMpScope the region body runs on the calling
/// thread with no team at all (omp_get_thread_num() = 0 and
/// omp_get_num_threads() = 1 there, so a statically scheduled loop covers
/// its whole range, and a barrier without a team returns at once);
/// everywhere else the call goes to the runtime unchanged.
extern "C" __attribute__((visibility("default"))) void GOMP_parallel(void (*fn)(void*), void* data,
                                                                    unsigned num_threads, unsigned flags) {
  const avslam::ParallelEntry next = avslam::Runtime().parallel;
  if (avslam::SerialOpenMpScope::Serial() || next == nullptr) {
    fn(data);
    return;
  }
  next(fn, data, num_threads, flags);
}
