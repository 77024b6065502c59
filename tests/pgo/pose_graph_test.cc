// Synthetic pose graphs with a known optimum; reader/writer round trips.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/se2.h"
#include "avslam/estimator/pose_graph.h"
#include "avslam/tools/pose_graph_io.h"
#include "support/data.h"

namespace avslam {
namespace {

// A 2-D grid walk (lawn-mower) with loop closures between neighbouring rows;
// measurements are exact, so the optimum is the truth with chi2 = 0.
PoseGraph Synthetic2D(std::vector<Eigen::Vector3d>* truth) {
  PoseGraph g;
  g.dim = 2;
  const int rows = 6, cols = 10;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int cc = r % 2 == 0 ? c : cols - 1 - c;
      truth->push_back(Eigen::Vector3d(cc * 1.0, r * 1.0, r % 2 == 0 ? 0.0 : M_PI));
    }
  const int n = static_cast<int>(truth->size());
  for (int v = 0; v < n; ++v) {
    g.ids.push_back(100 + 2 * v);  // non-contiguous ids
    g.has_guess.push_back(true);
    g.x2.push_back({0, 0, 0});
  }
  Eigen::Matrix3d info = Eigen::Matrix3d::Identity();
  info(2, 2) = 10;
  for (int v = 0; v + 1 < n; ++v) g.e2.push_back({v, v + 1, BetweenSE2((*truth)[v], (*truth)[v + 1]), info});
  for (int a = 0; a < n; ++a)
    for (int b = a + 2; b < n; ++b)
      if (((*truth)[a].head<2>() - (*truth)[b].head<2>()).norm() < 1.01)
        g.e2.push_back({a, b, BetweenSE2((*truth)[a], (*truth)[b]), info});
  return g;
}

// 5 cm / 0.017 rad Gaussian noise on every planar measurement.
void AddMeasurementNoise(PoseGraph* g, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 0.05);
  for (auto& e : g->e2) e.z += Eigen::Vector3d(n(rng), n(rng), n(rng) / 3);
}

TEST(PoseGraph2D, ChordalThenLmRecoversKnownOptimumFromGarbage) {
  std::vector<Eigen::Vector3d> truth;
  PoseGraph g = Synthetic2D(&truth);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  g.x2[0] = {truth[0][0], truth[0][1], truth[0][2]};
  for (int v = 1; v < g.NumVertices(); ++v) g.x2[v] = {5 * u(rng), 5 * u(rng), u(rng)};  // awful guess
  EXPECT_GT(G2oChi2(g), 100.0);
  InitializeChordal(&g);
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_LT(r.final_cost, 1e-10);
  for (int v = 0; v < g.NumVertices(); ++v) {
    EXPECT_NEAR(g.x2[v][0], truth[v][0], 1e-5);
    EXPECT_NEAR(g.x2[v][1], truth[v][1], 1e-5);
    EXPECT_NEAR(WrapAngle(g.x2[v][2] - truth[v][2]), 0.0, 1e-5);
  }
  EXPECT_NEAR(SeSyncCost(g), 0.0, 1e-9);
}

TEST(PoseGraph2D, NoisyGraphOptimumIsStationaryAndBetterThanTruth) {
  std::vector<Eigen::Vector3d> truth;
  PoseGraph g = Synthetic2D(&truth);
  AddMeasurementNoise(&g, 2);
  for (int v = 0; v < g.NumVertices(); ++v) g.x2[v] = {truth[v][0], truth[v][1], truth[v][2]};
  const double chi2_truth = G2oChi2(g);
  InitializeOdometry(&g);
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_LT(r.final_cost, chi2_truth);
  // Both initialisations reach the same optimum.
  PoseGraph g2 = g;
  InitializeChordal(&g2);
  const PoseGraphResult r2 = OptimizePoseGraph(&g2, PoseGraphOptions());
  EXPECT_NEAR(r.final_cost, r2.final_cost, 1e-6 * r.final_cost);
  // And stays near the truth (noise 5 cm).
  double max_err = 0;
  for (int v = 0; v < g.NumVertices(); ++v)
    max_err = std::max(max_err, (Eigen::Vector2d(g.x2[v][0], g.x2[v][1]) - truth[v].head<2>()).norm());
  EXPECT_LT(max_err, 0.5);
}

