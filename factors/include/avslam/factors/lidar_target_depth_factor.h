#pragma once
/// \file
/// Lidar depth of a landmark measured in a keyframe other than its host.
///
/// LidarDepthPriorFactor uses the Lidar depth of a feature in the frame that
/// hosts its landmark. A track seen in n keyframes usually has a Lidar depth
/// in each of them (one scan a camera frame); the other n - 1 tie the metric
/// scale of each target keyframe's pose to the Lidar directly, instead of
/// only through the host's depth and the reprojections (LIMO: J. Graeter,
/// A. Wilczynski, M. Lauer, "LIMO: Lidar-Monocular Visual Odometry",
/// IROS 2018, sec. III-B, uses the depth of every frame's features).
///
/// With the homogeneous target point of ReprojectionFactor,
///   q_Ct = R_Ct_Ch f_h + rho t_Ct_Ch = rho p_Ct,
/// the landmark's depth along the target camera's z axis is q_Ct.z / rho.
/// Residual (1): r = (q_Ct.z / rho - d_lidar) / sigma_d, d_lidar and sigma_d
/// (m) from the association front end in the target frame.
/// Blocks: pose_host (7), pose_target (7), inverse_depth (1), as
/// ReprojectionFactor. Frames: poses T_W_B (PoseManifold), T_B_C and the
/// host bearing are constants. Units: m before whitening.
/// Jacobians: analytic (AnalyticLidarTargetDepthFactor), from the target
/// point's Jacobians of AnalyticReprojectionFactor
/// (internal::HostToTarget, internal::WriteHostTargetJacobians):
///   d r / d x   = (1 / (rho sigma_d)) d q_Ct.z / d x   (x: the pose blocks),
///   d r / d rho = (d q_Ct.z / d rho / rho - q_Ct.z / rho^2) / sigma_d,
/// also in the tangent spaces (TangentCostFunction); LidarTargetDepthFactor
/// is the AutoDiff twin. Both are checked against numeric differences in
/// tests/factors/lidar_target_depth_factor_test.cc.
/// Evaluate returns false when rho <= 0 or the point is not in front of the
/// target camera. Use with the same robust loss as the host depth prior.

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avslam/core/calibration.h"
#include "avslam/core/tangent_cost_function.h"
#include "avslam/factors/lidar_depth_prior_factor.h"
#include "avslam/factors/reprojection_factor.h"

namespace avslam {

/// Depth of a host-anchored landmark in a target keyframe (see file
/// comment), templated for AutoDiff.
class LidarTargetDepthFactor {
 public:
  /// Throws ConfigError if depth_m <= 0 or sigma_m <= 0 (or not finite).
  LidarTargetDepthFactor(const Eigen::Vector2d& uv_host, const Calibration& calib, double depth_m, double sigma_m);

  template <typename T>
  bool operator()(const T* pose_host, const T* pose_target, const T* inv_depth, T* r) const {
    if (!(inv_depth[0] > T(0.0))) return false;
    const Eigen::Matrix<T, 3, 1> q = internal::HostToTarget(f_host_, T_B_C_, pose_host, pose_target, inv_depth[0]);
    if (!(q.z() > T(0.0))) return false;
    r[0] = (q.z() / inv_depth[0] - T(depth_m_)) * T(inv_sigma_);
    return true;
  }

  /// AutoDiffCostFunction<LidarTargetDepthFactor, 1, 7, 7, 1>.
  static ceres::CostFunction* Create(const Eigen::Vector2d& uv_host, const Calibration& calib, double depth_m,
                                     double sigma_m);

 private:
  Eigen::Vector3d f_host_;
  Eigen::Isometry3d T_B_C_;
  double depth_m_;
  double inv_sigma_;
};

/// LidarTargetDepthFactor with analytic Jacobians. 1 residual, blocks
/// pose_host (7), pose_target (7), inverse_depth (1).
class AnalyticLidarTargetDepthFactor final : public ceres::SizedCostFunction<1, 7, 7, 1>, public TangentCostFunction {
 public:
  /// Throws ConfigError if depth_m <= 0 or sigma_m <= 0 (or not finite).
  AnalyticLidarTargetDepthFactor(const Eigen::Vector2d& uv_host, const Calibration& calib, double depth_m,
                                 double sigma_m);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  /// Pose Jacobians 1 x 6 in PoseManifold's tangent space (d theta, d p).
  bool EvaluateTangent(double const* const* parameters, double* residuals, double** jacobians) const override;
  bool TangentSpaceOf(int block, const ceres::Manifold* manifold) const override;

 private:
  bool Compute(double const* const* parameters, double* residuals, double** jacobians, bool tangent) const;
  Eigen::Vector3d f_host_;
  Eigen::Matrix3d R_B_C_;
  Eigen::Vector3d t_B_C_;
  double depth_m_;
  double inv_sigma_;
};

}  // namespace avslam
