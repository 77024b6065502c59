#pragma once
// Private: the cost functions the factor graph builds for vision, Lidar depth,
// non-holonomic and zero-velocity terms (all from the factors library), behind
// one seam so that the graph code does not depend on their signatures.

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "avslam/core/calibration.h"
#include "avslam/estimator/config.h"

namespace avslam {

/// Blocks (host pose 7, target pose 7, inverse depth 1); residual 2, whitened
/// by noise.pixel_sigma; pixels as measured (distortion is in the model).
ceres::CostFunction* MakeReprojectionCost(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target,
                                          const Calibration& calib, const NoiseConfig& noise);
/// Blocks (inverse depth 1): (1/rho - depth) / sigma.
ceres::CostFunction* MakeHostDepthCost(double depth_m, double sigma_m);
/// The Lidar depth of a landmark in a target keyframe (AnalyticLidarTargetDepthFactor).
ceres::CostFunction* MakeTargetDepthCost(const Eigen::Vector2d& uv_host, const Calibration& calib, double depth_m,
                                         double sigma_m);
/// Undistorted normalised bearing (x_n, y_n, 1) of a measured pixel.
Eigen::Vector3d BearingOfPixel(const PinholeCamera& camera, const Eigen::Vector2d& uv);
/// Blocks (pose 7, velocity 3): lateral and vertical vehicle-frame velocity
/// (lateral sigma from NoiseConfig::NonholonomicLateralSigma; `vertical`
/// false: the vertical row has no weight).
ceres::CostFunction* MakeNonholonomicCost(const Calibration& calib, const NoiseConfig& noise,
                                          const Eigen::Vector3d& omega_B, double speed, bool vertical = true);
/// Blocks (pose 7, velocity 3, mount 3): as above with the mounting
/// [dpitch, dyaw, dx] estimated and the lever arm of omega_B.
ceres::CostFunction* MakeNonholonomicMountCost(const Calibration& calib, const NoiseConfig& noise,
                                               const Eigen::Vector3d& omega_B, double speed, bool vertical = true);
/// Blocks (mount 3): the zero-mean prior of the mounting (config sigmas).
ceres::CostFunction* MakeMountPriorCost(const NoiseConfig& noise);
/// Blocks (velocity 3): v_W / sigma.
ceres::CostFunction* MakeZeroVelocityCost(const NoiseConfig& noise);

}  // namespace avslam
