// `avslam pgo FILE`: pose-graph optimisation of a g2o or TORO file.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "avslam/core/error.h"
#include "avslam/core/heap.h"
#include "avslam/estimator/pose_graph.h"
#include "avslam/tools/cli.h"
#include "avslam/tools/pose_graph_io.h"

namespace avslam::cli {
namespace {

const char kHelp[] = R"(usage: avslam pgo FILE [options]

Optimises a pose graph (g2o VERTEX_SE2/EDGE_SE2/VERTEX_SE3:QUAT/EDGE_SE3:QUAT
or TORO VERTEX2/EDGE2/VERTEX3/EDGE3) with Levenberg-Marquardt on Ceres
(SPARSE_NORMAL_CHOLESKY, one thread). Prints the g2o chi2 before and after,
the SE-Sync objective at the solution, iterations and times.

options:
  --init MODE          chordal (default) | odometry | file (the file's vertices;
                       falls back to odometry when the file has none)
  --objective OBJ      g2o (default: the file's chi2) | sesync (SE-Sync's chordal
                       objective, whose global optimum is certified)
  --robust KERNEL      huber | cauchy on every edge (default none)
  --robust-delta D     kernel scale in whitened units (default 1)
  --max-iterations N   LM iteration limit (default 100; 500 with --objective sesync)
  --json FILE          write {"file","vertices","edges","init","chi2_initial",
                       "chi2_final","sesync_cost","iterations","solve_s"}
  --out FILE           write the optimised graph as g2o
  --function-tolerance F  LM stops when the relative cost decrease is below F (default 1e-5,
                         GTSAM's relativeErrorTol; 1e-10 with --objective sesync)
  --trust-region R     initial LM trust region (default 1e10: Gauss-Newton steps,
                       LM's rejection of bad steps kept)
  The solve is single-threaded: CHOLMOD's OpenMP regions run on the calling
  thread (core/include/avslam/core/openmp_scope.h).
  --verbose            print Ceres' full solver report
  --poses FILE         write the optimised poses (id x y theta | id x y z qx qy qz qw)

The program keeps its heap in transparent huge pages (a cold solve pays
fewer page faults); AVSLAM_HUGE_PAGES=0 keeps glibc's default heap
(core/include/avslam/core/heap.h).

examples (D = ../shared/data/posegraph):
  avslam pgo D/intel.g2o
  avslam pgo D/torus3D.g2o --objective sesync
  avslam pgo D/manhattan.g2o --json out.json --out optimised.g2o --poses poses.txt
See docs/pose-graphs.md.
)";

int Run(const std::vector<std::string>& argv) {
  Args args("pgo", argv,
            {{"init", true}, {"objective", true}, {"robust", true}, {"robust-delta", true},
             {"max-iterations", true}, {"json", true}, {"out", true}, {"poses", true}, {"verbose", false}, {"function-tolerance", true},
             {"trust-region", true}});
  if (args.positional().size() != 1) throw UsageError("pgo: expected exactly one FILE (see --help)");
  const std::string path = args.positional()[0];
  const std::string init = args.Get("init", "chordal");
  if (init != "chordal" && init != "odometry" && init != "file")
    throw UsageError("pgo: --init must be chordal, odometry or file");
  PoseGraphOptions options;
  const std::string objective = args.Get("objective", "g2o");
  if (objective == "sesync") {
    // Its optimum is certified: converge fully unless told otherwise.
    options.objective = PoseGraphObjective::kSeSync;
    options.function_tolerance = 1e-10;
    options.max_iterations = 500;
  } else if (objective != "g2o") {
     throw UsageError("pgo: --objective must be g2o or sesync");
  }
  options.robust_kernel = args.Get("robust", "");
  if (!options.robust_kernel.empty() && options.robust_kernel != "huber" && options.robust_kernel != "cauchy")
    throw UsageError("pgo: --robust must be huber or cauchy");
  options.robust_delta = args.GetDouble("robust-delta", 1.0);
  options.max_iterations = static_cast<int>(args.GetInt("max-iterations", options.max_iterations));
  options.function_tolerance = args.GetDouble("function-tolerance", options.function_tolerance);
  options.initial_trust_region_radius = args.GetDouble("trust-region", options.initial_trust_region_radius);
  if (!(options.initial_trust_region_radius > 0.0) || !std::isfinite(options.initial_trust_region_radius))
    throw UsageError("pgo: --trust-region must be a positive finite number");

  PoseGraphReadStats stats;
  PoseGraph graph = ReadPoseGraph(path, &stats);
  const auto t0 = std::chrono::steady_clock::now();
  std::string used_init = init;
  if (init == "chordal") {
    InitializeChordal(&graph);
  } else if (init == "odometry" || !graph.AllGuessed()) {
    InitializeOdometry(&graph);
    used_init = "odometry";
  }
  const double init_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double chi2_initial = G2oChi2(graph);
  const PoseGraphResult r = OptimizePoseGraph(&graph, options);
  const double chi2_final = G2oChi2(graph);
  const double sesync = SeSyncCost(graph);

  std::printf("file         %s (%s, %d-D)\n", path.c_str(), stats.format.c_str(), graph.dim);
  std::printf("vertices     %d   edges %d\n", graph.NumVertices(), graph.NumEdges());
  std::printf("init         %s (%.4f s)\n", used_init.c_str(), init_s);
  std::printf("objective    %s\n", objective.c_str());
  std::printf("chi2 initial %.8g\n", chi2_initial);
  std::printf("chi2 final   %.8g\n", chi2_final);
  std::printf("sesync cost  %.8g\n", sesync);
  std::printf("iterations   %d   solve %.4f s   %s\n", r.iterations, r.solve_s, r.converged ? "converged" : "NOT converged");

  if (args.Has("verbose")) std::printf("heap         %s\n%s\n", HeapStatus().detail.c_str(), r.report.c_str());
  if (args.Has("json")) {
    // Exactly the keys of issue 11; the initialisation time is on stdout.
    nlohmann::json j = {{"file", path},
                        {"vertices", graph.NumVertices()},
                        {"edges", graph.NumEdges()},
                        {"init", used_init},
                        {"chi2_initial", chi2_initial},
                        {"chi2_final", chi2_final},
                        {"sesync_cost", sesync},
                        {"iterations", r.iterations},
                        {"solve_s", r.solve_s}};
    std::ofstream out(args.Get("json"));
    if (!out) throw InputError(args.Get("json"), 0, "", "cannot open for writing");
    out << j.dump(2) << "\n";
  }
  if (args.Has("out")) WriteG2o(args.Get("out"), graph);
  if (args.Has("poses")) WritePoses(args.Get("poses"), graph);
  return kExitOk;
}

const Registrar kRegistrar({"pgo", "pose-graph optimisation of g2o / TORO files", kHelp, Run});

}  // namespace
}  // namespace avslam::cli
