// Non-holonomic, zero-velocity, zero-rotation and gyro-bias-from-rate factors.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"
#include "avslam/factors/nonholonomic_factor.h"
#include "avslam/factors/zero_motion_factors.h"
#include "support/factor_check.h"
#include "support/trajectory_sim.h"

namespace avslam {
namespace {

using Eigen::Vector3d;
using Sim = test::TrajectorySim;
const PoseManifold kPose;

using test::PoseBlock;

// A vehicle frame V whose x axis follows the velocity: built from the
// simulated state so that its lateral and vertical velocity are exactly zero.
TEST(NonHolonomic, ZeroWhenMovingAlongVehicleX) {
  const Sim sim;
  const Eigen::Isometry3d T_B_V = MakePose(ExpSO3(Vector3d(0.01, -0.02, 0.03)), Vector3d(0.3, 0.0, -0.5));
  for (double t = 0.5; t < 10; t += 1.3) {
    NavState s = sim.State(t);
    const Vector3d omega = sim.OmegaB(t);
    // Choose v_W so that the V-origin velocity is along V's x with speed 5.
    const Vector3d v_V(5.0, 0.0, 0.0);
    const Vector3d v_B = T_B_V.linear() * v_V - omega.cross(T_B_V.translation());
    s.v_W = s.R_W_B * v_B;
    double pose[7];
    PoseBlock(s.T_W_B(), pose);
    double const* p[] = {pose, s.v_W.data()};
    double r[2];
    std::unique_ptr<ceres::CostFunction> f(NonHolonomicFactor::Create(T_B_V, 0.1, 0.2, omega));
    ASSERT_TRUE(f->Evaluate(p, r, nullptr));
    EXPECT_LT(std::abs(r[0]) + std::abs(r[1]), 1e-12);
    // Sideslip of 0.1 m/s is 1 sigma laterally.
    s.v_W += s.R_W_B * T_B_V.linear() * Vector3d(0.0, 0.1, 0.0);
    ASSERT_TRUE(f->Evaluate(p, r, nullptr));
    EXPECT_NEAR(r[0], 1.0, 1e-9);
    EXPECT_NEAR(r[1], 0.0, 1e-9);
  }
}

TEST(NonHolonomic, JacobiansRandomAndEdge) {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  auto rv = [&](double s) { return Vector3d(s * n(rng), s * n(rng), s * n(rng)); };
  const std::vector<const ceres::Manifold*> m = {&kPose, nullptr};
  for (int k = 0; k < 24; ++k) {
    Vector3d axis = rv(1.0).normalized();
    double angle = std::uniform_real_distribution<double>(0, M_PI)(rng);
    if (k == 0) angle = 1e-9;          // tiny rotation
    if (k == 1) angle = M_PI - 1e-6;   // near pi
    double pose[7];
    PoseBlock(MakePose(ExpSO3(axis * angle), rv(10)), pose);
    Vector3d v = rv(5.0);
    std::unique_ptr<ceres::CostFunction> f(
        NonHolonomicFactor::Create(MakePose(ExpSO3(rv(0.1)), rv(0.5)), 0.1, 0.05, rv(0.3)));
    SCOPED_TRACE(k);
    AVSLAM_EXPECT_JACOBIANS_OK(*f, (std::vector<double*>{pose, v.data()}), m, 1e-7);
  }
}

// A state whose vehicle frame (mount misaligned by 0.7 deg pitch, -0.3 deg
// yaw, non-sliding point 0.5 m ahead of the IMU) moves along its x axis: the
// mount factor is zero at the true mount and not at zero mount, where the
// fixed factor sees the misalignment as v_V.z ~ 0.012 |v|.
TEST(NonHolonomicMount, ZeroAtTrueMountAndJacobians) {
  const Sim sim;
  const double pitch = 0.7 * M_PI / 180.0, yaw = -0.3 * M_PI / 180.0, dx = 0.5;
  const Eigen::Isometry3d T_B_V0 = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_B_V = MakePose(ExpSO3(Vector3d(0.0, pitch, yaw)), Vector3d(dx, 0.0, 0.0));
  const std::vector<const ceres::Manifold*> m = {&kPose, nullptr, nullptr};
  for (double t = 0.5; t < 10; t += 1.3) {
    NavState s = sim.State(t);
    const Vector3d omega = sim.OmegaB(t);
    const Vector3d v_B = T_B_V.linear() * Vector3d(14.0, 0.0, 0.0) - omega.cross(T_B_V.translation());
    s.v_W = s.R_W_B * v_B;
    double pose[7];
    PoseBlock(s.T_W_B(), pose);
    double mount_true[3] = {pitch, yaw, dx}, mount_zero[3] = {0.0, 0.0, 0.0};
    std::unique_ptr<ceres::CostFunction> f(NonHolonomicMountFactor::Create(T_B_V0, 0.1, 0.1, omega));
    double r[2];
    double const* p_true[] = {pose, s.v_W.data(), mount_true};
    ASSERT_TRUE(f->Evaluate(p_true, r, nullptr));
    EXPECT_LT(std::abs(r[0]) + std::abs(r[1]), 1e-9);
    double const* p_zero[] = {pose, s.v_W.data(), mount_zero};
    ASSERT_TRUE(f->Evaluate(p_zero, r, nullptr));
    // Vertical: 14 m/s * sin(0.7 deg) / 0.1 ~ 1.7 sigma (lever-arm term aside).
    EXPECT_GT(std::abs(r[1]), 1.0);
    SCOPED_TRACE(t);
    AVSLAM_EXPECT_JACOBIANS_OK(*f, (std::vector<double*>{pose, s.v_W.data(), mount_zero}), m, 1e-7);
    AVSLAM_EXPECT_JACOBIANS_OK(*f, (std::vector<double*>{pose, s.v_W.data(), mount_true}), m, 1e-7);
    // Mounted(): the fixed factor on the corrected T_B_V gives the same
    // residual (a nominal T_B_V0 that is not the identity).
    const Eigen::Isometry3d T0 = MakePose(ExpSO3(Vector3d(0.01, -0.02, 0.03)), Vector3d(0.2, -0.1, 0.3));
    const double mount[3] = {0.004, -0.006, 0.3};
    std::unique_ptr<ceres::CostFunction> fm(NonHolonomicMountFactor::Create(T0, 0.1, 0.1, omega));
    std::unique_ptr<ceres::CostFunction> ff(
        NonHolonomicFactor::Create(NonHolonomicMountFactor::Mounted(T0, mount), 0.1, 0.1, omega));
    double rm[2], rf[2];
    double const* pm[] = {pose, s.v_W.data(), mount};
    double const* pf[] = {pose, s.v_W.data()};
    ASSERT_TRUE(fm->Evaluate(pm, rm, nullptr));
    ASSERT_TRUE(ff->Evaluate(pf, rf, nullptr));
    EXPECT_NEAR(rm[0], rf[0], 1e-9);
    EXPECT_NEAR(rm[1], rf[1], 1e-9);
    EXPECT_GT(std::abs(rm[0]) + std::abs(rm[1]), 1e-3);  // a non-trivial residual
  }
  EXPECT_THROW(NonHolonomicMountFactor(T_B_V0, 0.0, 0.1, Vector3d::Zero()), ConfigError);
  EXPECT_THROW(NonHolonomicMountFactor(T_B_V0, 0.1, 0.1, Vector3d(NAN, 0, 0)), ConfigError);
}

TEST(NonHolonomic, OptionsValidateAndJson) {
  NonHolonomicOptions o;
  o.sigma_lateral_mps = 0.0;
  o.every_n_states = 0;
  const Status s = o.Validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("nonholonomic.sigma_lateral_mps = 0"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("nonholonomic.every_n_states = 0; must be >= 1"), std::string::npos) << s.message();
  NonHolonomicOptions a;
  a.sigma_vertical_mps = 0.3;
  a.every_n_states = 5;
  a.enabled = false;
  nlohmann::json j = a;
  NonHolonomicOptions b = j.get<NonHolonomicOptions>();
  EXPECT_EQ(b.every_n_states, 5);
  EXPECT_EQ(b.sigma_vertical_mps, 0.3);
  EXPECT_FALSE(b.enabled);
  EXPECT_THROW(nlohmann::json::parse(R"({"sigma_lateral": 1})").get<NonHolonomicOptions>(), ConfigError);
  EXPECT_THROW(NonHolonomicFactor(Eigen::Isometry3d::Identity(), -1.0, 0.1), ConfigError);
}

TEST(ZeroVelocity, AnalyticMatchesAutoDiffAndNumeric) {
  const ZeroVelocityFactor f(0.01);
  std::unique_ptr<ceres::CostFunction> ad(ZeroVelocityFactor::CreateAutoDiff(0.01));
  Vector3d v(0.02, -0.01, 0.005);
  const std::vector<double*> p = {v.data()};
  AVSLAM_EXPECT_JACOBIANS_OK(f, p, std::vector<const ceres::Manifold*>{nullptr}, 1e-8);
  double r1[3], r2[3];
  ASSERT_TRUE(f.Evaluate(p.data(), r1, nullptr));
  ASSERT_TRUE(ad->Evaluate(p.data(), r2, nullptr));
  EXPECT_NEAR(r1[0], 2.0, 1e-12);
  EXPECT_NEAR(r1[2], r2[2], 1e-12);
  EXPECT_THROW(ZeroVelocityFactor(0.0), ConfigError);
}

TEST(ZeroRotation, ResidualAndJacobians) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<const ceres::Manifold*> m = {&kPose, &kPose};
  std::unique_ptr<ceres::CostFunction> f(ZeroRotationFactor::Create(1e-3));
  for (int k = 0; k < 22; ++k) {
    const Eigen::Matrix3d Ri = ExpSO3(Vector3d(n(rng), n(rng), n(rng)));
    Vector3d d(n(rng), n(rng), n(rng));
    if (k == 0) d *= 1e-10;                       // tiny
    else if (k == 1) d = d.normalized() * (M_PI - 1e-4);  // near pi
    else d *= 0.01;
    double pi[7], pj[7];
    PoseBlock(MakePose(Ri, Vector3d(n(rng), 0, 0)), pi);
    PoseBlock(MakePose(Ri * ExpSO3(d), Vector3d(0, n(rng), 0)), pj);
    double const* p[] = {pi, pj};
    double r[3];
    ASSERT_TRUE(f->Evaluate(p, r, nullptr));
    EXPECT_LT((Eigen::Map<Vector3d>(r) * 1e-3 - d).norm(), 1e-7 * std::max(1.0, d.norm())) << k;
    SCOPED_TRACE(k);
    AVSLAM_EXPECT_JACOBIANS_OK(*f, (std::vector<double*>{pi, pj}), m, k == 1 ? 1e-5 : 1e-7);
  }
}

TEST(GyroBiasFromRate, ResidualJacobianAndSigma) {
  const Vector3d mean(0.002, -0.001, 0.0015);
  const double sigma = GyroBiasFromRateFactor::SigmaFor(1.7e-4, 4.0);
  EXPECT_NEAR(sigma, 8.5e-5, 1e-12);
  const GyroBiasFromRateFactor f(mean, sigma);
  std::unique_ptr<ceres::CostFunction> ad(GyroBiasFromRateFactor::CreateAutoDiff(mean, sigma));
  double b[6] = {0.002, -0.001, 0.0015 + sigma, 0.3, 0.2, 0.1};
  double const* p[] = {b};
  double r[3], ra[3];
  ASSERT_TRUE(f.Evaluate(p, r, nullptr));
  ASSERT_TRUE(ad->Evaluate(p, ra, nullptr));
  EXPECT_NEAR(r[2], 1.0, 1e-9);
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  EXPECT_NEAR(ra[2], r[2], 1e-12);
  AVSLAM_EXPECT_JACOBIANS_OK(f, std::vector<double*>{b}, std::vector<const ceres::Manifold*>{nullptr}, 1e-8);
}

}  // namespace
}  // namespace avslam