TEST(PoseGraph2D, TraceAndSparseLibrariesAgree) {
  std::vector<Eigen::Vector3d> truth;
  PoseGraph g = Synthetic2D(&truth);
  AddMeasurementNoise(&g, 3);
  InitializeOdometry(&g);
  PoseGraph g_eigen = g, g_post = g, g_bad = g;
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  // The trace starts at the initial objective, decreases, ends at the final one.
  ASSERT_GE(r.trace.size(), 2u);
  EXPECT_NEAR(r.trace.front().first, r.initial_cost, 1e-9 * r.initial_cost);
  EXPECT_NEAR(r.trace.back().first, r.final_cost, 1e-9 * r.initial_cost);
  for (size_t k = 1; k < r.trace.size(); ++k) {
    EXPECT_LE(r.trace[k].first, r.trace[k - 1].first);
    EXPECT_GE(r.trace[k].second, r.trace[k - 1].second);
  }
  EXPECT_GT(r.solve_cpu_s, 0.0);
  EXPECT_LE(r.trace.back().second, r.solve_cpu_s);
  // Eigen's sparse Cholesky and CHOLMOD's own ordering reach the same optimum.
  PoseGraphOptions oe;
  oe.sparse_library = "eigen";
  EXPECT_NEAR(OptimizePoseGraph(&g_eigen, oe).final_cost, r.final_cost, 1e-6 * r.final_cost);
  PoseGraphOptions op;
  op.use_postordering = true;
  EXPECT_NEAR(OptimizePoseGraph(&g_post, op).final_cost, r.final_cost, 1e-6 * r.final_cost);
  PoseGraphOptions ob;
  ob.sparse_library = "mkl";
  EXPECT_THROW(OptimizePoseGraph(&g_bad, ob), ConfigError);
}

TEST(PoseGraph3D, ChordalThenLmRecoversKnownOptimum) {
  // Poses on a helix with exact measurements between consecutive poses and
  // between turns.
  PoseGraph g;
  g.dim = 3;
  std::vector<Eigen::Isometry3d> truth;
  const int n = 60;
  for (int v = 0; v < n; ++v) {
    const double a = 2 * M_PI * v / 12.0;
    truth.push_back(MakePose(Eigen::Matrix3d(ExpSO3(Eigen::Vector3d(0.1 * std::sin(a), 0.05, a))),
                             Eigen::Vector3d(3 * std::cos(a), 3 * std::sin(a), 0.2 * v)));
    g.ids.push_back(v);
    g.has_guess.push_back(true);
  }
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int v = 0; v < n; ++v) {
    const Eigen::Quaterniond q = v == 0 ? Eigen::Quaterniond(truth[0].rotation())
                                        : ExpQuat(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Vector3d t = v == 0 ? Eigen::Vector3d(truth[0].translation()) : Eigen::Vector3d(u(rng), u(rng), u(rng));
    g.x3.push_back({q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()});
  }
  auto add = [&](int i, int j) {
    const Eigen::Isometry3d Z = truth[i].inverse() * truth[j];
    PoseGraphEdge3 e;
    e.i = i;
    e.j = j;
    e.q = Eigen::Quaterniond(Z.rotation());
    e.t = Z.translation();
    g.e3.push_back(e);
  };
  for (int v = 0; v + 1 < n; ++v) add(v, v + 1);
  for (int v = 0; v + 12 < n; v += 3) add(v, v + 12);
  InitializeChordal(&g);
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_LT(r.final_cost, 1e-10);
  for (int v = 0; v < n; ++v) {
    const Eigen::Quaterniond q(g.x3[v][3], g.x3[v][0], g.x3[v][1], g.x3[v][2]);
    EXPECT_LT(RotationAngle(q.toRotationMatrix(), truth[v].rotation()), 1e-5);
    EXPECT_LT((Eigen::Vector3d(g.x3[v][4], g.x3[v][5], g.x3[v][6]) - truth[v].translation()).norm(), 1e-5);
  }
}

