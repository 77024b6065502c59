#include "avslam/factors/lidar_target_depth_factor.h"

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

using Eigen::Vector2d;
using Eigen::Vector3d;
using Sim = test::TrajectorySim;

using test::PoseBlock;

Calibration MakeCalib() {
  Calibration c;
  c.T_B_C = Sim::DefaultT_B_C();
  c.camera.k1 = -0.28;
  c.camera.k2 = 0.07;
  return c;
}

const PoseManifold kPose;

// The true depth in the target camera gives a zero residual; a 1 m error
// there is 1 / sigma; a wrong inverse depth moves the residual by the depth
// change seen in the target frame.
TEST(LidarTargetDepth, ResidualOnSimulatedLandmarks) {
  const Sim sim;
  const Calibration calib = MakeCalib();
  std::mt19937 rng(4);
  const auto lms = sim.MakeLandmarks(200, 0.0, 6.0, &rng);
  const double th = 2.0, tt = 2.7;
  const test::TwoViews v = test::MakeTwoViews(sim, calib.T_B_C, calib.camera, lms, th, tt);
  const Eigen::Isometry3d& T_Ct_W = v.T_Ct_W;
  int n = 0;
  for (const auto& o : v.host) {
    const Vector3d p_Ct = T_Ct_W * lms[o.landmark_id];
    if (p_Ct.z() < 1.0) continue;
    double rho = 1.0 / o.p_C.z();
    double const* p[] = {v.pose_host, v.pose_target, &rho};
    double r = 1.0;
    std::unique_ptr<ceres::CostFunction> f(LidarTargetDepthFactor::Create(o.uv, calib, p_Ct.z(), 0.25));
    ASSERT_TRUE(f->Evaluate(p, &r, nullptr));
    EXPECT_NEAR(r, 0.0, 1e-7);
    std::unique_ptr<ceres::CostFunction> off(LidarTargetDepthFactor::Create(o.uv, calib, p_Ct.z() + 1.0, 0.25));
    ASSERT_TRUE(off->Evaluate(p, &r, nullptr));
    EXPECT_NEAR(r, -4.0, 1e-6);
    // The landmark 2 % farther from the host: the target sees it farther too.
    rho /= 1.02;
    const Vector3d p_W2 = sim.State(th).T_W_B() * calib.T_B_C * (1.02 * o.p_C);
    ASSERT_TRUE(f->Evaluate(p, &r, nullptr));
    EXPECT_NEAR(r, ((T_Ct_W * p_W2).z() - p_Ct.z()) / 0.25, 1e-6);
    EXPECT_GT(std::abs(r), 1e-3);
    ++n;
  }
  EXPECT_GT(n, 20);
}

