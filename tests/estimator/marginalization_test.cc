// Marginalisation by Schur complement and the prior factor it produces.
#include "avslam/core/marginalization.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <memory>
#include <random>

#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"
#include "avslam/factors/marginalization_prior_factor.h"
#include "support/jacobian_check.h"

namespace avslam {
namespace {

// r = A [x_1; ...; x_k] - b over Euclidean blocks (the "small linear problem").
class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(Eigen::MatrixXd A, Eigen::VectorXd b, std::vector<int> sizes) : A_(std::move(A)), b_(std::move(b)) {
    set_num_residuals(static_cast<int>(b_.size()));
    for (int s : sizes) mutable_parameter_block_sizes()->push_back(s);
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    const auto& sizes = parameter_block_sizes();
    Eigen::VectorXd xs(A_.cols());
    int o = 0;
    for (size_t i = 0; i < sizes.size(); ++i)
      for (int k = 0; k < sizes[i]; ++k) xs[o++] = x[i][k];
    Eigen::Map<Eigen::VectorXd>(r, b_.size()) = A_ * xs - b_;
    if (J) {
      o = 0;
      for (size_t i = 0; i < sizes.size(); ++i) {
        if (J[i])
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(J[i], b_.size(),
                                                                                            sizes[i]) =
              A_.middleCols(o, sizes[i]);
        o += sizes[i];
      }
    }
    return true;
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

// Relative pose residual between two PoseManifold blocks, 6-d, whitened.
struct RelPose {
  RelPose(const Eigen::Isometry3d& T_a_b, double sigma)
      : q_a_b_(T_a_b.rotation()), t_a_b_(T_a_b.translation()), w_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    Eigen::Map<const Eigen::Quaternion<T>> qa(a), qb(b);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(a + 4), pb(b + 4);
    const Eigen::Quaternion<T> qm = q_a_b_.cast<T>();
    Eigen::Quaternion<T> dq = qm.conjugate() * qa.conjugate() * qb;
    const Eigen::Matrix<T, 3, 1> dp = qa.conjugate() * (pb - pa) - t_a_b_.cast<T>();
    // small-angle rotation error 2 * vec(dq) (sign fixed by w >= 0)
    const T s = dq.w() < T(0) ? T(-2) : T(2);
    for (int i = 0; i < 3; ++i) r[i] = T(w_) * s * dq.vec()[i];
    for (int i = 0; i < 3; ++i) r[3 + i] = T(w_) * dp[i];
    return true;
  }
  Eigen::Quaterniond q_a_b_;
  Eigen::Vector3d t_a_b_;
  double w_;
};

// Absolute position prior on a pose block.
struct PosPrior {
  PosPrior(const Eigen::Vector3d& p, double sigma) : p_(p), w_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* a, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(w_) * (a[4 + i] - T(p_[i]));
    return true;
  }
  Eigen::Vector3d p_;
  double w_;
};

Eigen::MatrixXd RandomMatrix(int r, int c, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = n(*rng);
  return M;
}

TEST(Marginalization, LinearProblemReproducesSchurComplementExactly) {
  std::mt19937 rng(7);
  // Blocks x1 (3, marginalised), x2 (2), x3 (2).
  double x1[3] = {0.1, -0.2, 0.3}, x2[2] = {0.5, 0.4}, x3[2] = {-1.0, 2.0};
  const Eigen::MatrixXd A12 = RandomMatrix(5, 5, &rng), A13 = RandomMatrix(4, 5, &rng), A23 = RandomMatrix(4, 4, &rng);
  const Eigen::VectorXd b12 = RandomMatrix(5, 1, &rng), b13 = RandomMatrix(4, 1, &rng), b23 = RandomMatrix(4, 1, &rng);
  LinearCost c12(A12, b12, {3, 2}), c13(A13, b13, {3, 2}), c23(A23, b23, {2, 2});

  // Full normal equations by hand over [x1 x2 x3].
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(13, 7);
  Eigen::VectorXd r(13);
  J.block(0, 0, 5, 5) = A12;
  J.block(5, 0, 4, 3) = A13.leftCols(3);
  J.block(5, 5, 4, 2) = A13.rightCols(2);
  J.block(9, 3, 4, 4) = A23;
  Eigen::VectorXd xv(7);
  xv << x1[0], x1[1], x1[2], x2[0], x2[1], x3[0], x3[1];
  r << A12 * xv.head(5) - b12, A13 * (Eigen::VectorXd(5) << xv.head(3), xv.tail(2)).finished() - b13,
      A23 * xv.tail(4) - b23;
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::VectorXd g = J.transpose() * r;

  Marginalizer marg;
  marg.AddResidualBlock(&c12, nullptr, {x1, x2});
  marg.AddResidualBlock(&c13, nullptr, {x1, x3});
  marg.MarkMarginalized(x1);
  LinearizedPrior prior;
  std::string err;
  ASSERT_TRUE(marg.Marginalize(&prior, &err)) << err;
  ASSERT_EQ(prior.blocks.size(), 2u);
  EXPECT_EQ(prior.blocks[0], x2);
  EXPECT_EQ(prior.blocks[1], x3);

  // Expected: Schur complement of the two marginalised factors only (c23 not added).
  Eigen::MatrixXd Jm = J.topRows(9);
  Eigen::VectorXd rm = r.head(9);
  Eigen::MatrixXd Hm = Jm.transpose() * Jm;
  Eigen::VectorXd gm = Jm.transpose() * rm;
  Eigen::MatrixXd Hs = Hm.bottomRightCorner(4, 4) -
                       Hm.block(3, 0, 4, 3) * Hm.topLeftCorner(3, 3).inverse() * Hm.block(0, 3, 3, 4);
  Eigen::VectorXd gs = gm.tail(4) - Hm.block(3, 0, 4, 3) * Hm.topLeftCorner(3, 3).inverse() * gm.head(3);
  EXPECT_LT((prior.information - Hs).norm(), 1e-9 * Hs.norm());
  EXPECT_LT((prior.gradient - gs).norm(), 1e-9 * (1.0 + gs.norm()));
  EXPECT_EQ(prior.Rank(), 4);
  EXPECT_LT((prior.sqrt_information.transpose() * prior.sqrt_information - Hs).norm(), 1e-9 * Hs.norm());

  // The reduced problem (prior + c23) has the same minimiser for x2, x3 as the full one.
  const Eigen::VectorXd x_full = xv - H.ldlt().solve(g);
  auto shared = std::make_shared<LinearizedPrior>(prior);
  ceres::Problem reduced;
  reduced.AddResidualBlock(new MarginalizationPriorFactor(shared), nullptr, x2, x3);
  reduced.AddResidualBlock(new LinearCost(A23, b23, {2, 2}), nullptr, x2, x3);
  ceres::Solver::Options opt;
  opt.function_tolerance = 1e-16;
  opt.gradient_tolerance = 1e-16;
  opt.parameter_tolerance = 1e-16;
  ceres::Solver::Summary sum;
  ceres::Solve(opt, &reduced, &sum);
  EXPECT_NEAR(x2[0], x_full[3], 1e-8);
  EXPECT_NEAR(x2[1], x_full[4], 1e-8);
  EXPECT_NEAR(x3[0], x_full[5], 1e-8);
  EXPECT_NEAR(x3[1], x_full[6], 1e-8);

  // Marginal covariance of [x2 x3] from the full problem = inverse of the
  // reduced information.
  const Eigen::MatrixXd Hred = Hs + (J.bottomRows(4).rightCols(4).transpose() * J.bottomRows(4).rightCols(4));
  const Eigen::MatrixXd cov_full = H.inverse().bottomRightCorner(4, 4);
  EXPECT_LT((Hred.inverse() - cov_full).norm(), 1e-9 * cov_full.norm());
}

TEST(Marginalization, MatchesCeresLinearisationWithManifoldsAndRobustLoss) {
  // With nothing marginalised, the "prior" is the full Gauss-Newton system,
  // which must equal J^T J from ceres::Problem::Evaluate (tangent space,
  // loss-corrected Jacobians).
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<std::array<double, 7>> poses(4);
  for (auto& p : poses) {
    Eigen::Quaterniond q = ExpQuat(Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.3);
    p = {q.x(), q.y(), q.z(), q.w(), n(rng), n(rng), n(rng)};
  }
  PoseManifold manifold_storage;
  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  ceres::CauchyLoss cauchy(0.5);
  for (int i = 0; i + 1 < 4; ++i) {
    Eigen::Isometry3d T = ExpSE3((Eigen::Matrix<double, 6, 1>() << 1, 0, 0, 0, 0, 0.1).finished());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelPose, 6, 7, 7>(new RelPose(T, 0.1)), &cauchy,
                             poses[i].data(), poses[i + 1].data());
  }
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PosPrior, 3, 7>(new PosPrior({0, 0, 0}, 1.0)), nullptr,
                           poses[0].data());
  for (auto& p : poses) problem.SetManifold(p.data(), &manifold_storage);

  Marginalizer marg;
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  for (auto id : ids) {
    std::vector<double*> blocks;
    problem.GetParameterBlocksForResidualBlock(id, &blocks);
    for (double* b : blocks) marg.SetManifold(b, &manifold_storage);
    marg.AddResidualBlock(problem.GetCostFunctionForResidualBlock(id), problem.GetLossFunctionForResidualBlock(id),
                          blocks);
  }
  LinearizedPrior prior;
  ASSERT_TRUE(marg.Marginalize(&prior));
  ASSERT_EQ(prior.blocks.size(), 4u);

  ceres::Problem::EvaluateOptions eo;
  for (int i = 0; i < 4; ++i) eo.parameter_blocks.push_back(prior.blocks[i]);
  ceres::CRSMatrix crs;
  std::vector<double> residuals, gradient;
  problem.Evaluate(eo, nullptr, &residuals, &gradient, &crs);
  Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) Jc(i, crs.cols[k]) = crs.values[k];
  const Eigen::MatrixXd Hc = Jc.transpose() * Jc;
  EXPECT_LT((prior.information - Hc).norm(), 1e-8 * Hc.norm()) << prior.information << "\n\n" << Hc;
  const Eigen::VectorXd gc = Eigen::Map<Eigen::VectorXd>(gradient.data(), gradient.size());
  EXPECT_LT((prior.gradient - gc).norm(), 1e-8 * (1.0 + gc.norm()));
}

