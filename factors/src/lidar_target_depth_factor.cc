#include "avslam/factors/lidar_target_depth_factor.h"

#include "avslam/core/manifold.h"

namespace avslam {

LidarTargetDepthFactor::LidarTargetDepthFactor(const Eigen::Vector2d& uv_host, const Calibration& calib,
                                               double depth_m, double sigma_m)
    : f_host_(HostBearing(calib.camera, uv_host)),
      T_B_C_(calib.T_B_C),
      depth_m_(depth_m),
      inv_sigma_(internal::CheckedDepthInvSigma("LidarTargetDepthFactor", depth_m, sigma_m)) {}

ceres::CostFunction* LidarTargetDepthFactor::Create(const Eigen::Vector2d& uv_host, const Calibration& calib,
                                                    double depth_m, double sigma_m) {
  return new ceres::AutoDiffCostFunction<LidarTargetDepthFactor, 1, 7, 7, 1>(
      new LidarTargetDepthFactor(uv_host, calib, depth_m, sigma_m));
}

AnalyticLidarTargetDepthFactor::AnalyticLidarTargetDepthFactor(const Eigen::Vector2d& uv_host,
                                                               const Calibration& calib, double depth_m,
                                                               double sigma_m)
    : f_host_(HostBearing(calib.camera, uv_host)),
      R_B_C_(calib.T_B_C.linear()),
      t_B_C_(calib.T_B_C.translation()),
      depth_m_(depth_m),
      inv_sigma_(internal::CheckedDepthInvSigma("AnalyticLidarTargetDepthFactor", depth_m, sigma_m)) {}

bool AnalyticLidarTargetDepthFactor::Evaluate(double const* const* parameters, double* residuals,
                                              double** jacobians) const {
  return Compute(parameters, residuals, jacobians, false);
}

bool AnalyticLidarTargetDepthFactor::EvaluateTangent(double const* const* parameters, double* residuals,
                                                     double** jacobians) const {
  return Compute(parameters, residuals, jacobians, true);
}

bool AnalyticLidarTargetDepthFactor::TangentSpaceOf(int block, const ceres::Manifold* manifold) const {
  if (block == 2) return manifold == nullptr;
  return (block == 0 || block == 1) && dynamic_cast<const PoseManifold*>(manifold) != nullptr;
}

bool AnalyticLidarTargetDepthFactor::Compute(double const* const* parameters, double* residuals,
                                             double** jacobians, bool tangent) const {
  const double rho = parameters[2][0];
  if (!(rho > 0.0)) return false;
  const internal::HostTargetPoint h = internal::HostToTarget(f_host_, R_B_C_, t_B_C_, parameters);
  if (!(h.q.z() > 0.0)) return false;
  residuals[0] = (h.q.z() / rho - depth_m_) * inv_sigma_;
  if (!jacobians) return true;
  const Eigen::Matrix<double, 1, 3, Eigen::RowMajor> A(0.0, 0.0, inv_sigma_ / rho);  // d r / d q
  internal::WriteHostTargetJacobians<1>(h, R_B_C_, A, tangent, jacobians);
  // z = q.z / rho: d z / d rho has a second term beside d q.z / d rho / rho.
  if (jacobians[2]) jacobians[2][0] -= inv_sigma_ * h.q.z() / (rho * rho);
  return true;
}

}  // namespace avslam
