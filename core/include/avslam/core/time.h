#pragma once
/// \file
/// Time: int64 nanoseconds in the API and in storage; double seconds only for
/// integration intervals.

#include <cmath>
#include <cstdint>
#include <ctime>

namespace avslam {

using TimeNs = std::int64_t;

constexpr double kNsPerSecond = 1e9;

inline double NsToSec(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }
inline TimeNs SecToNs(double t_s) { return static_cast<TimeNs>(std::llround(t_s * kNsPerSecond)); }
/// Interval t1 - t0 in seconds, exact for intervals below ~100 days.
inline double DtSec(TimeNs t0_ns, TimeNs t1_ns) { return static_cast<double>(t1_ns - t0_ns) * 1e-9; }

/// CPU seconds used so far by the calling thread (CLOCK_THREAD_CPUTIME_ID).
inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
/// CPU seconds used so far by the whole process, all threads
/// (CLOCK_PROCESS_CPUTIME_ID).
inline double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace avslam
