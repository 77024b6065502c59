#include "avslam/factors/reprojection_factor.h"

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

Calibration MakeCalib(bool distortion) {
  Calibration c;
  c.T_B_C = Sim::DefaultT_B_C();
  c.stereo_baseline_m = 0.54;
  if (distortion) {
    c.camera.k1 = -0.28;
    c.camera.k2 = 0.07;
    c.camera.p1 = 2e-4;
    c.camera.p2 = -1e-4;
  }
  return c;
}

Vector2d Project(const PinholeCamera& cam, const Vector3d& p_C) {
  Vector2d uv;
  EXPECT_TRUE(cam.Project(p_C, &uv));
  return uv;
}

const PoseManifold kPose;

TEST(Reprojection, TemplatedProjectionMatchesCamera) {
  for (bool dist : {false, true}) {
    const PinholeCamera cam = MakeCalib(dist).camera;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.6, 0.6), z(0.5, 50.0);
    for (int k = 0; k < 50; ++k) {
      const Vector3d p(u(rng), 0.5 * u(rng), 1.0);
      const Vector3d pz = p * z(rng);
      double uv[2];
      ASSERT_TRUE(internal::ProjectPinhole<double>(cam, pz, uv));
      EXPECT_LT((Vector2d(uv[0], uv[1]) - Project(cam, pz)).norm(), 1e-9);
    }
  }
}

// Noise-free observations of simulated landmarks give zero residuals, and the
// inverse depth is the host camera's 1 / z.
TEST(Reprojection, ResidualsZeroOnSimulatedData) {
  const Sim sim;
  std::mt19937 rng(11);
  const auto lms = sim.MakeLandmarks(300, 0.0, 6.0, &rng);
  for (bool dist : {false, true}) {
    const Calibration calib = MakeCalib(dist);
    test::TwoViews v = test::MakeTwoViews(sim, calib.T_B_C, calib.camera, lms, 2.0, 2.6);
    const Eigen::Isometry3d& T_Ct_W = v.T_Ct_W;
    double* ph = v.pose_host;
    double* pt = v.pose_target;
    int n = 0;
    for (const auto& o : v.host) {
      const Vector3d p_Ct = T_Ct_W * lms[o.landmark_id];
      if (p_Ct.z() < 1.0) continue;
      const Vector2d uv_t = Project(calib.camera, p_Ct);
      const Vector2d uv_r = Project(calib.camera, p_Ct - Vector3d(calib.stereo_baseline_m, 0, 0));
      const Vector2d uv_hr = Project(calib.camera, o.p_C - Vector3d(calib.stereo_baseline_m, 0, 0));
      double rho = 1.0 / o.p_C.z();
      double const* params3[] = {ph, pt, &rho};
      double const* params1[] = {&rho};
      double r[4];
      std::unique_ptr<ceres::CostFunction> mono(ReprojectionFactor::Create(o.uv, uv_t, calib, 1.0));
      ASSERT_TRUE(mono->Evaluate(params3, r, nullptr));
      EXPECT_LT(Vector2d(r[0], r[1]).norm(), 1e-7);
      std::unique_ptr<ceres::CostFunction> stereo(
          StereoReprojectionFactor::Create(o.uv, uv_t, uv_r, calib, 1.0));
      ASSERT_TRUE(stereo->Evaluate(params3, r, nullptr));
      EXPECT_LT(Eigen::Map<Eigen::Vector4d>(r).norm(), 1e-7);
      std::unique_ptr<ceres::CostFunction> same(SameFrameStereoFactor::Create(o.uv, uv_hr, calib, 1.0));
      ASSERT_TRUE(same->Evaluate(params1, r, nullptr));
      EXPECT_LT(Vector2d(r[0], r[1]).norm(), 1e-7);
      // A 1% depth error is visible in the target frame (the residual has teeth).
      rho *= 1.01;
      ASSERT_TRUE(mono->Evaluate(params3, r, nullptr));
      EXPECT_GT(Vector2d(r[0], r[1]).norm(), 1e-4);
      ++n;
    }
    EXPECT_GT(n, 20);
  }
}

struct Case {
  Eigen::Isometry3d T_W_Bh, T_W_Bt;
  Vector3d p_W;
};

