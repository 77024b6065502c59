// SerialOpenMpScope: inside it, OpenMP regions run on the calling thread
// without the runtime; outside it (and on other threads) they are untouched.
#include "avslam/core/openmp_scope.h"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags);

namespace avslam {
namespace {

struct RegionReport {
  int team = 0;   ///< omp_get_num_threads() inside the region
  int level = -1; ///< omp_get_level(): 0 = the body ran outside any region
  int bodies = 0; ///< how many threads executed the body
  std::set<std::thread::id> threads;
};

RegionReport RunRegion() {
  RegionReport r;
  std::atomic<int> bodies{0};
  std::mutex m;
#pragma omp parallel num_threads(4)
  {
    ++bodies;
    std::lock_guard<std::mutex> lock(m);
    r.team = omp_get_num_threads();
    r.level = omp_get_level();
    r.threads.insert(std::this_thread::get_id());
  }
  r.bodies = bodies;
  return r;
}

TEST(SerialOpenMpScope, OutsideAScopeRegionsGetTheTeamTheyAskFor) {
  omp_set_dynamic(0);
  const RegionReport r = RunRegion();
  EXPECT_EQ(r.team, 4);
  EXPECT_EQ(r.level, 1);
  EXPECT_EQ(r.bodies, 4);
  EXPECT_EQ(r.threads.size(), 4u);
}

TEST(SerialOpenMpScope, InsideAScopeTheBodyRunsOnceOnTheCallingThreadWithoutATeam) {
  omp_set_dynamic(0);
  const int levels_before = omp_get_max_active_levels();
  {
    SerialOpenMpScope serial;
    EXPECT_TRUE(SerialOpenMpScope::Serial());
    const RegionReport r = RunRegion();
    EXPECT_EQ(r.bodies, 1);
    EXPECT_EQ(r.team, 1);
    EXPECT_EQ(r.level, 0) << "the region went through the OpenMP runtime";
    ASSERT_EQ(r.threads.size(), 1u);
    EXPECT_EQ(*r.threads.begin(), std::this_thread::get_id());

    // A statically scheduled loop (CHOLMOD's kind) still covers its range.
    std::vector<int> hit(1000, 0);
#pragma omp parallel for num_threads(4) schedule(static)
    for (int i = 0; i < 1000; ++i) hit[i] += 1;
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(hit[i], 1) << i;

    {
      SerialOpenMpScope nested;  // scopes nest
      EXPECT_EQ(RunRegion().bodies, 1);
    }
    EXPECT_TRUE(SerialOpenMpScope::Serial());
    EXPECT_EQ(RunRegion().bodies, 1);
    EXPECT_EQ(omp_get_max_active_levels(), 0);
  }
  EXPECT_FALSE(SerialOpenMpScope::Serial());
  EXPECT_EQ(omp_get_max_active_levels(), levels_before);
  EXPECT_EQ(RunRegion().team, 4);
}

TEST(SerialOpenMpScope, AnInactiveScopeChangesNothing) {
  omp_set_dynamic(0);
  SerialOpenMpScope off(false);
  EXPECT_FALSE(SerialOpenMpScope::Serial());
  EXPECT_EQ(RunRegion().team, 4);
}

TEST(SerialOpenMpScope, OtherThreadsKeepTheirTeams) {
  omp_set_dynamic(0);
  SerialOpenMpScope serial;
  RegionReport other;
  std::thread t([&] {
    omp_set_dynamic(0);
    other = RunRegion();
  });
  t.join();
  EXPECT_EQ(other.team, 4);
  EXPECT_EQ(other.bodies, 4);
  EXPECT_EQ(RunRegion().bodies, 1);
}

TEST(SerialOpenMpScope, SharedLibrariesFindAvslamsEntryPoint) {
  // CHOLMOD's calls are resolved by the dynamic linker in the process'
  // global scope; they reach avslam's GOMP_parallel only if that lookup
  // finds it before libgomp's.
  void* found = dlsym(RTLD_DEFAULT, "GOMP_parallel");
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found, reinterpret_cast<void*>(&GOMP_parallel));
  void* runtime = dlsym(RTLD_NEXT, "GOMP_parallel");
  EXPECT_NE(runtime, nullptr) << "no OpenMP runtime after avslam's entry point";
  EXPECT_NE(runtime, found);
}

}  // namespace
}  // namespace avslam
