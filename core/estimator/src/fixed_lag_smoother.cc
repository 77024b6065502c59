#include "avslam/estimator/fixed_lag_smoother.h"

#include <ceres/ceres.h>

#include <map>
#include <memory>
#include <string>

#include "avslam/core/error.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/factors/marginalization_prior_factor.h"

namespace avslam {

FixedLagSmoother::FixedLagSmoother(const Config& config, const Calibration& calib, const FixedLagOptions& options)
    : config_(config), calib_(calib), options_(options) {
  config_.Validate().ThrowIfError();
  if (options_.window < 1) throw ConfigError("FixedLagSmoother: window = " + std::to_string(options_.window) + "; must be >= 1");
  if (options_.max_iterations < 1) throw ConfigError("FixedLagSmoother: max_iterations must be >= 1");
}

void FixedLagSmoother::AddKeyframe(std::unique_ptr<GraphKeyframe> kf, bool predict) {
  AVSLAM_CHECK(kf != nullptr);
  AVSLAM_CHECK(graph_.keyframes.empty() || graph_.keyframes.back()->id < kf->id) << "keyframe ids must increase";
  if (predict && !graph_.keyframes.empty() && kf->imu_link && kf->pim && kf->pim->Result().num_samples > 0) {
    const FullState prev = graph_.keyframes.back()->State();
    FullState s;
    s.nav = kf->pim->Predict(prev.nav, prev.bias, config_.noise.gravity);
    s.nav.t_ns = kf->t_ns;
    s.bias = prev.bias;
    kf->SetState(s);
  }
  graph_.keyframes.push_back(std::move(kf));
}

namespace {
ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = true;  // marginalisation removes blocks from a live problem
  return po;
}
}  // namespace

void FixedLagSmoother::Rebuild(size_t n) {
  problem_ = std::make_unique<ceres::Problem>(ProblemOptions());
  BuildOptions bo;
  bo.first = first_;
  bo.last = n;
  bo.marginalization_prior = prior_;
  BuildProblem(graph_, config_, calib_, bo, problem_.get());
  built_until_ = n;
}

FixedLagUpdate FixedLagSmoother::Update() {
  FixedLagUpdate out;
  const size_t n = graph_.keyframes.size();
  if (first_ >= n) return out;
  // Landmarks: rebuild every update (their set changes with the window);
  // otherwise append the new keyframes to the live problem.
  const bool persistent = graph_.landmarks.empty();
  if (!persistent || !problem_ || built_until_ <= first_) {
    Rebuild(n);
  } else if (built_until_ < n) {
    BuildOptions bo;
    bo.first = built_until_ - 1;  // the link into the first new keyframe
    bo.last = n;
    bo.first_unary_factors = false;
    bo.landmarks = false;
    BuildProblem(graph_, config_, calib_, bo, problem_.get());
    built_until_ = n;
  }
  ceres::Problem& problem = *problem_;

  bool solved = false;
  if (options_.chain_solver && persistent) {
    std::map<const double*, int> stage_of;
    for (size_t i = first_; i < n; ++i) {
      const GraphKeyframe& k = *graph_.keyframes[i];
      for (const double* b : {k.pose.data(), k.vel.data(), k.bias.data()}) stage_of[b] = static_cast<int>(i - first_);
    }
    ChainSolver chain;
    if (chain.FromProblem(problem, stage_of)) {
      ChainSolverOptions co;
      co.max_iterations = options_.max_iterations;
      co.relative_tolerance = options_.relative_tolerance;
      const ChainSolverSummary s = chain.Solve(co);
      out.usable = s.usable;
      out.iterations = s.iterations;
      out.initial_cost = s.initial_cost;
      out.final_cost = s.final_cost;
      out.used_chain_solver = true;
      solved = true;
    }
  }
  if (!solved) {
    ceres::Solver::Options so;
    FillSolverOptions(config_.solver, false, &so);
    so.max_num_iterations = options_.max_iterations;
    so.function_tolerance = options_.relative_tolerance;
    ceres::Solver::Summary sum;
    SolveCeres(so, &problem, &sum);
    out.usable = sum.IsSolutionUsable();
    out.iterations = static_cast<int>(sum.iterations.size()) - 1;
    out.initial_cost = sum.initial_cost;
    out.final_cost = sum.final_cost;
  }

  while (n - first_ > static_cast<size_t>(options_.window)) {
    GraphKeyframe* old = graph_.keyframes[first_].get();
    MarginalizationOptions mo;
    mo.skip_failed_residuals = true;
    Marginalizer m(mo);
    const std::vector<double*> old_blocks = {old->pose.data(), old->vel.data(), old->bias.data()};
    m.AddFromProblem(*problem_, old_blocks);
    LinearizedPrior p;
    if (m.Marginalize(&p)) {
      prior_ = p.empty() ? nullptr : std::make_shared<LinearizedPrior>(std::move(p));
    } else {
      prior_.reset();  // cannot be linearised: drop the information rather than keep a wrong prior
    }
    ++first_;
    ++out.marginalized;
    if (persistent && first_ < n) {
      // Drop the old keyframe (with its IMU link, priors and the previous
      // marginalisation prior, which touched only it) and add the new prior.
      for (double* b : old_blocks)
        if (problem_->HasParameterBlock(b)) problem_->RemoveParameterBlock(b);
      if (prior_) problem_->AddResidualBlock(new MarginalizationPriorFactor(prior_), nullptr, prior_->blocks);
    } else if (n - first_ > static_cast<size_t>(options_.window)) {
      Rebuild(n);  // more to marginalise: the next one must see the new prior
    } else {
      problem_.reset();
    }
  }
  if (!persistent) problem_.reset();
  return out;
}

}  // namespace avslam