TEST(PoseGraphIo, G2oRoundTrip2DAnd3D) {
  std::vector<Eigen::Vector3d> truth;
  PoseGraph g = Synthetic2D(&truth);
  for (int v = 0; v < g.NumVertices(); ++v) g.x2[v] = {truth[v][0] + 0.1, truth[v][1], truth[v][2]};
  g.e2[3].information(0, 2) = g.e2[3].information(2, 0) = 0.25;
  const std::string dir = test::ScratchDir("pgo_roundtrip");
  WriteG2o(dir + "/g2.g2o", g);
  const PoseGraph h = ReadPoseGraph(dir + "/g2.g2o");
  ASSERT_EQ(h.dim, 2);
  ASSERT_EQ(h.ids, g.ids);
  ASSERT_EQ(h.e2.size(), g.e2.size());
  for (int v = 0; v < g.NumVertices(); ++v)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(h.x2[v][k], g.x2[v][k]);
  for (size_t k = 0; k < g.e2.size(); ++k) {
    EXPECT_EQ(h.e2[k].i, g.e2[k].i);
    EXPECT_EQ(h.e2[k].j, g.e2[k].j);
    EXPECT_EQ((h.e2[k].z - g.e2[k].z).norm(), 0.0);
    EXPECT_EQ((h.e2[k].information - g.e2[k].information).norm(), 0.0);
  }
  EXPECT_EQ(G2oChi2(h), G2oChi2(g));

  PoseGraph g3;
  g3.dim = 3;
  g3.ids = {0, 1};
  g3.has_guess = {true, true};
  g3.x3 = {{0, 0, 0, 1, 0, 0, 0}, {0.1, 0.2, 0.3, std::sqrt(1 - 0.14), 1, 2, 3}};
  PoseGraphEdge3 e;
  e.i = 0;
  e.j = 1;
  e.q = Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized();
  e.t = Eigen::Vector3d(1, -1, 0.5);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) e.information(r, c) = r == c ? 10.0 + r : 0.1 * (r + c);
  g3.e3.push_back(e);
  WriteG2o(dir + "/g3.g2o", g3);
  const PoseGraph h3 = ReadPoseGraph(dir + "/g3.g2o");
  ASSERT_EQ(h3.dim, 3);
  EXPECT_NEAR((h3.e3[0].information - e.information).norm(), 0.0, 1e-15);
  EXPECT_NEAR(G2oChi2(h3), G2oChi2(g3), 1e-12 * G2oChi2(g3));
}

TEST(PoseGraphIo, EdgesOnlyDenormalsTorotAndMalformed) {
  const std::string dir = test::ScratchDir("pgo_reader");
  {
    std::ofstream f(dir + "/edges.g2o");
    f << "# comment\nEDGE_SE2 0 1 1 0 0 10 6.95e-310 0 10 0 100\nEDGE_SE2 1 2 1 0 1.5707963 10 0 0 10 0 100\n"
         "EDGE_SE2 2 0 0 2 -1.5707963 10 0 0 10 0 100\nFIX 0\nUNKNOWN_TAG 1 2 3\n";
  }
  PoseGraphReadStats stats;
  PoseGraph g = ReadPoseGraph(dir + "/edges.g2o", &stats);
  EXPECT_EQ(g.NumVertices(), 3);
  EXPECT_FALSE(g.AllGuessed());
  EXPECT_EQ(stats.denormals, 1);
  EXPECT_EQ(stats.skipped_lines, 1);
  EXPECT_EQ(g.e2[0].information(0, 1), 0.0);
  InitializeChordal(&g);
  OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_NEAR(G2oChi2(g), 0.0, 1e-9);  // consistent triangle
  {
    std::ofstream f(dir + "/toro.graph");
    // TORO order: xx xy yy tt xt yt
    f << "VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEDGE2 0 1 1 0 0 1 2 3 4 5 6\n";
  }
  const PoseGraph t = ReadPoseGraph(dir + "/toro.graph", &stats);
  EXPECT_EQ(stats.format, "toro");
  Eigen::Matrix3d expect;
  expect << 1, 2, 5, 2, 3, 6, 5, 6, 4;
  EXPECT_EQ((t.e2[0].information - expect).norm(), 0.0);
  {
    std::ofstream f(dir + "/bad.g2o");
    f << "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 abc 1 0 0 1 0 1\n";
  }
  try {
    ReadPoseGraph(dir + "/bad.g2o");
    FAIL() << "malformed line accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "theta");
  }
  {
    std::ofstream f(dir + "/short.g2o");
    f << "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0\n";
  }
  EXPECT_THROW(ReadPoseGraph(dir + "/short.g2o"), InputError);
  {
    std::ofstream f(dir + "/disconnected.g2o");
    f << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n";
  }
  PoseGraph d = ReadPoseGraph(dir + "/disconnected.g2o");
  EXPECT_THROW(InitializeChordal(&d), InputError);
}

