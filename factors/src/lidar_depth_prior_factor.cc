#include "avslam/factors/lidar_depth_prior_factor.h"

#include <cmath>
#include <string>

#include "avslam/core/error.h"

namespace avslam {

namespace internal {
double CheckedDepthInvSigma(const char* who, double depth_m, double sigma_m) {
  if (!(depth_m > 0.0) || !std::isfinite(depth_m)) {
    throw ConfigError(std::string(who) + ": depth_m = " + std::to_string(depth_m) + "; must be > 0");
  }
  if (!(sigma_m > 0.0) || !std::isfinite(sigma_m)) {
    throw ConfigError(std::string(who) + ": sigma_m = " + std::to_string(sigma_m) + "; must be > 0");
  }
  return 1.0 / sigma_m;
}
}  // namespace internal

LidarDepthPriorFactor::LidarDepthPriorFactor(double depth_m, double sigma_m)
    : depth_m_(depth_m), inv_sigma_(internal::CheckedDepthInvSigma("LidarDepthPriorFactor", depth_m, sigma_m)) {}

bool LidarDepthPriorFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double rho = parameters[0][0];
  if (!(rho > 0.0) || !std::isfinite(rho)) return false;
  const double z = 1.0 / rho;
  residuals[0] = (z - depth_m_) * inv_sigma_;
  if (jacobians && jacobians[0]) jacobians[0][0] = -z * z * inv_sigma_;
  return true;
}

ceres::CostFunction* LidarDepthPriorFactor::CreateAutoDiff(double depth_m, double sigma_m) {
  const LidarDepthPriorFactor f(depth_m, sigma_m);  // validates
  return new ceres::AutoDiffCostFunction<Functor, 1, 1>(new Functor{f.depth_m_, f.inv_sigma_});
}

}  // namespace avslam