void CheckCase(const Case& c, const Calibration& calib, double rho_scale = 1.0) {
  const Eigen::Isometry3d T_W_Ch = c.T_W_Bh * calib.T_B_C, T_W_Ct = c.T_W_Bt * calib.T_B_C;
  const Vector3d p_Ch = T_W_Ch.inverse() * c.p_W, p_Ct = T_W_Ct.inverse() * c.p_W;
  const Vector2d uv_h = Project(calib.camera, p_Ch);
  // Measurements a few pixels off, evaluated at a perturbed inverse depth.
  const Vector2d uv_t = Project(calib.camera, p_Ct) + Vector2d(1.5, -2.0);
  const Vector2d uv_r = Project(calib.camera, p_Ct - Vector3d(calib.stereo_baseline_m, 0, 0)) + Vector2d(-1, 0.5);
  const Vector2d uv_hr = Project(calib.camera, p_Ch - Vector3d(calib.stereo_baseline_m, 0, 0)) + Vector2d(0.7, 0);
  double ph[7], pt[7];
  PoseBlock(c.T_W_Bh, ph);
  PoseBlock(c.T_W_Bt, pt);
  double rho = rho_scale / p_Ch.z();
  const std::vector<double*> p3 = {ph, pt, &rho}, p1 = {&rho};
  const std::vector<const ceres::Manifold*> m3 = {&kPose, &kPose, nullptr}, m1 = {nullptr};
  std::unique_ptr<ceres::CostFunction> mono(ReprojectionFactor::Create(uv_h, uv_t, calib, 1.5));
  std::unique_ptr<ceres::CostFunction> stereo(StereoReprojectionFactor::Create(uv_h, uv_t, uv_r, calib, 1.5));
  std::unique_ptr<ceres::CostFunction> same(SameFrameStereoFactor::Create(uv_h, uv_hr, calib, 1.5));
  // Pixel residuals (~600 px before subtraction) carry ~1e-13 rounding; over a
  // 2e-6 central difference that is ~1e-7 absolute, so blocks with small
  // Jacobians (tiny motion: d r / d rho ~ 0.03) need a 1e-5 relative bound.
  AVSLAM_EXPECT_JACOBIANS_OK(*mono, p3, m3, 1e-5);
  const AnalyticReprojectionFactor analytic(uv_h, uv_t, calib, 1.5);
  AVSLAM_EXPECT_JACOBIANS_OK(analytic, p3, m3, 1e-5);
  {  // analytic == AutoDiff (residual and ambient Jacobians)
    double ra[2], rd[2], ja[3][14], jd[3][14];
    double* pa[] = {ja[0], ja[1], ja[2]};
    double* pd[] = {jd[0], jd[1], jd[2]};
    ASSERT_TRUE(analytic.Evaluate(p3.data(), ra, pa));
    ASSERT_TRUE(mono->Evaluate(p3.data(), rd, pd));
    EXPECT_NEAR(ra[0], rd[0], 1e-9);
    EXPECT_NEAR(ra[1], rd[1], 1e-9);
    for (int b = 0; b < 3; ++b) {
      const int n = b < 2 ? 14 : 2;
      double scale = 0, diff = 0;
      for (int e = 0; e < n; ++e) {
        scale = std::max(scale, std::abs(jd[b][e]));
        diff = std::max(diff, std::abs(ja[b][e] - jd[b][e]));
      }
      EXPECT_LT(diff, 1e-9 * std::max(1.0, scale)) << "block " << b;
    }
  }
  {  // tangent route (TangentCostFunction) == ambient Jacobian times PlusJacobian
    double ra[2], rt[2], ja[3][14], jt[3][12];
    double* pa[] = {ja[0], ja[1], ja[2]};
    double* pt_[] = {jt[0], jt[1], jt[2]};
    ASSERT_TRUE(analytic.Evaluate(p3.data(), ra, pa));
    ASSERT_TRUE(analytic.EvaluateTangent(p3.data(), rt, pt_));
    EXPECT_EQ(ra[0], rt[0]);
    EXPECT_EQ(ra[1], rt[1]);
    EXPECT_TRUE(analytic.TangentSpaceOf(0, &kPose) && analytic.TangentSpaceOf(1, &kPose) &&
                analytic.TangentSpaceOf(2, nullptr));
    EXPECT_FALSE(analytic.TangentSpaceOf(0, nullptr));
    EXPECT_FALSE(analytic.TangentSpaceOf(2, &kPose));
    for (int b = 0; b < 2; ++b) {
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
      kPose.PlusJacobian(p3[b], P.data());
      const Eigen::Matrix<double, 2, 6> via_ambient = Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>>(ja[b]) * P;
      const Eigen::Matrix<double, 2, 6> direct = Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>>(jt[b]);
      EXPECT_LT((via_ambient - direct).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, direct.cwiseAbs().maxCoeff()))
          << "block " << b;
    }
    EXPECT_EQ(ja[2][0], jt[2][0]);
    EXPECT_EQ(ja[2][1], jt[2][1]);
  }
  AVSLAM_EXPECT_JACOBIANS_OK(*stereo, p3, m3, 1e-5);
  AVSLAM_EXPECT_JACOBIANS_OK(*same, p1, m1, 1e-5);
}

