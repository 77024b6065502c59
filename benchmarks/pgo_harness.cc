// Pose-graph benchmark table: every bundled file, chordal initialisation then
// LM on the g2o objective, and separately LM on the SE-Sync objective, next
// to the GTSAM 4.2.0 reference (issue 11) and SE-Sync's certified optima
// (Rosen et al., IJRR 2019, Tables 1-2; posegraph/SOURCE.md).
//
// usage: pgo_harness [--repeat N] [--files a.g2o,b.g2o] [--sparse suitesparse|eigen|cxsparse]
//                    [--postordering] [--no-sesync]   (median solve time of N runs)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "avslam/core/error.h"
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

}  // namespace

int main(int argc, char** argv) {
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
              "median of %d runs\n"
              "solve_s = wall time of ceres::Solve, cpu_s = process CPU time of the solve (the verdict 'ok'\n"
              "uses cpu_s <= GTSAM/2 and chi2 <= GTSAM (1 + 1e-4); the machine is shared, so wall > cpu);\n"
              "cpu_ref = CPU time until the LM iterate first reaches GTSAM's chi2 (1 + 1e-4); one thread (CHOLMOD's OpenMP regions on the caller)\n", repeat);
  std::printf("%-28s %6s %6s %8s %8s %8s %8s %13s %13s %9s %4s %8s %8s %5s | %12s %12s %9s %4s\n", "file", "V", "E", "init_s",
              "solve_s", "cpu_s", "cpu_ref", "chi2_final", "gtsam_chi2", "rel_diff", "it", "gtsam_s", "s/gtsam", "ok", "sesync_min",
              "published", "rel_diff", "it");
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
    std::vector<double> init_t, solve_t, cpu_t, reach_t;
    double chi2 = 0.0;
    int iters = 0;
    for (int r = 0; r < repeat; ++r) {
      avslam::PoseGraph g = original;
      const double t0 = Now();
      avslam::InitializeChordal(&g);
      init_t.push_back(Now() - t0);
      const avslam::PoseGraphResult res = avslam::OptimizePoseGraph(&g, options);
      cpu_t.push_back(res.solve_cpu_s);
      // CPU time until the objective first reaches GTSAM's final chi2 (1e-4).
      for (const auto& [cost, cpu] : res.trace)
        if (ref.gtsam_chi2 > 0 && cost <= ref.gtsam_chi2 * (1 + 1e-4)) {
          reach_t.push_back(cpu);
          break;
        }
      solve_t.push_back(res.solve_s);
      chi2 = res.final_cost;
      iters = res.iterations;
    }
    avslam::PoseGraph gs = original;
    avslam::InitializeChordal(&gs);
    avslam::PoseGraphOptions so = options;
    so.objective = avslam::PoseGraphObjective::kSeSync;
    so.function_tolerance = 1e-10;  // certified optima: converge fully
    so.max_iterations = 500;
    const avslam::PoseGraphResult rs = no_sesync ? avslam::PoseGraphResult() : avslam::OptimizePoseGraph(&gs, so);
    const double solve = Median(solve_t), cpu = Median(cpu_t);
    const double rel = ref.gtsam_chi2 > 0 ? (chi2 - ref.gtsam_chi2) / ref.gtsam_chi2 : 0.0;
    const double rel_s = ref.sesync_opt > 0 ? (rs.final_cost - ref.sesync_opt) / ref.sesync_opt : 0.0;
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
    std::printf("%-28s %6d %6d %8.4f %8.4f %8.4f %8s %13.8g %13s %9s %4d %8s %8s %5s | %12.6g %12s %9s %4d\n", ref.file,
                original.NumVertices(), original.NumEdges(), Median(init_t), solve, cpu, reach, chi2, gchi, relc, iters, gs_,
                ratio, ok, rs.final_cost, pub, rels, rs.iterations);
    std::fflush(stdout);
  }
  return failures == 0 ? 0 : 1;
}
