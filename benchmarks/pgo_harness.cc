// Pose-graph benchmark table: every bundled file, chordal initialisation then
// LM on the g2o objective, and separately LM on the SE-Sync objective, next
// to the GTSAM 4.2.0 reference (issue 11) and SE-Sync's certified optima
// (Rosen et al., IJRR 2019, Tables 1-2; posegraph/SOURCE.md).
//
// usage: pgo_harness [--repeat N] [--files a.g2o,b.g2o] [--sparse suitesparse|eigen|cxsparse]
//                    [--postordering] [--trust-region R] [--no-sesync] [--default-heap]
// Every file is measured in N fresh child processes (median of N): each
// child's first solve is the cold time, its second the warm one.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <optional>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "avslam/core/error.h"
#include "avslam/core/heap.h"
#include "avslam/estimator/pose_graph.h"
#include "avslam/tools/data_dir.h"
#include "avslam/tools/pose_graph_io.h"

namespace {

struct Reference {
  const char* file;
  double gtsam_s;      // GTSAM solve time (upper end of the quoted range), 0 = none
  double gtsam_chi2;   // GTSAM final g2o chi2, 0 = none
  double sesync_opt;   // SE-Sync certified optimum, 0 = none
};

const Reference kFiles[] = {
    {"intel.g2o", 0.056, 45.005, 52.35},
    {"M3500.g2o", 0.14, 137.93, 0},
    {"city10000.g2o", 0.39, 512.00, 638.6},
    {"ais2klinik.g2o", 3.4, 172.83, 188.5},
    {"CSAIL.g2o", 0.02, 40.561, 31.70},
    {"manhattan.g2o", 0.14, 3549.47, 6432},
    {"FR079.g2o", 0.026, 37.601, 0},
    {"MITb.g2o", 0.36, 780.02, 0},
    {"sphere2500.g2o", 0.17, 820.73, 1687},
    {"torus3D.g2o", 0.45, 14920.2, 24230},
    {"parking-garage.g2o", 0.15, 1.2477, 1.263},
    {"cubicle.g2o", 0.78, 2422.8, 717.1},
    // Further bundled files (no reference).
    {"input_INTEL_g2o.g2o", 0, 0, 0},
    {"intel_g2o943.g2o", 0, 0, 0},
    {"INTEL_P_toro.graph", 0, 0, 0},
    {"M3500_P_toro.graph", 0, 0, 0},
    {"manhattanOlson3500.g2o", 0, 0, 0},
    {"CSAIL_P_toro.graph", 0, 0, 0},
    {"FRH.g2o", 0, 0, 0},
    {"ring.g2o", 0, 0, 0},
    {"ringCity.g2o", 0, 0, 0},
    {"killian.g2o", 0, 0, 0},
    {"w10000.graph", 0, 0, 0},
    {"sphere_bignoise_vertex3.g2o", 0, 0, 0},
    {"smallGrid3D.g2o", 0, 0, 0},
    {"tinyGrid3D.g2o", 0, 0, 0},
};

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// What one child process measured (plain data: it crosses a pipe).
struct Run {
  double init_s = 0, solve_s = 0, cold_cpu = 0, warm_cpu = 0, reach_cpu = -1, chi2 = 0;
  int iterations = 0;
  int unused = 0;  // no padding bytes go through the pipe uninitialised
};

/// Runs f in a forked child and returns its Run, or nothing when the child
/// died. The parent's heap never holds a solve, so every child starts cold.
template <typename F>
std::optional<Run> InChild(F f) {
  int fd[2];
  if (pipe(fd) != 0) return std::nullopt;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    close(fd[0]);
    int code = 0;
    try {
      const Run r = f();
      code = write(fd[1], &r, sizeof r) == static_cast<ssize_t>(sizeof r) ? 0 : 3;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pgo_harness: %s\n", e.what());
      code = 4;
    }
    std::fflush(stdout);
    std::_Exit(code);
  }
  close(fd[1]);
  Run r;
  const bool got = read(fd[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // As the avslam program does (core/include/avslam/core/heap.h); --default-heap keeps glibc's.
  bool default_heap = false;
  for (int a = 1; a < argc; ++a) default_heap |= !std::strcmp(argv[a], "--default-heap");
  if (!default_heap) avslam::KeepHeapInHugePages();
  int repeat = 3;
  bool no_sesync = false;
  avslam::PoseGraphOptions options;
  std::vector<std::string> only;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--repeat") && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--sparse") && a + 1 < argc) options.sparse_library = argv[++a];
    else if (!std::strcmp(argv[a], "--postordering")) options.use_postordering = true;
    else if (!std::strcmp(argv[a], "--trust-region") && a + 1 < argc) options.initial_trust_region_radius = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--no-sesync")) no_sesync = true;
    else if (!std::strcmp(argv[a], "--default-heap")) continue;
    else if (!std::strcmp(argv[a], "--files") && a + 1 < argc) {
      std::stringstream ss(argv[++a]);
      std::string f;
      while (std::getline(ss, f, ',')) only.push_back(f);
    }
  }
  const auto dir = avslam::FindDataPath("posegraph");
  if (!dir) {
    std::fprintf(stderr, "pgo_harness: data directory posegraph/ not found (set AVSLAM_DATA)\n");
    return 2;
  }
  std::printf("Pose-graph optimisation: chordal init + Ceres LM (SPARSE_NORMAL_CHOLESKY, 1 thread); "
              "median of %d fresh child processes per file\n"
              "heap: %s\n"
              "solve_s = wall time of ceres::Solve; cold = process CPU time of a child's first solve (what a one-shot\n"
              "`avslam pgo FILE` pays), warm = of its second; the verdict 'ok' uses max(cold, warm) <= GTSAM/2 and\n"
              "chi2 <= GTSAM (1 + 1e-4); cpu_ref = CPU time until the LM iterate first reaches GTSAM's chi2 (1 + 1e-4), cold;\n"
              "one thread (CHOLMOD's OpenMP regions on the caller)\n",
              repeat, avslam::HeapStatus().detail.c_str());
  std::printf("%-28s %6s %6s %8s %8s %8s %8s %8s %13s %13s %9s %4s %8s %8s %5s | %12s %12s %9s %4s\n", "file", "V", "E", "init_s",
              "solve_s", "cold", "warm", "cpu_ref", "chi2_final", "gtsam_chi2", "rel_diff", "it", "gtsam_s", "s/gtsam", "ok",
              "sesync_min", "published", "rel_diff", "it");
  int failures = 0;
  for (const Reference& ref : kFiles) {
    if (!only.empty() && std::find(only.begin(), only.end(), ref.file) == only.end()) continue;
    const std::string path = *dir + "/" + ref.file;
    avslam::PoseGraph original;
    try {
      original = avslam::ReadPoseGraph(path);
    } catch (const avslam::Error& e) {
      std::printf("%-28s read failed: %s\n", ref.file, e.what());
      ++failures;
      continue;
    }
    // Each run is a fresh child process: its first solve is what a one-shot
    // `avslam pgo FILE` pays (cold), its second the same solve again (warm).
    std::vector<double> init_t, solve_t, cold_t, warm_t, reach_t;
    double chi2 = 0.0;
    int iters = 0;
    bool child_failed = false;
    for (int r = 0; r < repeat && !child_failed; ++r) {
      const std::optional<Run> run = InChild([&] {
        Run out;
        // Chordal initialisation and LM from the file's graph; returns the
        // initialisation's wall time.
        auto solve = [&](avslam::PoseGraphResult* res) {
          avslam::PoseGraph g = original;
          const double t0 = Now();
          avslam::InitializeChordal(&g);
          const double init_s = Now() - t0;
          *res = avslam::OptimizePoseGraph(&g, options);
          return init_s;
        };
        avslam::PoseGraphResult cold, warm;
        out.init_s = solve(&cold);
        solve(&warm);
        out.solve_s = cold.solve_s;
        out.cold_cpu = cold.solve_cpu_s;
        out.warm_cpu = warm.solve_cpu_s;
        out.chi2 = cold.final_cost;
        out.iterations = cold.iterations;
        // CPU time until the objective first reaches GTSAM's final chi2 (1e-4).
        for (const auto& [cost, cpu] : cold.trace)
          if (ref.gtsam_chi2 > 0 && cost <= ref.gtsam_chi2 * (1 + 1e-4)) {
            out.reach_cpu = cpu;
            break;
          }
        return out;
      });
      if (!run) {
        child_failed = true;
        break;
      }
      init_t.push_back(run->init_s);
      solve_t.push_back(run->solve_s);
      cold_t.push_back(run->cold_cpu);
      warm_t.push_back(run->warm_cpu);
      if (run->reach_cpu >= 0) reach_t.push_back(run->reach_cpu);
      chi2 = run->chi2;
      iters = run->iterations;
    }
    if (child_failed) {
      std::printf("%-28s the measuring child process failed\n", ref.file);
      ++failures;
      continue;
    }
    const std::optional<Run> rs = no_sesync ? Run{} : InChild([&] {
      avslam::PoseGraph gs = original;
      avslam::InitializeChordal(&gs);
      avslam::PoseGraphOptions so = options;
      so.objective = avslam::PoseGraphObjective::kSeSync;
      so.function_tolerance = 1e-10;  // certified optima: converge fully
      so.max_iterations = 500;
      const avslam::PoseGraphResult res = avslam::OptimizePoseGraph(&gs, so);
      Run out;
      out.chi2 = res.final_cost;
      out.iterations = res.iterations;
      return out;
    });
    if (!rs) {
      std::printf("%-28s the SE-Sync child process failed\n", ref.file);
      ++failures;
      continue;
    }
    const double solve = Median(solve_t), cold = Median(cold_t), warm = Median(warm_t);
    const double cpu = std::max(cold, warm);
    const double rel = ref.gtsam_chi2 > 0 ? (chi2 - ref.gtsam_chi2) / ref.gtsam_chi2 : 0.0;
    const double rel_s = ref.sesync_opt > 0 ? (rs->chi2 - ref.sesync_opt) / ref.sesync_opt : 0.0;
    const bool chi_ok = ref.gtsam_chi2 <= 0 || rel <= 1e-4;
    const bool time_ok = ref.gtsam_s <= 0 || cpu <= 0.5 * ref.gtsam_s;
    const char* ok = ref.gtsam_chi2 <= 0 ? "-" : (chi_ok && time_ok ? "yes" : (chi_ok ? "slow" : "CHI2"));
    char reach[32] = "-";
    if (reach_t.size() == solve_t.size() && !reach_t.empty()) std::snprintf(reach, sizeof reach, "%.4f", Median(reach_t));
    char gchi[32] = "-", gs_[32] = "-", ratio[32] = "-", relc[32] = "-", pub[32] = "-", rels[32] = "-";
    if (ref.gtsam_chi2 > 0) {
      std::snprintf(gchi, sizeof gchi, "%.6g", ref.gtsam_chi2);
      std::snprintf(relc, sizeof relc, "%+.1e", rel);
    }
    if (ref.gtsam_s > 0) {
      std::snprintf(gs_, sizeof gs_, "%.3f", ref.gtsam_s);
      std::snprintf(ratio, sizeof ratio, "%.2f", cpu / ref.gtsam_s);
    }
    if (ref.sesync_opt > 0) {
      std::snprintf(pub, sizeof pub, "%.4g", ref.sesync_opt);
      std::snprintf(rels, sizeof rels, "%+.1e", rel_s);
    }
    std::printf("%-28s %6d %6d %8.4f %8.4f %8.4f %8.4f %8s %13.8g %13s %9s %4d %8s %8s %5s | %12.6g %12s %9s %4d\n", ref.file,
                original.NumVertices(), original.NumEdges(), Median(init_t), solve, cold, warm, reach, chi2, gchi, relc, iters, gs_,
                ratio, ok, rs->chi2, pub, rels, rs->iterations);
    std::fflush(stdout);
  }
  return failures == 0 ? 0 : 1;
}
