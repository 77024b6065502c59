#pragma once
/// \file
/// Keeps the OpenMP regions of a solve on the calling thread.
///
/// CHOLMOD as Debian builds it (SuiteSparse 5.12, libcholmod3) opens OpenMP
/// parallel regions inside its supernodal factorisation with a thread count
/// fixed when it was compiled (CHOLMOD_OMP_NUM_THREADS, 4 in cholmod_core.h:
/// three workers start beside the caller), so OMP_NUM_THREADS does not
/// reach it. On a 2-core machine those
/// workers contend with the caller; for the pose graphs they made a
/// one-thread Ceres solve take 1.6-1.7x the CPU time (sphere2500 0.51 ->
/// 0.31 s, cubicle 2.11 -> 1.21 s, most of the difference kernel time in
/// futex waits and wake-ups; docs/pose-graphs.md).
///
/// While a SerialOpenMpScope is alive, every OpenMP parallel region the
/// calling thread starts runs on that thread, without the runtime's team
/// set-up and barriers. Two layers:
///  - avslam defines `GOMP_parallel`, GCC's entry point for
///    `#pragma omp parallel`, which the process' symbol lookup finds before
///    libgomp's (avslam::core exports it from executables). Inside a scope it
///    calls the region body directly on the calling thread; elsewhere it
///    forwards to the runtime unchanged. Even a one-thread libgomp region
///    ends in a futex system call, and CHOLMOD opens tens of thousands of
///    regions per factorisation, so this, not the thread count alone, is
///    what takes the solves back to their one-thread cost: a further 1.6-1.8x
///    on the 3-D pose graphs (docs/pose-graphs.md).
///  - It also sets the thread's max-active-levels ICV to 0 (in the OpenMP
///    specification a region nested deeper than that ICV allows is inactive
///    and has a team of one thread), restored when the scope ends, for a
///    process whose symbol lookup reaches the runtime's entry point first.
/// Only the calling thread is affected, so other threads of the host keep
/// their OpenMP set-up; a process without an OpenMP runtime is unaffected.
/// The solvers of avslam call SolveCeres (below), which opens a scope around
/// ceres::Solve when they are asked for one thread (`num_threads = 1`, the
/// default).

#include <ceres/solver.h>

namespace avslam {

class SerialOpenMpScope {
 public:
  /// `active` = false makes the scope do nothing (a multi-threaded solve).
  explicit SerialOpenMpScope(bool active = true);
  ~SerialOpenMpScope();
  SerialOpenMpScope(const SerialOpenMpScope&) = delete;
  SerialOpenMpScope& operator=(const SerialOpenMpScope&) = delete;

  /// True while an active scope is open on the calling thread.
  static bool Serial();

 private:
  bool active_ = false;
  int previous_levels_ = -1;  ///< max-active-levels before the scope; -1 = unchanged
};

/// ceres::Solve, inside a SerialOpenMpScope when `options.num_threads` is 1.
void SolveCeres(const ceres::Solver::Options& options, ceres::Problem* problem, ceres::Solver::Summary* summary);

}  // namespace avslam