TEST(Reprojection, JacobiansRandomPoints) {
  const Sim sim;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> ut(0.0, 15.0), dt(0.1, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  int checked = 0;
  for (int k = 0; k < 60 && checked < 24; ++k) {
    const Calibration calib = MakeCalib(k % 2 == 1);
    const double th = ut(rng), tt = th + dt(rng);
    const auto lms = sim.MakeLandmarks(20, th, th + 0.5, &rng);
    const auto obs_h = sim.Observe(th, calib.T_B_C, calib.camera, lms, 2.0);
    const auto obs_t = sim.Observe(tt, calib.T_B_C, calib.camera, lms, 2.0);
    for (const auto& oh : obs_h) {
      bool in_t = false;
      for (const auto& ot : obs_t) in_t |= ot.landmark_id == oh.landmark_id;
      if (!in_t) continue;
      Case c{sim.State(th).T_W_B(), sim.State(tt).T_W_B(), lms[oh.landmark_id]};
      SCOPED_TRACE(testing::Message() << "point " << k);
      CheckCase(c, calib, 1.0 + 0.2 * n(rng));
      ++checked;
      break;
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(Reprojection, JacobiansEdgeCases) {
  const Calibration calib = MakeCalib(true);
  const Sim sim;
  const Eigen::Isometry3d T_W_B = sim.State(1.0).T_W_B();
  const Eigen::Isometry3d T_W_C = T_W_B * calib.T_B_C;
  {  // Tiny relative rotation: target = host moved 1 mm forward.
    Eigen::Isometry3d T2 = T_W_B;
    T2.translation() += T_W_B.linear().col(0) * 1e-3;
    SCOPED_TRACE("tiny motion");
    CheckCase({T_W_B, T2, T_W_C * Vector3d(0.5, -0.2, 8.0)}, calib);
  }
  {  // Landmark near the image border (2 px from the left edge in the host).
    const Vector3d f = calib.camera.Bearing(Vector2d(2.0, 10.0));
    Eigen::Isometry3d T2 = T_W_B;
    T2.translation() += T_W_B.linear().col(0) * 0.3;
    SCOPED_TRACE("image border");
    CheckCase({T_W_B, T2, T_W_C * (f / f.z() * 12.0)}, calib);
  }
  {  // Far point (rho ~ 1e-3) and absolute orientations near pi.
    const Eigen::Isometry3d G = MakePose(ExpSO3(Vector3d(0.2, -0.3, 1.0).normalized() * (M_PI - 1e-3)),
                                         Vector3d(1, 2, 3));
    Eigen::Isometry3d T2 = T_W_B;
    T2.translation() += T_W_B.linear().col(0) * 1.0;
    SCOPED_TRACE("near pi, far");
    CheckCase({G * T_W_B, G * T2, G * (T_W_C * Vector3d(3.0, 1.0, 900.0))}, calib);
  }
}

TEST(Reprojection, InvalidConfigurationsAreRejected) {
  const Calibration calib = MakeCalib(false);
  double ph[7], pt[7];
  PoseBlock(Eigen::Isometry3d::Identity(), ph);
  PoseBlock(Eigen::Isometry3d::Identity(), pt);
  double rho = -0.1;
  double const* params[] = {ph, pt, &rho};
  double r[2];
  std::unique_ptr<ceres::CostFunction> mono(ReprojectionFactor::Create(Vector2d(600, 180), Vector2d(600, 180), calib, 1));
  EXPECT_FALSE(mono->Evaluate(params, r, nullptr));
  // Target turned around: the point is behind the camera.
  rho = 0.1;
  Eigen::Isometry3d back = MakePose(ExpSO3(Vector3d(0, 0, M_PI)), Vector3d::Zero());
  PoseBlock(back, pt);
  EXPECT_FALSE(mono->Evaluate(params, r, nullptr));
  EXPECT_THROW(ReprojectionFactor(Vector2d(1, 1), Vector2d(1, 1), calib, 0.0), ConfigError);
  Calibration mono_calib = calib;
  mono_calib.stereo_baseline_m = 0.0;
  EXPECT_THROW(SameFrameStereoFactor(Vector2d(1, 1), Vector2d(1, 1), mono_calib, 1.0), ConfigError);
}

}  // namespace
}  // namespace avslam