TEST(Marginalization, NonlinearWindowPriorKeepsTheOptimumAndCovariance) {
  // A pose chain (a real window's structure on PoseManifold): solve, then
  // marginalise the first two poses at the optimum. The reduced problem must
  // return to the full optimum from a perturbed start, and its information must
  // equal the full problem's marginal information on the kept poses.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const int kN = 6;
  std::vector<std::array<double, 7>> poses(kN);
  std::vector<Eigen::Isometry3d> meas;
  for (int i = 0; i < kN; ++i) {
    Eigen::Quaterniond q = ExpQuat(Eigen::Vector3d(0, 0, 0.2 * i));
    poses[i] = {q.x(), q.y(), q.z(), q.w(), 1.0 * i, 0.1 * i, 0.0};
  }
  PoseManifold manifold;
  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem full(popt);
  auto rel = [&](int i, int j) {
    Eigen::Matrix<double, 6, 1> xi;
    xi << 1.0 * (j - i), 0.1 * n(rng), 0.05 * n(rng), 0.02 * n(rng), 0.02 * n(rng), 0.2 * (j - i) + 0.02 * n(rng);
    return ExpSE3(xi);
  };
  std::vector<std::tuple<int, int, Eigen::Isometry3d>> edges;
  for (int i = 0; i + 1 < kN; ++i) edges.emplace_back(i, i + 1, rel(i, i + 1));
  for (int i = 0; i + 2 < kN; ++i) edges.emplace_back(i, i + 2, rel(i, i + 2));
  for (auto& [i, j, T] : edges)
    full.AddResidualBlock(new ceres::AutoDiffCostFunction<RelPose, 6, 7, 7>(new RelPose(T, 0.1)), nullptr,
                          poses[i].data(), poses[j].data());
  for (int i = 0; i < kN; i += 2)
    full.AddResidualBlock(new ceres::AutoDiffCostFunction<PosPrior, 3, 7>(
                              new PosPrior(Eigen::Vector3d(1.0 * i, 0.1 * i, 0) + 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.5)),
                          nullptr, poses[i].data());
  // Anchor the rotation of pose 0 with a prior via a relative edge to a constant pose.
  std::array<double, 7> anchor = poses[0];
  full.AddParameterBlock(anchor.data(), 7, &manifold);
  full.SetParameterBlockConstant(anchor.data());
  full.AddResidualBlock(new ceres::AutoDiffCostFunction<RelPose, 6, 7, 7>(new RelPose(Eigen::Isometry3d::Identity(), 0.05)),
                        nullptr, anchor.data(), poses[0].data());
  for (auto& p : poses) full.SetManifold(p.data(), &manifold);
  ceres::Solver::Options opt;
  opt.function_tolerance = 1e-15;
  opt.gradient_tolerance = 1e-15;
  opt.parameter_tolerance = 1e-15;
  opt.max_num_iterations = 100;
  ceres::Solver::Summary sum;
  ceres::Solve(opt, &full, &sum);
  ASSERT_TRUE(sum.IsSolutionUsable());
  const auto optimum = poses;

  // Full covariance of the kept poses 2..5 (tangent space).
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance cov(copt);
  std::vector<const double*> kept;
  for (int i = 2; i < kN; ++i) kept.push_back(poses[i].data());
  ASSERT_TRUE(cov.Compute(kept, &full));
  Eigen::MatrixXd C(24, 24);
  cov.GetCovarianceMatrixInTangentSpace(kept, C.data());

  Marginalizer marg;
  marg.AddFromProblem(full, {poses[0].data(), poses[1].data()});
  LinearizedPrior prior;
  std::string err;
  ASSERT_TRUE(marg.Marginalize(&prior, &err)) << err;
  // Kept blocks touched by the removed residuals: poses 2, 3 (and the constant anchor).
  for (double* b : prior.blocks) EXPECT_TRUE(b == poses[2].data() || b == poses[3].data() || b == anchor.data());

  auto shared = std::make_shared<LinearizedPrior>(prior);
  ceres::Problem::Options nown = popt;
  nown.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  std::vector<std::unique_ptr<ceres::CostFunction>> owned;
  owned.emplace_back(new MarginalizationPriorFactor(shared));
  ceres::Problem red(nown);
  red.AddResidualBlock(owned.back().get(), nullptr, prior.blocks);
  for (double* b : prior.blocks)
    if (b == anchor.data()) red.SetParameterBlockConstant(b);
  std::vector<ceres::ResidualBlockId> all;
  full.GetResidualBlocks(&all);
  for (auto id : all) {
    std::vector<double*> blocks;
    full.GetParameterBlocksForResidualBlock(id, &blocks);
    bool touches_marg = false;
    for (double* b : blocks) touches_marg |= (b == poses[0].data() || b == poses[1].data());
    if (!touches_marg)
      red.AddResidualBlock(const_cast<ceres::CostFunction*>(full.GetCostFunctionForResidualBlock(id)), nullptr, blocks);
  }
  for (int i = 2; i < kN; ++i) red.SetManifold(poses[i].data(), &manifold);

  // Information of the reduced problem at the optimum = inverse of C.
  Marginalizer all_lin;
  std::vector<ceres::ResidualBlockId> rids;
  red.GetResidualBlocks(&rids);
  for (auto id : rids) {
    std::vector<double*> blocks;
    red.GetParameterBlocksForResidualBlock(id, &blocks);
    for (double* b : blocks) all_lin.SetManifold(b, b == anchor.data() ? nullptr : &manifold);
    all_lin.AddResidualBlock(red.GetCostFunctionForResidualBlock(id), nullptr, blocks);
  }
  LinearizedPrior sys;
  ASSERT_TRUE(all_lin.Marginalize(&sys));
  Eigen::MatrixXd Hk = Eigen::MatrixXd::Zero(24, 24);
  for (int a = 2; a < kN; ++a)
    for (int b = 2; b < kN; ++b) {
      const int ia = sys.IndexOf(poses[a].data()), ib = sys.IndexOf(poses[b].data());
      Hk.block(6 * (a - 2), 6 * (b - 2), 6, 6) = sys.information.block(sys.TangentOffset(ia), sys.TangentOffset(ib), 6, 6);
    }
  EXPECT_LT((Hk.inverse() - C).norm(), 1e-6 * C.norm()) << (Hk.inverse() - C).norm() << " vs " << C.norm();

  // Perturb and re-solve the reduced problem: back to the full optimum.
  for (int i = 2; i < kN; ++i) {
    double d[6] = {0.05, -0.03, 0.02, 0.3, -0.2, 0.1};
    std::array<double, 7> tmp;
    manifold.Plus(poses[i].data(), d, tmp.data());
    poses[i] = tmp;
  }
  ceres::Solve(opt, &red, &sum);
  ASSERT_TRUE(sum.IsSolutionUsable());
  for (int i = 2; i < kN; ++i)
    for (int k = 0; k < 7; ++k) EXPECT_NEAR(std::abs(poses[i][k]), std::abs(optimum[i][k]), 1e-6) << i << "," << k;
}

