// The estimator's seam to the factors library (see factor_adapters.h).
#include "factor_adapters.h"

#include <algorithm>
#include <cmath>

#include "avslam/factors/lidar_depth_prior_factor.h"
#include "avslam/factors/lidar_target_depth_factor.h"
#include "avslam/factors/nonholonomic_factor.h"
#include "avslam/factors/prior_factors.h"
#include "avslam/factors/reprojection_factor.h"
#include "avslam/factors/zero_motion_factors.h"

namespace avslam {

Eigen::Vector3d BearingOfPixel(const PinholeCamera& camera, const Eigen::Vector2d& uv) {
  return HostBearing(camera, uv);
}

ceres::CostFunction* MakeReprojectionCost(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target,
                                          const Calibration& calib, const NoiseConfig& noise) {
  // Analytic Jacobians (checked against AutoDiff and numeric differences in
  // tests/factors/reprojection_factor_test.cc); ~11x faster to evaluate.
  return new AnalyticReprojectionFactor(uv_host, uv_target, calib, noise.pixel_sigma);
}

ceres::CostFunction* MakeHostDepthCost(double depth_m, double sigma_m) {
  return new LidarDepthPriorFactor(depth_m, sigma_m);
}

ceres::CostFunction* MakeTargetDepthCost(const Eigen::Vector2d& uv_host, const Calibration& calib, double depth_m,
                                         double sigma_m) {
  return new AnalyticLidarTargetDepthFactor(uv_host, calib, depth_m, sigma_m);
}

namespace {
// A gated-out vertical row keeps its place with no weight (1e-12 of a 1 m/s sigma's).
constexpr double kNoVerticalSigma = 1e6;
}  // namespace

ceres::CostFunction* MakeNonholonomicCost(const Calibration& calib, const NoiseConfig& noise,
                                          const Eigen::Vector3d& omega_B, double speed, bool vertical) {
  return NonHolonomicFactor::Create(calib.T_B_V, noise.NonholonomicLateralSigma(omega_B.z(), speed),
                                    vertical ? noise.nonholonomic_vertical_sigma : kNoVerticalSigma);
}

ceres::CostFunction* MakeNonholonomicMountCost(const Calibration& calib, const NoiseConfig& noise,
                                               const Eigen::Vector3d& omega_B, double speed, bool vertical) {
  return NonHolonomicMountFactor::Create(calib.T_B_V, noise.NonholonomicLateralSigma(omega_B.z(), speed),
                                         vertical ? noise.nonholonomic_vertical_sigma : kNoVerticalSigma, omega_B);
}

ceres::CostFunction* MakeMountPriorCost(const NoiseConfig& noise) {
  // A Gaussian prior on a 3-vector (the velocity prior's residual); a zero
  // sigma pins that entry (1 um / 1 urad).
  const double sa = std::max(noise.nonholonomic_mount_angle_sigma_rad, 1e-6);
  const double sl = std::max(noise.nonholonomic_mount_lever_sigma_m, 1e-6);
  return VelocityPriorFactor::Create(Eigen::Vector3d::Zero(), Eigen::Vector3d(sa * sa, sa * sa, sl * sl).asDiagonal());
}

ceres::CostFunction* MakeZeroVelocityCost(const NoiseConfig& noise) {
  return new ZeroVelocityFactor(noise.zero_velocity_sigma);
}

}  // namespace avslam
