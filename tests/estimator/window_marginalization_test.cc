// Marginalisation on a real visual-inertial window (the estimator's factor
// graph: IMU factors, inverse-depth reprojection factors, Lidar depth priors,
// a state prior): the prior left by marginalising the oldest keyframe and its
// landmarks reproduces the information it replaced.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "avslam/core/lie.h"
#include "avslam/core/marginalization.h"
#include "avslam/estimator/factor_graph.h"
#include "support/vi_window.h"

namespace avslam {
namespace {

using test::MakeWindow;
using test::Window;

ceres::Problem::Options NoOwnManifold() {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return po;
}

ceres::Solver::Options Tight() {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = 100;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  return so;
}

Eigen::MatrixXd CovarianceOf(ceres::Problem* problem, const std::vector<const double*>& blocks, int dim) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance cov(co);
  EXPECT_TRUE(cov.Compute(blocks, problem));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(dim, dim);
  EXPECT_TRUE(cov.GetCovarianceMatrixInTangentSpace(blocks, C.data()));
  return C;
}

TEST(WindowMarginalization, PriorReproducesTheReplacedInformationOnAViWindow) {
  Window w;
  MakeWindow(&w);
  ASSERT_GE(w.graph.landmarks.size(), 30u);
  // Full window at its optimum.
  ceres::Problem full(NoOwnManifold());
  BuildOptions bo;
  const BuildResult br = BuildProblem(w.graph, w.config, w.calib, bo, &full);
  ASSERT_EQ(br.imu_factors, 5);
  ASSERT_GT(br.reprojection_residuals, 60);
  ceres::Solver::Summary sum;
  ceres::Solve(Tight(), &full, &sum);
  ASSERT_TRUE(sum.IsSolutionUsable()) << sum.FullReport();

  // Kept blocks: keyframes 1..5 (pose, velocity, bias) and the landmarks not hosted in 0.
  std::vector<const double*> kept;
  int dim = 0;
  for (int i = 1; i < 6; ++i) {
    GraphKeyframe* k = w.graph.keyframes[i].get();
    kept.insert(kept.end(), {k->pose.data(), k->vel.data(), k->bias.data()});
    dim += 15;
  }
  const Eigen::MatrixXd C_full = CovarianceOf(&full, kept, dim);

  // Marginalise keyframe 0 and the landmarks it hosts.
  GraphKeyframe* k0 = w.graph.keyframes[0].get();
  std::vector<double*> marg = {k0->pose.data(), k0->vel.data(), k0->bias.data()};
  int hosted = 0;
  for (auto& [key, lm] : w.graph.landmarks)
    if (lm->host_id == 0 && full.HasParameterBlock(&lm->inv_depth)) {
      marg.push_back(&lm->inv_depth);
      ++hosted;
    }
  ASSERT_GT(hosted, 5);
  Marginalizer m;
  m.AddFromProblem(full, marg);
  LinearizedPrior prior;
  std::string err;
  ASSERT_TRUE(m.Marginalize(&prior, &err)) << err;
  for (auto& [key, lm] : w.graph.landmarks)
    if (lm->host_id == 0) lm->retired = true;
  // Landmarks hosted in 0 and their observations leave the window.
  for (auto& [key, lm] : w.graph.landmarks)
    if (lm->host_id == 0)
      for (auto& k : w.graph.keyframes) k->observations.erase(lm->feature_id);

  ceres::Problem reduced(NoOwnManifold());
  BuildOptions rb;
  rb.first = 1;
  rb.marginalization_prior = std::make_shared<LinearizedPrior>(prior);
  BuildProblem(w.graph, w.config, w.calib, rb, &reduced);
  const Eigen::MatrixXd C_red = CovarianceOf(&reduced, kept, dim);
  // Same marginal covariance of every kept keyframe state (the landmarks
  // hosted in 1..2 stay in both problems).
  EXPECT_LT((C_red - C_full).norm(), 1e-6 * C_full.norm()) << "relative difference "
                                                           << (C_red - C_full).norm() / C_full.norm();

  // At the full optimum the reduced problem is stationary too (the prior's
  // gradient J^T r0 replaces exactly what the removed factors contributed).
  auto gradient_norm = [&](ceres::Problem* p) {
    double cost = 0.0;
    std::vector<double> g;
    ceres::Problem::EvaluateOptions eo;
    p->Evaluate(eo, &cost, nullptr, &g, nullptr);
    return Eigen::Map<Eigen::VectorXd>(g.data(), g.size()).norm();
  };
  const double g_opt = gradient_norm(&reduced);
  const double g_full = gradient_norm(&full);
  // From a perturbed start, the reduced window returns to the full optimum.
  std::vector<FullState> optimum;
  for (int i = 1; i < 6; ++i) optimum.push_back(w.graph.keyframes[i]->State());
  for (int i = 1; i < 6; ++i) {
    FullState s = w.graph.keyframes[i]->State();
    s.nav.p_W += Eigen::Vector3d(0.02, -0.01, 0.005);
    s.nav.R_W_B = s.nav.R_W_B * ExpSO3(Eigen::Vector3d(0.001, -0.001, 0.002));
    s.nav.v_W += Eigen::Vector3d(0.01, 0.01, 0.0);
    w.graph.keyframes[i]->SetState(s);
  }
  const double g_pert = gradient_norm(&reduced);
  EXPECT_LT(g_opt, 1e-6 * g_pert) << "gradient at the optimum " << g_opt << " (full problem " << g_full
                                  << "), after the perturbation " << g_pert;
  ceres::Solve(Tight(), &reduced, &sum);
  ASSERT_TRUE(sum.IsSolutionUsable());
  std::cout << sum.BriefReport() << "\n";
  for (int i = 1; i < 6; ++i) {
    const FullState s = w.graph.keyframes[i]->State();
    EXPECT_LT((s.nav.p_W - optimum[i - 1].nav.p_W).norm(), 1e-4) << "keyframe " << i;
    EXPECT_LT(RotationAngle(s.nav.R_W_B, optimum[i - 1].nav.R_W_B), 1e-5) << "keyframe " << i;
    EXPECT_LT((s.nav.v_W - optimum[i - 1].nav.v_W).norm(), 1e-4) << "keyframe " << i;
  }
}

// The estimator marginalises from a build restricted to the landmarks with a
// residual on the oldest keyframe (LandmarksTouching); the prior must be the
// one from the whole window, including a landmark hosted later that the
// oldest keyframe observes.
TEST(WindowMarginalization, BuildOfTheTouchingLandmarksGivesTheWholeWindowsPrior) {
  Window w;
  MakeWindow(&w);
  GraphKeyframe* k0 = w.graph.keyframes[0].get();
  // A landmark hosted in keyframe 2, observed in 0 as well (at its projection).
  GraphLandmark* later = nullptr;
  for (auto& [key, lm] : w.graph.landmarks)
    if (lm->host_id == 2 && !k0->observations.count(lm->feature_id)) later = lm.get();
  ASSERT_NE(later, nullptr);
  {
    const NavState h = w.graph.keyframes[2]->State().nav, t = k0->State().nav;
    const Eigen::Vector3d p_W = h.T_W_B() * (w.calib.T_B_C * (later->bearing / later->inv_depth));
    Eigen::Vector2d uv;
    ASSERT_TRUE(w.calib.camera.Project((t.T_W_B() * w.calib.T_B_C).inverse() * p_W, &uv));
    k0->observations[later->feature_id] = uv + Eigen::Vector2d(0.3, -0.2);
  }
  std::vector<std::uint64_t> all;
  for (auto& [key, lm] : w.graph.landmarks) all.push_back(key);
  const std::vector<std::uint64_t> touching = LandmarksTouching(w.graph, *k0, all);
  ASSERT_LT(touching.size(), all.size());
  EXPECT_NE(std::find(touching.begin(), touching.end(), later->key), touching.end());
  for (std::uint64_t key : touching) {
    const GraphLandmark& lm = *w.graph.landmarks.at(key);
    EXPECT_TRUE(lm.host_id == 0 || k0->observations.count(lm.feature_id)) << "landmark " << key;
  }

  auto prior_from = [&](const std::vector<std::uint64_t>* keys) {
    ceres::Problem p(NoOwnManifold());
    BuildOptions bo;
    bo.landmark_keys = keys;
    BuildProblem(w.graph, w.config, w.calib, bo, &p);
    std::vector<double*> marg = {k0->pose.data(), k0->vel.data(), k0->bias.data()};
    for (auto& [key, lm] : w.graph.landmarks)
      if (lm->host_id == 0 && p.HasParameterBlock(&lm->inv_depth)) marg.push_back(&lm->inv_depth);
    Marginalizer m;
    m.AddFromProblem(p, marg);
    LinearizedPrior prior;
    std::string err;
    EXPECT_TRUE(m.Marginalize(&prior, &err)) << err;
    return prior;
  };
  const LinearizedPrior whole = prior_from(nullptr);
  const LinearizedPrior restricted = prior_from(&touching);
  ASSERT_EQ(restricted.blocks, whole.blocks);
  ASSERT_EQ(restricted.information.rows(), whole.information.rows());
  EXPECT_LT((restricted.information - whole.information).norm(), 1e-12 * whole.information.norm());
  EXPECT_LT((restricted.gradient - whole.gradient).norm(), 1e-12 * (1.0 + whole.gradient.norm()));

  // Leaving out the observed landmark hosted in 2 changes the prior: its
  // residual in keyframe 0 is part of what is marginalised.
  std::vector<std::uint64_t> hosted_only;
  for (std::uint64_t key : touching)
    if (key != later->key) hosted_only.push_back(key);
  const LinearizedPrior missing = prior_from(&hosted_only);
  EXPECT_NE(missing.blocks, whole.blocks);
}

}  // namespace
}  // namespace avslam