TEST(Marginalization, RankDeficientMarginalBlockStaysFinite) {
  // x1 (3) is observed only through two directions: H_mm is singular.
  double x1[3] = {0, 0, 0}, x2[2] = {1, 2};
  Eigen::MatrixXd A(3, 5);
  A << 1, 0, 0, 1, 0,  //
      0, 1, 0, 0, 1,   //
      0, 0, 0, 1, 1;   // x1[2] never appears
  Eigen::VectorXd b(3);
  b << 0.5, -0.2, 0.1;
  LinearCost c(A, b, {3, 2});
  Marginalizer marg;
  marg.AddResidualBlock(&c, nullptr, {x1, x2});
  marg.MarkMarginalized(x1);
  LinearizedPrior prior;
  ASSERT_TRUE(marg.Marginalize(&prior));
  EXPECT_TRUE(prior.information.allFinite());
  EXPECT_TRUE(prior.sqrt_information.allFinite());
  // The first two rows are absorbed by x1[0], x1[1]; only row 3 informs x2.
  Eigen::MatrixXd expected(2, 2);
  expected << 1, 1, 1, 1;
  EXPECT_LT((prior.information - expected).norm(), 1e-9);
  EXPECT_EQ(prior.Rank(), 1);
  Eigen::VectorXd g_expected(2);
  const double r3 = x2[0] + x2[1] - b[2];
  g_expected << r3, r3;
  EXPECT_LT((prior.gradient - g_expected).norm(), 1e-9);
}