// Analytic and AutoDiff Jacobians against central differences in the
// manifolds' tangent spaces, over random poses, points and depths (near and
// far); analytic == AutoDiff, and the tangent route == ambient * PlusJacobian.
TEST(LidarTargetDepth, AnalyticMatchesNumericAndAutoDiff) {
  const Calibration calib = MakeCalib();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0), z(2.0, 80.0);
  const std::vector<const ceres::Manifold*> m = {&kPose, &kPose, nullptr};
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Isometry3d T_W_Bh = Eigen::Translation3d(Vector3d(u(rng), u(rng), 0.1 * u(rng)) * 5.0) *
                                     Eigen::Isometry3d(ExpSO3(Vector3d(0.05 * u(rng), 0.05 * u(rng), u(rng))));
    const Eigen::Isometry3d T_Bh_Bt =
        Eigen::Translation3d(Vector3d(1.5 + u(rng), 0.3 * u(rng), 0.05 * u(rng))) *
        Eigen::Isometry3d(ExpSO3(Vector3d(0.02 * u(rng), 0.02 * u(rng), 0.2 * u(rng))));
    const Eigen::Isometry3d T_W_Bt = T_W_Bh * T_Bh_Bt;
    const Eigen::Isometry3d T_W_Ch = T_W_Bh * calib.T_B_C;
    const Vector3d p_Ch = Vector3d(0.4 * u(rng), 0.2 * u(rng), 1.0) * z(rng);
    const Vector3d p_Ct = (T_W_Bt * calib.T_B_C).inverse() * (T_W_Ch * p_Ch);
    if (p_Ct.z() < 1.0) continue;
    Vector2d uv_h;
    ASSERT_TRUE(calib.camera.Project(p_Ch, &uv_h));
    double ph[7], pt[7];
    PoseBlock(T_W_Bh, ph);
    PoseBlock(T_W_Bt, pt);
    double rho = (1.0 + 0.05 * u(rng)) / p_Ch.z();
    const double d = p_Ct.z() * (1.0 + 0.01 * u(rng)), sigma = 0.05 + 0.005 * p_Ct.z();
    std::unique_ptr<ceres::CostFunction> ad(LidarTargetDepthFactor::Create(uv_h, calib, d, sigma));
    const AnalyticLidarTargetDepthFactor analytic(uv_h, calib, d, sigma);
    const std::vector<double*> p = {ph, pt, &rho};
    AVSLAM_EXPECT_JACOBIANS_OK(*ad, p, m, 1e-5);
    AVSLAM_EXPECT_JACOBIANS_OK(analytic, p, m, 1e-5);
    // Analytic == AutoDiff: residual and ambient Jacobians.
    double ra, rd, ja[15], jd[15];
    double* pa[] = {ja, ja + 7, ja + 14};
    double* pd[] = {jd, jd + 7, jd + 14};
    ASSERT_TRUE(analytic.Evaluate(p.data(), &ra, pa));
    ASSERT_TRUE(ad->Evaluate(p.data(), &rd, pd));
    EXPECT_NEAR(ra, rd, 1e-9 * (1.0 + std::abs(rd)));
    const Eigen::Map<const Eigen::Matrix<double, 15, 1>> Ja(ja), Jd(jd);
    EXPECT_LT((Ja - Jd).norm(), 1e-8 * (1.0 + Jd.norm()));
    // Tangent Jacobians are the ambient ones through PlusJacobian.
    double jt[13];
    double* pt3[] = {jt, jt + 6, jt + 12};
    double rt;
    ASSERT_TRUE(analytic.EvaluateTangent(p.data(), &rt, pt3));
    for (int b = 0; b < 2; ++b) {
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
      ASSERT_TRUE(kPose.PlusJacobian(p[b], P.data()));
      const Eigen::Map<const Eigen::Matrix<double, 1, 7>> Jamb(ja + 7 * b);
      const Eigen::Map<const Eigen::Matrix<double, 1, 6>> Jtan(jt + 6 * b);
      EXPECT_LT((Jamb * P - Jtan).norm(), 1e-8 * (1.0 + Jtan.norm()));
    }
    EXPECT_NEAR(jt[12], ja[14], 1e-12 * (1.0 + std::abs(ja[14])));
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST(LidarTargetDepth, RejectsBadInput) {
  const Calibration calib = MakeCalib();
  const Vector2d uv(600.0, 180.0);
  EXPECT_THROW(LidarTargetDepthFactor(uv, calib, -1.0, 0.1), ConfigError);
  EXPECT_THROW(LidarTargetDepthFactor(uv, calib, 10.0, 0.0), ConfigError);
  EXPECT_THROW(LidarTargetDepthFactor(uv, calib, std::nan(""), 0.1), ConfigError);
  // A non-positive inverse depth, or a point behind the target camera, is
  // not evaluable.
  EXPECT_THROW(AnalyticLidarTargetDepthFactor(uv, calib, 0.0, 0.1), ConfigError);
  EXPECT_THROW(AnalyticLidarTargetDepthFactor(uv, calib, 10.0, -1.0), ConfigError);
  std::unique_ptr<ceres::CostFunction> ad(LidarTargetDepthFactor::Create(uv, calib, 10.0, 0.1));
  const AnalyticLidarTargetDepthFactor analytic(uv, calib, 10.0, 0.1);
  const std::vector<const ceres::CostFunction*> both = {ad.get(), &analytic};
  for (const ceres::CostFunction* f : both) {
    double ph[7] = {0, 0, 0, 1, 0, 0, 0}, pt[7] = {0, 0, 0, 1, 0, 0, 0};
    double rho = 0.0, r = 1.0;
    double const* p[] = {ph, pt, &rho};
    EXPECT_FALSE(f->Evaluate(p, &r, nullptr));
    rho = 0.1;
    ASSERT_TRUE(f->Evaluate(p, &r, nullptr));
    EXPECT_NEAR(r, 0.0, 1e-9);  // host == target: the depth itself
    // The target 30 m ahead along the camera's axis: the point (10 m) is behind it.
    const Vector3d ahead = calib.T_B_C.linear() * Vector3d(0, 0, 30.0);
    for (int i = 0; i < 3; ++i) pt[4 + i] = ahead[i];
    EXPECT_FALSE(f->Evaluate(p, &r, nullptr));
  }
}

}  // namespace
}  // namespace avslam
