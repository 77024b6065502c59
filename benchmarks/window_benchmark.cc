// Workloads W2-W4 of docs benchmark-workloads.md (../shared/docs):
//   W2  batch smoothing of the imu_chain (N = 1000, 5000), LM to convergence:
//       BatchSmoother on its ChainSolver path (chain_solver:1) and on
//       ceres::Solve (chain_solver:0);
//   W3  1 s (10-keyframe) fixed-lag window with marginalisation, one keyframe
//       per update (FixedLagSmoother), per-update wall and CPU time;
//   W4  visual-inertial window: 10 keyframes, 150 inverse-depth landmarks
//       (~650 reprojection residuals, Cauchy), 9 IMU factors, a
//       marginalisation prior, DENSE_SCHUR, 8 iterations.
// Ceres runs single-threaded. Every benchmark is repeated (5 repetitions);
// Google Benchmark prints mean/median/stddev and the min/max added below.
// Accuracy figures are counters (RMS errors, final cost, iterations).
#include <benchmark/benchmark.h>
#include <time.h>
#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "avslam/core/lie.h"
#include "avslam/core/marginalization.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/core/time.h"
#include "avslam/estimator/batch_smoother.h"
#include "avslam/estimator/factor_graph.h"
#include "avslam/estimator/fixed_lag_smoother.h"
#include "avslam/factors/imu_preintegration.h"
#include "avslam/tools/data_dir.h"

