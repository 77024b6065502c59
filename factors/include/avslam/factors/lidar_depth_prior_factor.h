#pragma once
/// \file
/// Lidar depth prior on an inverse-depth landmark (LIMO: J. Graeter, A. Wilczynski,
/// M. Lauer, "LIMO: Lidar-Monocular Visual Odometry", IROS 2018, sec. III-B:
/// depth from Lidar points near the feature, used as a prior in the bundle
/// adjustment).
///
/// Residual (1): r = (1 / rho - d_lidar) / sigma_d, with rho the landmark's inverse
/// depth along its host camera's optical axis (ReprojectionFactor's parameter,
/// rho = 1 / z_Ch), d_lidar and sigma_d (m) from the association front end
/// (avslam::FeatureDepth: depth along the host camera's z axis and its 1-sigma).
/// Block: inverse_depth (1). Frame: host camera C_h. Units: m before whitening.
/// Jacobian: analytic, dr/drho = -1 / (rho^2 sigma_d); CreateAutoDiff() gives the
/// AutoDiff twin for benchmarks and tests. Evaluate returns false for rho <= 0.
/// Use with a robust loss (FactorLossesConfig::lidar_depth, Huber by default):
/// the association can pick a background point at a depth edge.

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include "avslam/core/measurements.h"

namespace avslam {

namespace internal {
/// 1 / sigma_m of a Lidar depth measurement; throws ConfigError naming `who`
/// if depth_m <= 0 or sigma_m <= 0 (or either is not finite). Shared by the
/// Lidar depth factors (host and target keyframe).
double CheckedDepthInvSigma(const char* who, double depth_m, double sigma_m);
}  // namespace internal

/// Analytic 1-D Lidar depth prior (see file comment).
class LidarDepthPriorFactor final : public ceres::SizedCostFunction<1, 1> {
 public:
  /// Throws ConfigError if depth_m <= 0 or sigma_m <= 0 (or not finite).
  LidarDepthPriorFactor(double depth_m, double sigma_m);
  explicit LidarDepthPriorFactor(const FeatureDepth& d) : LidarDepthPriorFactor(d.depth_m, d.sigma_m) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  /// The same residual as a templated functor, for AutoDiff.
  struct Functor {
    double depth_m, inv_sigma;
    template <typename T>
    bool operator()(const T* inv_depth, T* r) const {
      if (!(inv_depth[0] > T(0.0))) return false;
      r[0] = (T(1.0) / inv_depth[0] - T(depth_m)) * T(inv_sigma);
      return true;
    }
  };
  /// AutoDiffCostFunction<Functor, 1, 1> with the same residual.
  static ceres::CostFunction* CreateAutoDiff(double depth_m, double sigma_m);

  double depth_m() const { return depth_m_; }
  double sigma_m() const { return 1.0 / inv_sigma_; }

 private:
  double depth_m_;
  double inv_sigma_;
};

}  // namespace avslam
