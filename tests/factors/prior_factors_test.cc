#include "avslam/factors/prior_factors.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"
#include "support/factor_check.h"
#include "support/trajectory_sim.h"

namespace avslam {
namespace {

using Eigen::Vector3d;
const PoseManifold kPose;

using test::PoseBlock;

TEST(PosePrior, ResidualIsWhitenedTangentError) {
  const Eigen::Isometry3d T0 = MakePose(ExpSO3(Vector3d(0.3, -0.2, 2.0)), Vector3d(1, 2, 3));
  std::unique_ptr<ceres::CostFunction> f(PosePriorFactor::FromSigmas(T0, 0.01, 0.1).Create());
  const Vector3d dth(0.01, 0.0, -0.02), dp(0.1, 0.0, 0.3);
  double pose[7];
  PoseBlock(MakePose(T0.linear() * ExpSO3(dth), T0.translation() + dp), pose);
  double const* p[] = {pose};
  double r[6];
  ASSERT_TRUE(f->Evaluate(p, r, nullptr));
  Eigen::Matrix<double, 6, 1> expected;
  expected << dth / 0.01, dp / 0.1;
  EXPECT_LT((Eigen::Map<Eigen::Matrix<double, 6, 1>>(r) - expected).norm(), 1e-9);
}

TEST(PosePrior, JacobiansRandomAndEdge) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<const ceres::Manifold*> m = {&kPose};
  for (int k = 0; k < 22; ++k) {
    const Vector3d axis = Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Isometry3d T0 = MakePose(ExpSO3(axis * 2.0), Vector3d(n(rng), n(rng), n(rng)));
    double ang = 0.3 * std::abs(n(rng));
    if (k == 0) ang = 1e-10;
    if (k == 1) ang = M_PI - 1e-4;
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random();
    const Eigen::Matrix<double, 6, 6> cov = 1e-3 * (A * A.transpose() + Eigen::Matrix<double, 6, 6>::Identity());
    std::unique_ptr<ceres::CostFunction> f(PosePriorFactor::Create(T0, cov));
    double pose[7];
    PoseBlock(MakePose(T0.linear() * ExpSO3(Vector3d(n(rng), n(rng), n(rng)).normalized() * ang),
                       T0.translation() + Vector3d(n(rng), n(rng), n(rng))),
              pose);
    SCOPED_TRACE(k);
    AVSLAM_EXPECT_JACOBIANS_OK(*f, std::vector<double*>{pose}, m, k == 1 ? 1e-5 : 1e-7);
  }
  Eigen::Matrix<double, 6, 6> bad = Eigen::Matrix<double, 6, 6>::Identity();
  bad(2, 2) = -1.0;
  EXPECT_THROW(PosePriorFactor(Eigen::Isometry3d::Identity(), bad), NumericalError);
}

TEST(VelocityAndBiasPriors, ResidualsAndJacobians) {
  std::unique_ptr<ceres::CostFunction> fv(VelocityPriorFactor::Create(Vector3d(1, 2, 3), 0.1));
  Vector3d v(1.1, 2.0, 2.8);
  double const* pv[] = {v.data()};
  double r[6];
  ASSERT_TRUE(fv->Evaluate(pv, r, nullptr));
  EXPECT_NEAR(r[0], 1.0, 1e-9);
  EXPECT_NEAR(r[2], -2.0, 1e-9);
  AVSLAM_EXPECT_JACOBIANS_OK(*fv, std::vector<double*>{v.data()}, std::vector<const ceres::Manifold*>{nullptr},
                             1e-8);
  ImuBias b0{Vector3d(0.001, 0, 0), Vector3d(0.1, 0, 0)};
  std::unique_ptr<ceres::CostFunction> fb(BiasPriorFactor::Create(b0, 0.01, 0.1));
  double b[6] = {0.011, 0, 0, 0.1, 0.2, 0};
  double const* pb[] = {b};
  ASSERT_TRUE(fb->Evaluate(pb, r, nullptr));
  EXPECT_NEAR(r[0], 1.0, 1e-9);
  EXPECT_NEAR(r[4], 2.0, 1e-9);
  AVSLAM_EXPECT_JACOBIANS_OK(*fb, std::vector<double*>{b}, std::vector<const ceres::Manifold*>{nullptr}, 1e-8);
}

TEST(RollPitchPrior, TiltErrorIndependentOfYaw) {
  const double roll = 0.05, pitch = -0.03, sigma = 0.01;
  std::unique_ptr<ceres::CostFunction> f(RollPitchPriorFactor::FromRollPitch(roll, pitch, sigma).Create());
  double r[2];
  for (double yaw : {0.0, 1.0, -2.5, M_PI - 1e-3}) {
    double pose[7];
    PoseBlock(MakePose(RotationFromRpy(roll, pitch, yaw), Vector3d(5, 6, 7)), pose);
    double const* p[] = {pose};
    ASSERT_TRUE(f->Evaluate(p, r, nullptr));
    EXPECT_LT(std::hypot(r[0], r[1]), 1e-9) << yaw;
    // A 0.02 rad roll error (about body x) tilts "up" by 0.02 cos(pitch): 2 cos(pitch) sigma.
    PoseBlock(MakePose(RotationFromRpy(roll + 0.02, pitch, yaw), Vector3d(5, 6, 7)), pose);
    ASSERT_TRUE(f->Evaluate(p, r, nullptr));
    // The residual measures the tangential part of u - u0: sin(tilt) / sigma.
    EXPECT_NEAR(std::hypot(r[0], r[1]), std::sin(0.02 * std::cos(pitch)) / sigma, 1e-6) << yaw;
  }
}

TEST(RollPitchPrior, Jacobians) {
  std::mt19937 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<const ceres::Manifold*> m = {&kPose};
  for (int k = 0; k < 22; ++k) {
    const Vector3d up = k == 0 ? Vector3d(0, 0, 1) : Vector3d(0.1 * n(rng), 0.1 * n(rng), 1.0);
    std::unique_ptr<ceres::CostFunction> f(RollPitchPriorFactor::Create(up, 0.01));
    double ang = std::abs(n(rng));
    if (k == 1) ang = 1e-10;
    if (k == 2) ang = M_PI - 1e-4;
    double pose[7];
    PoseBlock(MakePose(ExpSO3(Vector3d(n(rng), n(rng), n(rng)).normalized() * ang), Vector3d::Zero()), pose);
    SCOPED_TRACE(k);
    AVSLAM_EXPECT_JACOBIANS_OK(*f, std::vector<double*>{pose}, m, 1e-7);
  }
  EXPECT_THROW(RollPitchPriorFactor(Vector3d::Zero(), 0.01), ConfigError);
}

}  // namespace
}  // namespace avslam