namespace avslam {
namespace {

using Clock = std::chrono::steady_clock;
double Sec(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// ---------------------------------------------------------------------------
// The imu_chain data.
struct ChainData {
  struct Imu {
    double dt;
    Eigen::Vector3d a, g;
  };
  struct Kf {
    double t;
    Eigen::Vector3d p, v, p0, v0, gps;
    Eigen::Quaterniond q, q0;
    bool has_gps;
  };
  std::vector<Imu> imu;
  std::vector<Kf> kf;
  bool ok = false;
};

std::vector<double> SplitCsv(const std::string& line) {
  std::vector<double> v;
  std::stringstream ss(line);
  std::string x;
  while (std::getline(ss, x, ',')) v.push_back(std::stod(x));
  return v;
}

const ChainData& Chain() {
  static ChainData d = [] {
    ChainData c;
    auto dir = FindDataPath("benchmarks/imu_chain");
    if (!dir) return c;
    std::ifstream fi(*dir + "/imu.csv"), fk(*dir + "/keyframes.csv");
    std::string line;
    while (std::getline(fi, line)) {
      if (line.empty() || line[0] == '#') continue;
      auto v = SplitCsv(line);
      c.imu.push_back({v[2], Eigen::Vector3d(v[3], v[4], v[5]), Eigen::Vector3d(v[6], v[7], v[8])});
    }
    while (std::getline(fk, line)) {
      if (line.empty() || line[0] == '#') continue;
      auto v = SplitCsv(line);
      ChainData::Kf k;
      k.t = v[1];
      k.p = Eigen::Vector3d(v[2], v[3], v[4]);
      k.v = Eigen::Vector3d(v[5], v[6], v[7]);
      k.q = Eigen::Quaterniond(v[8], v[9], v[10], v[11]).normalized();
      k.p0 = Eigen::Vector3d(v[12], v[13], v[14]);
      k.v0 = Eigen::Vector3d(v[15], v[16], v[17]);
      k.q0 = Eigen::Quaterniond(v[18], v[19], v[20], v[21]).normalized();
      k.has_gps = v[22] != 0.0;
      k.gps = Eigen::Vector3d(v[23], v[24], v[25]);
      c.kf.push_back(k);
    }
    c.ok = c.kf.size() >= 5000 && c.imu.size() >= 49990;
    return c;
  }();
  return d;
}

ImuNoise ChainNoise() {
  ImuNoise n;
  n.accel_noise_density = 2.0e-3;
  n.gyro_noise_density = 1.6968e-4;
  n.accel_random_walk = 3.0e-3;
  n.gyro_random_walk = 1.9393e-5;
  return n;
}

Config ChainConfig() {
  Config c;
  c.noise.imu = ChainNoise();
  c.noise.gravity = 9.81;
  c.solver.num_threads = 1;
  c.solver.batch_linear_solver = "SPARSE_NORMAL_CHOLESKY";  // used only by the Ceres comparison
  c.solver.batch_max_iterations = 100;
  c.solver.function_tolerance = 1e-5;  // GTSAM LM relativeErrorTol
  c.solver.parameter_tolerance = 1e-8;
  // Ceres path only: start near Gauss-Newton. Ceres scales LM damping by
  // diag(J^T J); the bias random-walk diagonals (~1e10) would otherwise damp
  // the weakly observed common bias direction (10 iterations at 1e8, and a
  // fixed-lag window with 2 iterations per update dead-reckons away).
  c.solver.initial_trust_region_radius = 1e16;
  return c;
}

StatePrior ChainPrior0(const ChainData::Kf& k) {
  StatePrior p;
  p.value.nav.R_W_B = k.q.toRotationMatrix();
  p.value.nav.p_W = k.p;
  p.value.nav.v_W = k.v;
  for (int i = 0; i < 3; ++i) {
    p.sigmas[i] = 0.01;
    p.sigmas[3 + i] = 0.1;
    p.sigmas[6 + i] = 0.1;
    p.sigmas[9 + i] = 0.01;
    p.sigmas[12 + i] = 0.1;
  }
  return p;
}

std::shared_ptr<ImuPreintegration> ChainPim(size_t j) {  // samples between kf j and j+1
  ImuPreintegrationOptions o;
  auto pim = std::make_shared<ImuPreintegration>(ChainNoise(), ImuBias(), o);
  const auto& c = Chain();
  for (size_t s = 10 * j; s < 10 * j + 10; ++s) pim->Integrate(c.imu[s].g, c.imu[s].a, c.imu[s].dt);
  return pim;
}

void AddChainKeyframe(FactorGraph* g, size_t j) {
  const auto& c = Chain();
  auto kf = std::make_unique<GraphKeyframe>();
  kf->id = static_cast<long>(j);
  kf->t_ns = SecToNs(c.kf[j].t);
  FullState s;
  s.nav.R_W_B = c.kf[j].q0.toRotationMatrix();
  s.nav.p_W = c.kf[j].p0;
  s.nav.v_W = c.kf[j].v0;
  kf->SetState(s);
  if (j == 0) kf->prior = ChainPrior0(c.kf[0]);
  if (j > 0) {
    kf->pim = ChainPim(j - 1);
    kf->imu_link = true;
  }
  if (c.kf[j].has_gps) kf->position_prior = std::make_pair(c.kf[j].gps, 1.0);
  g->keyframes.push_back(std::move(kf));
}

struct ChainErrors {
  double p = 0, r_deg = 0, v = 0;
};
ChainErrors ChainRms(const FactorGraph& g, size_t n) {
  const auto& c = Chain();
  ChainErrors e;
  for (size_t j = 0; j < n; ++j) {
    const FullState s = g.keyframes[j]->State();
    e.p += (s.nav.p_W - c.kf[j].p).squaredNorm();
    e.v += (s.nav.v_W - c.kf[j].v).squaredNorm();
    const double a = RotationAngle(s.nav.R_W_B, c.kf[j].q.toRotationMatrix()) * 180.0 / M_PI;
    e.r_deg += a * a;
  }
  e.p = std::sqrt(e.p / n);
  e.v = std::sqrt(e.v / n);
  e.r_deg = std::sqrt(e.r_deg / n);
  return e;
}

void AddMinMax(benchmark::internal::Benchmark* b) {
  b->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
  b->ComputeStatistics("max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });
}

// ---------------------------------------------------------------------------
// W2: batch smoothing, solve timed (build reported as a counter).
void BM_W2_BatchImuChain(benchmark::State& state) {
  if (!Chain().ok) {
    state.SkipWithError("imu_chain data not found (set AVSLAM_DATA)");
    return;
  }
  const size_t n = static_cast<size_t>(state.range(0));
  const Config cfg = ChainConfig();
  BatchOptions bopt;
  bopt.chain_solver = state.range(1) != 0;  // 0: ceres::Solve, SPARSE_NORMAL_CHOLESKY on SuiteSparse
  for (auto _ : state) {
    const auto t0 = Clock::now();
    FactorGraph g;
    for (size_t j = 0; j < n; ++j) AddChainKeyframe(&g, j);
    const double prep = Sec(t0, Clock::now());
    BatchSmoother smoother(cfg, Calibration());
    const BatchResult r = smoother.Smooth(&g, bopt);
    state.SetIterationTime(r.solve_time_s);
    const ChainErrors e = ChainRms(g, n);
    const FullState last = g.keyframes[n - 1]->State();
    state.counters["build_ms"] = 1e3 * (prep + r.build_time_s);
    state.counters["solve_cpu_ms"] = 1e3 * r.solve_cpu_s;
    state.counters["iterations"] = r.iterations;
    state.counters["final_cost"] = r.final_cost;
    state.counters["rms_p_m"] = e.p;
    state.counters["rms_r_deg"] = e.r_deg;
    state.counters["rms_v_mps"] = e.v;
    state.counters["last_ba_x"] = last.bias.accel.x();
    state.counters["last_bg_z"] = last.bias.gyro.z();
  }
}
BENCHMARK(BM_W2_BatchImuChain)
    ->ArgNames({"n", "chain_solver"})
    ->Args({1000, 1})
    ->Args({5000, 1})
    ->Args({1000, 0})
    ->Args({5000, 0})
    ->Iterations(1)
    ->Repetitions(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Apply(AddMinMax);

// ---------------------------------------------------------------------------
// W3: fixed-lag window of 10 keyframes fed one keyframe per update, new
// values predicted by the IMU from the last estimate (FixedLagSmoother).
// Per-update times are wall clock and CPU (this thread); the benchmark's own
// time is the p95 wall time.
double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

void BM_W3_FixedLagImuChain(benchmark::State& state) {
  if (!Chain().ok) {
    state.SkipWithError("imu_chain data not found (set AVSLAM_DATA)");
    return;
  }
  const size_t n = static_cast<size_t>(state.range(0));
  const Config cfg = ChainConfig();
  FixedLagOptions fo;
  // window 0: full smoothing (nothing marginalised, the whole chain
  // re-linearised per update: W3 (b)).
  fo.window = state.range(2) > 0 ? static_cast<int>(state.range(2)) : static_cast<int>(n) + 1;
  fo.max_iterations = static_cast<int>(state.range(1));
  fo.relative_tolerance = 1e-5;
  const auto& c = Chain();
  for (auto _ : state) {
    FixedLagSmoother smoother(cfg, Calibration(), fo);
    FactorGraph scratch;
    std::vector<double> wall, cpu;
    double err_p = 0.0, err_r = 0.0, iters = 0.0;
    for (size_t j = 0; j < n; ++j) {
      AddChainKeyframe(&scratch, j);  // untimed: reading the data and preintegrating
      std::unique_ptr<GraphKeyframe> kf = std::move(scratch.keyframes.back());
      scratch.keyframes.clear();
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuSeconds();
      smoother.AddKeyframe(std::move(kf));
      const FixedLagUpdate u = smoother.Update();
      cpu.push_back(ThreadCpuSeconds() - c0);
      wall.push_back(Sec(t0, Clock::now()));
      iters += u.iterations;
      const FullState s = smoother.graph().keyframes.back()->State();
      err_p += (s.nav.p_W - c.kf[j].p).squaredNorm();
      const double a = RotationAngle(s.nav.R_W_B, c.kf[j].q.toRotationMatrix()) * 180.0 / M_PI;
      err_r += a * a;
    }
    double total = 0.0, cpu_total = 0.0;
    for (double t : wall) total += t;
    for (double t : cpu) cpu_total += t;
    state.SetIterationTime(Percentile(wall, 0.95));
    state.counters["median_ms"] = 1e3 * Percentile(wall, 0.5);
    state.counters["p95_ms"] = 1e3 * Percentile(wall, 0.95);
    state.counters["cpu_median_ms"] = 1e3 * Percentile(cpu, 0.5);
    state.counters["cpu_p95_ms"] = 1e3 * Percentile(cpu, 0.95);
    state.counters["total_s"] = total;
    state.counters["cpu_total_s"] = cpu_total;
    state.counters["mean_iterations"] = iters / static_cast<double>(n);
    state.counters["newest_rms_p_m"] = std::sqrt(err_p / static_cast<double>(n));
    state.counters["newest_rms_r_deg"] = std::sqrt(err_r / static_cast<double>(n));
  }
}
BENCHMARK(BM_W3_FixedLagImuChain)
    ->ArgNames({"n", "max_iterations", "window"})
    ->Args({1000, 2, 10})
    ->Args({1000, 10, 10})
    ->Args({5000, 2, 10})
    ->Args({1000, 2, 0})
    ->Iterations(1)
    ->Repetitions(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Apply(AddMinMax);

// ---------------------------------------------------------------------------
// W4: one visual-inertial window. A car drives a circle (radius 100 m,
// 10 m/s); 11 keyframes at 10 Hz; the first is marginalised into the prior
// (untimed set-up), then the window of 10 is solved.
struct ViWindow {
  FactorGraph graph;
  Calibration calib;
  std::shared_ptr<LinearizedPrior> prior;
  int residuals = 0;
};

NavState CircleState(double t) {
  const double r = 100.0, w = 0.1;  // 10 m/s
  NavState s;
  s.t_ns = SecToNs(t);
  s.p_W = Eigen::Vector3d(r * std::sin(w * t), r * (1.0 - std::cos(w * t)), 0.0);
  s.v_W = Eigen::Vector3d(r * w * std::cos(w * t), r * w * std::sin(w * t), 0.0);
  s.R_W_B = RotationFromRpy(0.0, 0.0, w * t);
  return s;
}

void MakeViWindow(ViWindow* out, unsigned seed, bool with_marg_kf) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Calibration& calib = out->calib;
  calib.T_B_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera looks along body x
  const ImuNoise noise;
  Config cfg;
  const int K = with_marg_kf ? 11 : 10;
  const double w = 0.1;
  // Keyframes with slightly perturbed states.
  for (int i = 0; i < K; ++i) {
    auto kf = std::make_unique<GraphKeyframe>();
    kf->id = i;
    const double t = 0.1 * i;
    kf->t_ns = SecToNs(t);
    FullState s;
    s.nav = CircleState(t);
    s.nav.p_W += 0.05 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    s.nav.R_W_B = s.nav.R_W_B * ExpSO3(0.002 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    kf->SetState(s);
    kf->camera = true;
    if (i == 0) {
      StatePrior p;
      p.value.nav = CircleState(0.0);
      p.sigmas.setConstant(0.01);
      kf->prior = p;
    }
    if (i > 0) {
      auto pim = std::make_shared<ImuPreintegration>(noise, ImuBias());
      for (int k = 0; k < 10; ++k) {
        const double tk = 0.1 * (i - 1) + 0.01 * k + 0.005;
        const NavState st = CircleState(tk);
        const Eigen::Vector3d a_W(-100.0 * w * w * std::sin(w * tk), 100.0 * w * w * std::cos(w * tk), 0.0);
        const Eigen::Vector3d f = st.R_W_B.transpose() * (a_W - GravityVector(9.81));
        pim->Integrate(Eigen::Vector3d(0, 0, w) + 1.7e-3 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)),
                       f + 0.02 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)), 0.01);
      }
      kf->pim = pim;
      kf->imu_link = true;
    }
    out->graph.keyframes.push_back(std::move(kf));
  }
  // 150 landmarks (+ those hosted in the marginalised keyframe), each seen
  // from its host and the following 2-9 keyframes, 5-40 m ahead.
  const int n_lm = with_marg_kf ? 180 : 150;
  std::uint64_t fid = 0;
  for (int l = 0; l < n_lm; ++l) {
    const int host = (with_marg_kf && l >= 150) ? 0 : (with_marg_kf ? 1 : 0) + static_cast<int>(uni(rng) * 3);
    const int span = 3 + static_cast<int>(uni(rng) * 8);  // 3..10 keyframes
    GraphKeyframe* h = out->graph.keyframes[host].get();
    const NavState hs = CircleState(0.1 * host);
    const Eigen::Vector3d p_C(8.0 * (uni(rng) - 0.5) * 2, 3.0 * (uni(rng) - 0.5) * 2, 5.0 + 35.0 * uni(rng));
    const Eigen::Vector3d p_W = hs.T_W_B() * (calib.T_B_C * p_C);
    auto lm = std::make_unique<GraphLandmark>();
    lm->key = fid;
    lm->feature_id = fid;
    lm->host_id = host;
    lm->initialized = true;
    int seen = 0;
    for (int i = host; i < K && i < host + span; ++i) {
      const NavState st = CircleState(0.1 * i);
      const Eigen::Vector3d pc = (st.T_W_B() * calib.T_B_C).inverse() * p_W;
      Eigen::Vector2d uv;
      if (!calib.camera.Project(pc, &uv) || !calib.camera.InImage(uv, 2.0)) break;
      uv += Eigen::Vector2d(n01(rng), n01(rng));
      out->graph.keyframes[i]->observations[fid] = uv;
      if (i == host) {
        lm->uv_host = uv;
        const Eigen::Vector2d xn((uv.x() - calib.camera.cx) / calib.camera.fx, (uv.y() - calib.camera.cy) / calib.camera.fy);
        lm->bearing = Eigen::Vector3d(xn.x(), xn.y(), 1.0);
      }
      ++seen;
    }
    lm->inv_depth = 1.0 / (p_C.z() * (1.0 + 0.05 * n01(rng)));
    if (seen >= 2) out->graph.landmarks[fid] = std::move(lm);
    for (auto& k : out->graph.keyframes)
      if (seen < 2) k->observations.erase(fid);
    (void)h;
    ++fid;
  }
  if (with_marg_kf) {
    // Marginalise keyframe 0 (and its landmarks) into the prior.
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    BuildOptions bo;
    BuildProblem(out->graph, cfg, calib, bo, &problem);
    GraphKeyframe* k0 = out->graph.keyframes[0].get();
    std::vector<double*> blocks = {k0->pose.data(), k0->vel.data(), k0->bias.data()};
    for (auto& [key, lm] : out->graph.landmarks)
      if (lm->host_id == 0 && problem.HasParameterBlock(&lm->inv_depth)) blocks.push_back(&lm->inv_depth);
    MarginalizationOptions mo;
    mo.skip_failed_residuals = true;
    Marginalizer m(mo);
    m.AddFromProblem(problem, blocks);
    LinearizedPrior p;
    if (m.Marginalize(&p)) out->prior = std::make_shared<LinearizedPrior>(std::move(p));
    for (auto& [key, lm] : out->graph.landmarks)
      if (lm->host_id == 0) lm->retired = true;
    k0->prior.reset();
  }
}

// Where one W4 update's time goes (seconds): the problem build, Ceres'
// solve (and, of it, the preprocessor, the residual and Jacobian
// evaluations and the linear solver), the marginalisation and the problem's
// destruction.
struct ViPhases {
  double build = 0, solve = 0, preprocess = 0, residuals = 0, jacobians = 0, linear = 0, marg = 0, teardown = 0;
};

// One window update: build + solve (8 iterations, DENSE_SCHUR); with_marg
// adds the marginalisation of the oldest keyframe and its landmarks.
void ViUpdate(ViWindow* w, bool with_marg, const std::string& window_solver, int* residuals, double* cost,
              ViPhases* ph) {
  Config cfg;
  cfg.solver.window_solver = window_solver;
  cfg.solver.linear_solver = "DENSE_SCHUR";
  cfg.solver.max_iterations = 8;
  cfg.solver.max_time_s = 10.0;
  cfg.solver.function_tolerance = 1e-12;
  cfg.solver.gradient_tolerance = 1e-14;
  cfg.solver.parameter_tolerance = 1e-14;
  auto t = Clock::now();
  auto lap = [&t](double* into) {
    const auto now = Clock::now();
    *into = Sec(t, now);
    t = now;
  };
  {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    BuildOptions bo;
    bo.first = w->prior ? 1 : 0;
    bo.marginalization_prior = w->prior;
    const BuildResult br = BuildProblem(w->graph, cfg, w->calib, bo, &problem);
    *residuals = br.reprojection_residuals;
    lap(&ph->build);
    if (window_solver == "schur") {
      *cost = SolveWindow(cfg.solver, br.landmarks > 0, &problem).final_cost;  // as the Estimator solves its window
      lap(&ph->solve);
    } else {
      ceres::Solver::Options so;
      FillSolverOptions(cfg.solver, false, &so);
      ceres::Solver::Summary sum;
      SolveCeres(so, &problem, &sum);
      *cost = sum.final_cost;
      lap(&ph->solve);
      ph->preprocess = sum.preprocessor_time_in_seconds;
      ph->residuals = sum.residual_evaluation_time_in_seconds;
      ph->jacobians = sum.jacobian_evaluation_time_in_seconds;
      ph->linear = sum.linear_solver_time_in_seconds;
    }
    if (with_marg) {
      GraphKeyframe* old = w->graph.keyframes[bo.first].get();
      std::vector<double*> blocks = {old->pose.data(), old->vel.data(), old->bias.data()};
      for (auto& [key, lm] : w->graph.landmarks)
        if (!lm->retired && lm->host_id == old->id && problem.HasParameterBlock(&lm->inv_depth))
          blocks.push_back(&lm->inv_depth);
      MarginalizationOptions mo;
      mo.skip_failed_residuals = true;
      Marginalizer m(mo);
      m.AddFromProblem(problem, blocks);
      LinearizedPrior p;
      benchmark::DoNotOptimize(m.Marginalize(&p));
      lap(&ph->marg);
    }
  }
  lap(&ph->teardown);
}

double MedianMs(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return 1e3 * v[v.size() / 2];
}

void BM_W4_ViWindow(benchmark::State& state) {
  const bool with_marg = state.range(0) != 0;
  const std::string solver = state.range(1) == 0 ? "schur" : "ceres";
  int residuals = 0;
  double cost = 0.0;
  unsigned seed = 1;
  std::vector<double> times;
  std::vector<ViPhases> phases;
  for (auto _ : state) {
    state.PauseTiming();
    ViWindow w;
    MakeViWindow(&w, seed++, true);
    state.ResumeTiming();
    const auto t0 = Clock::now();
    ViPhases ph;
    ViUpdate(&w, with_marg, solver, &residuals, &cost, &ph);
    times.push_back(Sec(t0, Clock::now()));
    phases.push_back(ph);
  }
  std::sort(times.begin(), times.end());
  state.counters["reprojection_residuals"] = residuals;
  state.counters["final_cost"] = cost;
  if (!times.empty()) {
    state.counters["median_ms"] = 1e3 * times[times.size() / 2];
    state.counters["p95_ms"] = 1e3 * times[static_cast<size_t>(0.95 * (times.size() - 1))];
  }
  auto median_of = [&](double ViPhases::*f) {
    std::vector<double> v;
    for (const ViPhases& p : phases) v.push_back(p.*f);
    return MedianMs(v);
  };
  state.counters["build_ms"] = median_of(&ViPhases::build);
  state.counters["solve_ms"] = median_of(&ViPhases::solve);
  state.counters["ceres_preprocess_ms"] = median_of(&ViPhases::preprocess);
  state.counters["ceres_residual_ms"] = median_of(&ViPhases::residuals);
  state.counters["ceres_jacobian_ms"] = median_of(&ViPhases::jacobians);
  state.counters["ceres_linear_ms"] = median_of(&ViPhases::linear);
  state.counters["marg_ms"] = median_of(&ViPhases::marg);
  state.counters["teardown_ms"] = median_of(&ViPhases::teardown);
}
// ceres 0: SchurSolver (the Estimator's default, solver.window_solver
// "schur"), 1: ceres::Solve.
BENCHMARK(BM_W4_ViWindow)
    ->ArgNames({"with_marginalization", "ceres"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Iterations(20)
    ->Repetitions(5)
    ->Unit(benchmark::kMillisecond)
    ->Apply(AddMinMax);

}  // namespace
}  // namespace avslam

BENCHMARK_MAIN();
