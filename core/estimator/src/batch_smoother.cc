#include "avslam/estimator/batch_smoother.h"

#include <ceres/ceres.h>

#include <time.h>

#include <chrono>
#include <map>

#include "avslam/core/ceres_log.h"
#include "avslam/core/error.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/core/time.h"
#include "avslam/estimator/chain_solver.h"

namespace avslam {

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
}  // namespace

BatchSmoother::BatchSmoother(const Config& config, const Calibration& calib) : config_(config), calib_(calib) {
  config_.Validate().ThrowIfError();
  RouteCeresLogging();  // Ceres' glog output into our log sink, never stderr
}

void BatchSmoother::DeadReckon(FactorGraph* graph) const {
  for (size_t i = 1; i < graph->keyframes.size(); ++i) {
    GraphKeyframe* k = graph->keyframes[i].get();
    if (!k->imu_link || !k->pim || k->pim->Result().num_samples == 0) continue;
    const FullState prev = graph->keyframes[i - 1]->State();
    FullState s = k->State();
    s.nav = k->pim->Predict(prev.nav, prev.bias, GravityVector(config_.noise.gravity));
    s.nav.t_ns = k->t_ns;
    s.bias = prev.bias;
    k->SetState(s);
  }
}

BatchResult BatchSmoother::Smooth(FactorGraph* graph, const BatchOptions& options) const {
  BatchResult out;
  if (graph->keyframes.empty()) return out;
  const auto t0 = Clock::now();
  // Keep only the first prior during the build.
  std::vector<std::optional<StatePrior>> saved;
  if (options.only_first_prior) {
    for (size_t i = 1; i < graph->keyframes.size(); ++i) {
      saved.push_back(graph->keyframes[i]->prior);
      graph->keyframes[i]->prior.reset();
    }
  }
  for (size_t i = 1; i < graph->keyframes.size(); ++i) {
    GraphKeyframe* k = graph->keyframes[i].get();
    if (!k->pim) continue;
    const ImuBias b = graph->keyframes[i - 1]->State().bias;
    if (k->pim->NeedsReintegration(b)) k->pim->Reintegrate(b);
  }
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  BuildOptions bo;
  bo.batch = true;
  const BuildResult built = BuildProblem(*graph, config_, calib_, bo, &problem);
  // Reprojections that cannot be evaluated at the start (point behind that
  // camera) would stop Ceres before its first step: leave them out.
  for (const auto& r : built.reprojections) {
    double cost = 0.0;
    if (!problem.EvaluateResidualBlock(r.id, false, &cost, nullptr, nullptr)) problem.RemoveResidualBlock(r.id);
  }
  if (options.only_first_prior)
    for (size_t i = 1; i < graph->keyframes.size(); ++i) graph->keyframes[i]->prior = saved[i - 1];
  out.build_time_s = Seconds(t0, Clock::now());
  out.residual_blocks = problem.NumResidualBlocks();
  out.parameter_blocks = problem.NumParameterBlocks();
  bool solved = false;
  const double cpu0 = ThreadCpuSeconds();
  if (options.chain_solver && built.reprojection_residuals == 0 && built.depth_residuals == 0) {
    const auto t1 = Clock::now();
    std::map<const double*, int> stage_of;
    for (size_t i = 0; i < graph->keyframes.size(); ++i) {
      const GraphKeyframe& k = *graph->keyframes[i];
      for (const double* b : {k.pose.data(), k.vel.data(), k.bias.data()}) stage_of[b] = static_cast<int>(i);
    }
    ChainSolver chain;
    if (chain.FromProblem(problem, stage_of)) {
      ChainSolverOptions co;
      co.max_iterations = config_.solver.batch_max_iterations;
      co.relative_tolerance = config_.solver.function_tolerance;
      const ChainSolverSummary cs = chain.Solve(co);
      out.solve_time_s = Seconds(t1, Clock::now());
      out.usable = cs.usable;
      out.iterations = cs.iterations;
      out.initial_cost = cs.initial_cost;
      out.final_cost = cs.final_cost;
      out.summary = "ChainSolver: " + std::to_string(cs.iterations) + " iterations, cost " +
                    std::to_string(cs.initial_cost) + " -> " + std::to_string(cs.final_cost) + ", " + cs.message;
      out.used_chain_solver = true;
      solved = true;
    }
  }
  if (!solved) {
    ceres::Solver::Options so;
    FillSolverOptions(config_.solver, true, &so);
    ceres::Solver::Summary summary;
    const auto t1 = Clock::now();
    SolveCeres(so, &problem, &summary);
    out.solve_time_s = Seconds(t1, Clock::now());
    out.usable = summary.IsSolutionUsable();
    out.iterations = static_cast<int>(summary.iterations.size()) - 1;
    out.initial_cost = summary.initial_cost;
    out.final_cost = summary.final_cost;
    out.summary = summary.BriefReport();
  }
  out.solve_cpu_s = ThreadCpuSeconds() - cpu0;
  if (options.compute_covariances && out.usable) {
    const auto t2 = Clock::now();
    ceres::Covariance::Options co;
    co.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    co.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const auto& k : graph->keyframes) {
      std::vector<const double*> b = {k->pose.data()};
      if (problem.HasParameterBlock(k->vel.data())) b.push_back(k->vel.data());
      if (problem.HasParameterBlock(k->bias.data())) b.push_back(k->bias.data());
      for (const double* x : b)
        for (const double* y : b)
          if (x <= y) pairs.emplace_back(x, y);
    }
    SerialOpenMpScope serial_cholmod(co.num_threads == 1);
    if (cov.Compute(pairs, &problem)) {
      for (const auto& k : graph->keyframes) {
        std::vector<const double*> b = {k->pose.data()};
        const bool full = problem.HasParameterBlock(k->vel.data()) && problem.HasParameterBlock(k->bias.data());
        if (full) {
          b.push_back(k->vel.data());
          b.push_back(k->bias.data());
        }
        const int n = full ? 15 : 6;
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(n, n);
        Eigen::Matrix<double, 15, 15> C15 = Eigen::Matrix<double, 15, 15>::Zero();
        if (cov.GetCovarianceMatrixInTangentSpace(b, C.data())) C15.topLeftCorner(n, n) = C;
        out.covariances.push_back(C15);
      }
    }
    out.covariance_time_s = Seconds(t2, Clock::now());
  }
  return out;
}

}  // namespace avslam