// Every block marginalised (a window whose oldest keyframe carries the only
// factors): an empty prior, not an error. (UBSan caught the triangular solve
// of the well-conditioned path binding a reference to an empty matrix.)
TEST(Marginalization, NothingKeptGivesAnEmptyPrior) {
  std::mt19937 rng(3);
  double x1[3] = {0.1, 0.2, 0.3};
  const Eigen::MatrixXd A = RandomMatrix(4, 3, &rng) + 3.0 * Eigen::MatrixXd::Identity(4, 3);
  const Eigen::VectorXd b = RandomMatrix(4, 1, &rng);
  LinearCost c(A, b, {3});
  Marginalizer marg;
  marg.AddResidualBlock(&c, nullptr, {x1});
  marg.MarkMarginalized(x1);
  LinearizedPrior prior;
  std::string err;
  ASSERT_TRUE(marg.Marginalize(&prior, &err)) << err;
  EXPECT_TRUE(prior.blocks.empty());
  EXPECT_EQ(prior.information.size(), 0);
  EXPECT_EQ(prior.gradient.size(), 0);
  EXPECT_EQ(prior.Rank(), 0);
}

TEST(MarginalizationPriorFactor, JacobianIsTheFirstEstimateTangentJacobian) {
  // At the linearisation point the ambient Jacobian mapped through
  // PlusJacobian equals sqrt(S) V^T and matches numeric differentiation of
  // r(x0 (+) d) in the tangent space.
  PoseManifold manifold;
  std::mt19937 rng(5);
  Eigen::Quaterniond q = ExpQuat(Eigen::Vector3d(0.3, -0.2, 1.0));
  double pose[7] = {q.x(), q.y(), q.z(), q.w(), 1.0, 2.0, 3.0};
  double vel[3] = {1.0, 0.0, -1.0};
  auto prior = std::make_shared<LinearizedPrior>();
  prior->blocks = {pose, vel};
  prior->ambient_sizes = {7, 3};
  prior->tangent_sizes = {6, 3};
  prior->manifolds = {&manifold, nullptr};
  prior->linearization_points = {std::vector<double>(pose, pose + 7), std::vector<double>(vel, vel + 3)};
  const Eigen::MatrixXd M = RandomMatrix(9, 9, &rng);
  prior->sqrt_information = M;
  prior->residual0 = RandomMatrix(9, 1, &rng);
  MarginalizationPriorFactor f(prior);

  auto eval_tangent = [&](const Eigen::VectorXd& d) {
    double p2[7], v2[3];
    manifold.Plus(pose, d.data(), p2);
    for (int k = 0; k < 3; ++k) v2[k] = vel[k] + d[6 + k];
    const double* params[2] = {p2, v2};
    Eigen::VectorXd r(9);
    f.Evaluate(params, r.data(), nullptr);
    return r;
  };
  const Eigen::MatrixXd Jnum = test::NumericJacobian(eval_tangent, Eigen::VectorXd::Zero(9));
  double Jp[9 * 7], Jv[9 * 3];
  double* jac[2] = {Jp, Jv};
  Eigen::VectorXd r(9);
  const double* params[2] = {pose, vel};
  ASSERT_TRUE(f.Evaluate(params, r.data(), jac));
  EXPECT_LT((r - prior->residual0).norm(), 1e-12);
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
  manifold.PlusJacobian(pose, P.data());
  Eigen::MatrixXd Jt(9, 9);
  Jt.leftCols(6) = Eigen::Map<Eigen::Matrix<double, 9, 7, Eigen::RowMajor>>(Jp) * P;
  Jt.rightCols(3) = Eigen::Map<Eigen::Matrix<double, 9, 3, Eigen::RowMajor>>(Jv);
  EXPECT_LT((Jt - M).norm(), 1e-9);
  EXPECT_LT((Jt - Jnum).norm(), 1e-6) << Jt << "\n\n" << Jnum;

  // Away from x0 the tangent Jacobian stays M (first estimate).
  double d[6] = {0.2, 0.1, -0.3, 1, 1, 1};
  double p3[7];
  manifold.Plus(pose, d, p3);
  const double* params3[2] = {p3, vel};
  ASSERT_TRUE(f.Evaluate(params3, r.data(), jac));
  manifold.PlusJacobian(p3, P.data());
  Jt.leftCols(6) = Eigen::Map<Eigen::Matrix<double, 9, 7, Eigen::RowMajor>>(Jp) * P;
  EXPECT_LT((Jt.leftCols(6) - M.leftCols(6)).norm(), 1e-9);

  // The tangent route (TangentCostFunction) gives the column blocks of M
  // exactly, and the same residual.
  double Tp[9 * 6], Tv[9 * 3];
  double* tjac[2] = {Tp, Tv};
  Eigen::VectorXd rt(9);
  ASSERT_TRUE(f.EvaluateTangent(params3, rt.data(), tjac));
  EXPECT_EQ((rt - r).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((Eigen::Map<Eigen::Matrix<double, 9, 6, Eigen::RowMajor>>(Tp) - M.leftCols(6)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((Eigen::Map<Eigen::Matrix<double, 9, 3, Eigen::RowMajor>>(Tv) - M.rightCols(3)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(f.ConstantTangentJacobians());
  PoseManifold other_instance;
  EXPECT_TRUE(f.TangentSpaceOf(0, &other_instance));
  EXPECT_TRUE(f.TangentSpaceOf(1, nullptr));
  EXPECT_FALSE(f.TangentSpaceOf(0, nullptr));
  EXPECT_FALSE(f.TangentSpaceOf(1, &manifold));
  EXPECT_FALSE(f.TangentSpaceOf(2, nullptr));
}

}  // namespace
}  // namespace avslam
