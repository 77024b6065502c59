#include "avslam/estimator/factor_graph.h"

#include <ceres/loss_function.h>

#include <algorithm>
#include <memory>

#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/estimator/schur_solver.h"
#include "avslam/factors/imu_factor.h"
#include "avslam/factors/marginalization_prior_factor.h"
#include "factor_adapters.h"

namespace avslam {

FullState GraphKeyframe::State() const {
  FullState s;
  s.nav.t_ns = t_ns;
  Eigen::Quaterniond q(pose[3], pose[0], pose[1], pose[2]);
  s.nav.R_W_B = q.normalized().toRotationMatrix();
  s.nav.p_W = Eigen::Vector3d(pose[4], pose[5], pose[6]);
  s.nav.v_W = Eigen::Vector3d(vel[0], vel[1], vel[2]);
  s.bias.gyro = Eigen::Vector3d(bias[0], bias[1], bias[2]);
  s.bias.accel = Eigen::Vector3d(bias[3], bias[4], bias[5]);
  return s;
}

void GraphKeyframe::SetState(const FullState& s) {
  Eigen::Quaterniond q(s.nav.R_W_B);
  q.normalize();
  pose = {q.x(), q.y(), q.z(), q.w(), s.nav.p_W.x(), s.nav.p_W.y(), s.nav.p_W.z()};
  vel = {s.nav.v_W.x(), s.nav.v_W.y(), s.nav.v_W.z()};
  bias = {s.bias.gyro.x(), s.bias.gyro.y(), s.bias.gyro.z(), s.bias.accel.x(), s.bias.accel.y(), s.bias.accel.z()};
}

Eigen::Vector3d GraphLandmark::PointW(const GraphKeyframe& host, const Eigen::Isometry3d& T_B_C) const {
  const FullState s = host.State();
  const Eigen::Vector3d p_C = bearing / inv_depth;
  return s.nav.T_W_B() * (T_B_C * p_C);
}

GraphKeyframe* FactorGraph::Find(long id) {
  // keyframes are sorted by id
  auto it = std::lower_bound(keyframes.begin(), keyframes.end(), id,
                             [](const std::unique_ptr<GraphKeyframe>& k, long v) { return k->id < v; });
  if (it == keyframes.end() || (*it)->id != id) return nullptr;
  return it->get();
}
const GraphKeyframe* FactorGraph::Find(long id) const { return const_cast<FactorGraph*>(this)->Find(id); }

std::vector<std::uint64_t> LandmarksTouching(const FactorGraph& graph, const GraphKeyframe& kf,
                                             const std::vector<std::uint64_t>& keys) {
  std::vector<std::uint64_t> out;
  for (std::uint64_t key : keys) {
    auto it = graph.landmarks.find(key);
    if (it == graph.landmarks.end() || it->second->retired) continue;
    const GraphLandmark& lm = *it->second;
    if (lm.host_id == kf.id || kf.observations.count(lm.feature_id)) out.push_back(key);
  }
  return out;
}

const ceres::Manifold* PoseManifoldInstance() {
  static const PoseManifold kManifold;
  return &kManifold;
}

void FillSolverOptions(const SolverConfig& c, bool batch, ceres::Solver::Options* o) {
  const std::string ls = batch ? c.batch_linear_solver : c.linear_solver;
  ceres::StringToLinearSolverType(ls, &o->linear_solver_type);
  ceres::StringToTrustRegionStrategyType(c.trust_region, &o->trust_region_strategy_type);
  o->max_num_iterations = batch ? c.batch_max_iterations : c.max_iterations;
  o->max_solver_time_in_seconds = batch ? 1e6 : c.max_time_s;
  o->num_threads = c.num_threads;
  o->function_tolerance = c.function_tolerance;
  o->gradient_tolerance = c.gradient_tolerance;
  o->parameter_tolerance = c.parameter_tolerance;
  o->initial_trust_region_radius = c.initial_trust_region_radius;
  o->sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o->logging_type = ceres::SILENT;
  o->minimizer_progress_to_stdout = false;
}

WindowSolveResult SolveWindow(const SolverConfig& c, bool has_landmarks, ceres::Problem* problem) {
  WindowSolveResult out;
  ceres::Solver::Options so;
  FillSolverOptions(c, false, &so);
  const bool schur_type = so.linear_solver_type == ceres::DENSE_SCHUR ||
                          so.linear_solver_type == ceres::SPARSE_SCHUR ||
                          so.linear_solver_type == ceres::ITERATIVE_SCHUR;
  if (schur_type && !has_landmarks) so.linear_solver_type = ceres::DENSE_QR;
  if (has_landmarks && c.window_solver == "schur" && so.linear_solver_type == ceres::DENSE_SCHUR &&
      so.trust_region_strategy_type == ceres::LEVENBERG_MARQUARDT) {
    SchurSolver s;
    const ceres::Problem& p = *problem;
    if (s.FromProblem(p, [&p](const double* x) { return p.ParameterBlockSize(x) == 1 && !p.GetManifold(x); })) {
      SchurSolverOptions o;
      o.max_iterations = so.max_num_iterations;
      o.max_time_s = so.max_solver_time_in_seconds;
      o.function_tolerance = so.function_tolerance;
      o.gradient_tolerance = so.gradient_tolerance;
      o.parameter_tolerance = so.parameter_tolerance;
      o.initial_trust_region_radius = so.initial_trust_region_radius;
      o.max_trust_region_radius = so.max_trust_region_radius;
      o.min_trust_region_radius = so.min_trust_region_radius;
      o.min_relative_decrease = so.min_relative_decrease;
      o.min_lm_diagonal = so.min_lm_diagonal;
      o.max_lm_diagonal = so.max_lm_diagonal;
      o.max_consecutive_invalid_steps = so.max_num_consecutive_invalid_steps;
      const SchurSolverSummary sum = s.Solve(o);
      out.schur = true;
      out.usable = sum.usable;
      out.iterations = sum.iterations;
      out.initial_cost = sum.initial_cost;
      out.final_cost = sum.final_cost;
      return out;
    }
  }
  ceres::Solver::Summary sum;
  SolveCeres(so, problem, &sum);
  out.usable = sum.IsSolutionUsable();
  out.iterations = static_cast<int>(sum.iterations.size()) - 1;
  out.initial_cost = sum.initial_cost;
  out.final_cost = sum.final_cost;
  return out;
}

std::shared_ptr<LinearizedPrior> MakeStatePrior(GraphKeyframe* kf, const StatePrior& prior, bool with_vel_bias) {
  auto p = std::make_shared<LinearizedPrior>();
  GraphKeyframe tmp;
  tmp.SetState(prior.value);
  const int n_blocks = with_vel_bias ? 3 : 1;
  const int n = with_vel_bias ? 15 : 6;
  std::vector<int> rows;
  for (int i = 0; i < n; ++i)
    if (prior.sigmas[i] > 0.0) rows.push_back(i);
  if (rows.empty()) return nullptr;
  p->blocks = {kf->pose.data()};
  p->ambient_sizes = {7};
  p->tangent_sizes = {6};
  p->manifolds = {PoseManifoldInstance()};
  p->linearization_points = {std::vector<double>(tmp.pose.begin(), tmp.pose.end())};
  if (n_blocks == 3) {
    p->blocks.push_back(kf->vel.data());
    p->blocks.push_back(kf->bias.data());
    p->ambient_sizes.insert(p->ambient_sizes.end(), {3, 6});
    p->tangent_sizes.insert(p->tangent_sizes.end(), {3, 6});
    p->manifolds.insert(p->manifolds.end(), {nullptr, nullptr});
    p->linearization_points.emplace_back(tmp.vel.begin(), tmp.vel.end());
    p->linearization_points.emplace_back(tmp.bias.begin(), tmp.bias.end());
  }
  p->sqrt_information = Eigen::MatrixXd::Zero(static_cast<int>(rows.size()), n);
  for (size_t r = 0; r < rows.size(); ++r) p->sqrt_information(r, rows[r]) = 1.0 / prior.sigmas[rows[r]];
  p->residual0 = Eigen::VectorXd::Zero(static_cast<int>(rows.size()));
  p->information = p->sqrt_information.transpose() * p->sqrt_information;
  p->gradient = Eigen::VectorXd::Zero(n);
  return p;
}

namespace {
ceres::LossFunction* MakeLoss(const std::string& name, double scale) {
  if (name == "huber") return new ceres::HuberLoss(scale);
  if (name == "cauchy") return new ceres::CauchyLoss(scale);
  return nullptr;
}
}  // namespace

BuildResult BuildProblem(FactorGraph& graph, const Config& config, const Calibration& calib,
                         const BuildOptions& options, ceres::Problem* problem) {
  BuildResult out;
  const size_t last = std::min(options.last, graph.keyframes.size());
  const size_t first = std::min(options.first, last);
  if (first == last) return out;
  const ceres::Manifold* pose_manifold = PoseManifoldInstance();
  auto add_pose = [&](GraphKeyframe* kf) {
    if (!problem->HasParameterBlock(kf->pose.data())) problem->AddParameterBlock(kf->pose.data(), 7, const_cast<ceres::Manifold*>(pose_manifold));
  };
  for (size_t i = first; i < last; ++i) add_pose(graph.keyframes[i].get());

  if (options.marginalization_prior && !options.marginalization_prior->empty()) {
    const LinearizedPrior& mp = *options.marginalization_prior;
    for (size_t b = 0; b < mp.blocks.size(); ++b)
      if (!problem->HasParameterBlock(mp.blocks[b]))
        problem->AddParameterBlock(mp.blocks[b], mp.ambient_sizes[b], const_cast<ceres::Manifold*>(mp.manifolds[b]));
    problem->AddResidualBlock(new MarginalizationPriorFactor(options.marginalization_prior), nullptr, mp.blocks);
  }

  const NoiseConfig& noise = config.noise;
  for (size_t i = first; i < last; ++i) {
    GraphKeyframe* kf = graph.keyframes[i].get();
    const bool unary = i > first || options.first_unary_factors;
    if (unary && kf->prior) {
      const bool vb = (kf->prior->sigmas.tail<9>().array() > 0.0).any();
      auto p = MakeStatePrior(kf, *kf->prior, vb);
      if (p) problem->AddResidualBlock(new MarginalizationPriorFactor(p), nullptr, p->blocks);
    }
    if (unary && kf->position_prior) {
      StatePrior sp;
      sp.value = kf->State();
      sp.value.nav.p_W = kf->position_prior->first;
      for (int k = 3; k < 6; ++k) sp.sigmas[k] = kf->position_prior->second;
      auto p = MakeStatePrior(kf, sp, false);
      problem->AddResidualBlock(new MarginalizationPriorFactor(p), nullptr, p->blocks);
    }
    if (i > first && kf->imu_link && kf->pim && kf->pim->Result().num_samples > 0) {
      GraphKeyframe* prev = graph.keyframes[i - 1].get();
      problem->AddResidualBlock(new ImuFactor(kf->pim->Result(), kf->pim->noise(), noise.gravity), nullptr,
                                prev->pose.data(), prev->vel.data(), prev->bias.data(), kf->pose.data(),
                                kf->vel.data(), kf->bias.data());
      ++out.imu_factors;
    }
    if (unary && kf->nonholonomic) {
      // The lateral sigma's speed is the current estimate's (fixed during the solve).
      const double speed = Eigen::Map<const Eigen::Vector3d>(kf->vel.data()).norm();
      if (options.vehicle_mount) {
        problem->AddResidualBlock(MakeNonholonomicMountCost(calib, noise, kf->omega_B, speed, kf->nonholonomic_vertical), nullptr,
                                  kf->pose.data(), kf->vel.data(), options.vehicle_mount);
      } else {
        problem->AddResidualBlock(MakeNonholonomicCost(calib, noise, kf->omega_B, speed, kf->nonholonomic_vertical), nullptr, kf->pose.data(),
                                  kf->vel.data());
      }
      ++out.nonholonomic_factors;
    }
    if (unary && kf->stationary) {
      problem->AddResidualBlock(MakeZeroVelocityCost(noise), nullptr, kf->vel.data());
      ++out.zero_velocity_factors;
    }
  }

  if (options.vehicle_mount && options.first_unary_factors && out.nonholonomic_factors > 0)
    problem->AddResidualBlock(MakeMountPriorCost(noise), nullptr, options.vehicle_mount);

  if (!options.landmarks) return out;
  const long first_id = graph.keyframes[first]->id;
  const long last_id = graph.keyframes[last - 1]->id;
  // Batch: the earliest-hosted landmark of each feature id stands for it.
  std::map<std::uint64_t, const GraphLandmark*> earliest;
  if (options.batch) {
    for (auto& [key, lm] : graph.landmarks) {
      if (!lm->initialized) continue;
      auto it = earliest.find(lm->feature_id);
      if (it == earliest.end() || lm->host_id < it->second->host_id) earliest[lm->feature_id] = lm.get();
    }
  }
  // Index: feature id -> keyframes in range that observe it.
  std::map<std::uint64_t, std::vector<GraphKeyframe*>> seen_by;
  for (size_t i = first; i < last; ++i) {
    GraphKeyframe* kf = graph.keyframes[i].get();
    if (!kf->camera) continue;
    for (const auto& [fid, uv] : (options.batch ? kf->all_observations : kf->observations)) seen_by[fid].push_back(kf);
  }
  std::vector<GraphLandmark*> candidates;
  if (options.landmark_keys) {
    for (std::uint64_t key : *options.landmark_keys) {
      auto it = graph.landmarks.find(key);
      if (it != graph.landmarks.end()) candidates.push_back(it->second.get());
    }
  } else {
    for (auto& [key, lm_ptr] : graph.landmarks) candidates.push_back(lm_ptr.get());
  }
  // One loss object per kind, made at its first use and shared by its
  // residual blocks (Ceres counts the references and deletes it once).
  struct SharedLoss {
    const std::string& name;
    double scale;
    bool made = false;
    ceres::LossFunction* loss = nullptr;
    ceres::LossFunction* Get() {
      if (!made) loss = MakeLoss(name, scale);
      made = true;
      return loss;
    }
  };
  SharedLoss reprojection_loss{config.loss.reprojection, config.loss.reprojection_scale};
  SharedLoss depth_loss{config.loss.depth, config.loss.depth_scale};
  for (GraphLandmark* lm : candidates) {
    if (!lm->initialized || lm->host_id < first_id || lm->host_id > last_id) continue;
    if (options.batch ? earliest[lm->feature_id] != lm : lm->retired) continue;
    GraphKeyframe* host = graph.Find(lm->host_id);
    if (!host || !host->camera) continue;
    const std::uint64_t fid = lm->feature_id;
    std::vector<GraphKeyframe*> targets;
    auto sb = seen_by.find(fid);
    if (sb != seen_by.end())
      for (GraphKeyframe* kf : sb->second)
        if (kf != host && (!options.batch || kf->id > host->id)) targets.push_back(kf);
    if (static_cast<int>(targets.size()) + 1 < config.window.min_observations) continue;
    for (GraphKeyframe* kf : targets) {
      const auto& obs = options.batch ? kf->all_observations : kf->observations;
      ceres::ResidualBlockId id = problem->AddResidualBlock(
          MakeReprojectionCost(lm->uv_host, obs.at(fid), calib, noise),
          reprojection_loss.Get(), host->pose.data(), kf->pose.data(),
          &lm->inv_depth);
      out.reprojections.push_back({id, lm->key, fid, kf->id});
      ++out.reprojection_residuals;
      if (!config.window.lidar_depth_every_keyframe) continue;
      auto td = kf->depths.find(fid);
      if (td == kf->depths.end()) continue;
      // Not at a point behind the target camera: a residual that cannot be
      // evaluated at the start stops Ceres before its first step.
      std::unique_ptr<ceres::CostFunction> cost(
          MakeTargetDepthCost(lm->uv_host, calib, td->second.first, td->second.second));
      const double* blocks[] = {host->pose.data(), kf->pose.data(), &lm->inv_depth};
      double r = 0.0;
      if (!cost->Evaluate(blocks, &r, nullptr)) continue;
      problem->AddResidualBlock(cost.release(), depth_loss.Get(), host->pose.data(), kf->pose.data(),
                                &lm->inv_depth);
      ++out.depth_residuals;
    }
    if (targets.empty()) continue;
    ++out.landmarks;
    auto hd = host->depths.find(fid);
    if (hd != host->depths.end()) {
      problem->AddResidualBlock(MakeHostDepthCost(hd->second.first, hd->second.second),
                                depth_loss.Get(), &lm->inv_depth);
      ++out.depth_residuals;
    }
  }
  return out;
}

}  // namespace avslam