TEST(PoseGraphReal, IntelReachesReferenceAndSeSyncOptimum) {
  AVSLAM_REQUIRE_DATA(path, "posegraph/intel.g2o");
  PoseGraph g = ReadPoseGraph(path);
  ASSERT_EQ(g.NumVertices(), 1728);
  ASSERT_EQ(g.NumEdges(), 2512);
  PoseGraph s = g;
  InitializeChordal(&g);
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_LE(r.final_cost, 45.005 * (1 + 1e-4));  // GTSAM 4.2 LM from LAGO
  EXPECT_GT(r.final_cost, 44.0);
  InitializeChordal(&s);
  PoseGraphOptions o;
  o.objective = PoseGraphObjective::kSeSync;
  const PoseGraphResult rs = OptimizePoseGraph(&s, o);
  EXPECT_NEAR(rs.final_cost, 52.35, 0.005);  // SE-Sync certified optimum 5.235e1
}

}  // namespace
}  // namespace avslam

namespace avslam {
namespace {

TEST(PoseGraphReal, Toro3DSphereAndEdgesOnlyManhattan) {
  AVSLAM_REQUIRE_DATA(sphere, "posegraph/sphere_bignoise.graph");
  PoseGraphReadStats stats;
  PoseGraph g = ReadPoseGraph(sphere, &stats);
  EXPECT_EQ(stats.format, "toro");
  EXPECT_EQ(g.dim, 3);
  EXPECT_EQ(g.NumVertices(), 2200);
  EXPECT_EQ(g.NumEdges(), 8647);
  const double chi2_file = G2oChi2(g);
  InitializeChordal(&g);
  EXPECT_LT(G2oChi2(g), chi2_file);
  AVSLAM_REQUIRE_DATA(manhattan, "posegraph/manhattan.g2o");
  PoseGraph m = ReadPoseGraph(manhattan, &stats);
  EXPECT_EQ(stats.missing_guess, 3500);
  InitializeChordal(&m);
  const PoseGraphResult r = OptimizePoseGraph(&m, PoseGraphOptions());
  EXPECT_LE(r.final_cost, 3549.47 * (1 + 1e-4));  // GTSAM 4.2 from LAGO
}

int ThreadsOfThisProcess() {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    (void)entry;
    ++n;
  }
  return n;
}

TEST(PoseGraphReal, OneThreadSolveStartsNoCholmodWorkers) {
  // Debian's CHOLMOD opens 4-thread OpenMP regions in its supernodal
  // factorisation whatever OMP_NUM_THREADS says; a one-thread solve must run
  // them on the caller (core/include/avslam/core/openmp_scope.h). libgomp
  // keeps the workers it starts, so they would still be counted afterwards.
  AVSLAM_REQUIRE_DATA(path, "posegraph/sphere2500.g2o");
  PoseGraph g = ReadPoseGraph(path);
  InitializeChordal(&g);
  const int before = ThreadsOfThisProcess();
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_LE(r.final_cost, 820.73);  // GTSAM 4.2's final chi2 (issue 11)
  EXPECT_EQ(ThreadsOfThisProcess(), before);
}

TEST(PoseGraphReal, ParkingGarageConvergesInGaussNewtonSteps) {
  // An ill-conditioned 3-D graph: with LM's damping at a trust region of
  // 1e6 it crept to the optimum in 14 iterations; the default takes
  // Gauss-Newton steps (PoseGraphOptions::initial_trust_region_radius).
  AVSLAM_REQUIRE_DATA(path, "posegraph/parking-garage.g2o");
  PoseGraph g = ReadPoseGraph(path);
  InitializeChordal(&g);
  const PoseGraphResult r = OptimizePoseGraph(&g, PoseGraphOptions());
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 6);
  EXPECT_LE(r.final_cost, 1.2477);  // GTSAM 4.2's final chi2 (issue 11)
}

TEST(PoseGraphReal, FrhDenormalsFlushed) {
  AVSLAM_REQUIRE_DATA(path, "posegraph/FRH.g2o");
  PoseGraphReadStats stats;
  const PoseGraph g = ReadPoseGraph(path, &stats);
  EXPECT_EQ(stats.denormals, 2820);  // the xt entry of every edge
  for (const auto& e : g.e2) EXPECT_EQ(e.information(0, 2), 0.0);
}

}  // namespace
}  // namespace avslam
