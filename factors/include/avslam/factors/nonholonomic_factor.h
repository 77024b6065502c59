#pragma once
/// \file
/// Non-holonomic pseudo-measurement: a road vehicle does not slide sideways or
/// jump, so the lateral and vertical velocity of the vehicle frame V are ~0.
/// (Dissanayake, Sukkarieh, Nebot, Durrant-Whyte, "The aiding of a low-cost
/// strapdown inertial measurement unit using vehicle model constraints for land
/// vehicle applications", IEEE T-RA 17(5), 2001, sec. III.)
///
/// Residual (2), m/s / sigma:
///   v_V = R_B_V^T (R_W_B^T v_W + omega_B x t_B_V),   r = [v_V.y / sigma_lat, v_V.z / sigma_vert]
/// with V: x forward, y left, z up (T_B_V from avslam::Calibration), omega_B the
/// bias-corrected body rate at the state (lever-arm term; 0 if unknown).
/// Blocks: pose T_W_B [qx qy qz qw px py pz] (7, avslam::PoseManifold), v_W (3).
/// Jacobians: Ceres AutoDiff. Not valid while the wheels slip; apply at every
/// state or every n-th (NonHolonomicOptions::every_n_states).

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "avslam/core/status.h"

namespace avslam {

/// When and how strongly the non-holonomic constraint is applied.
struct NonHolonomicOptions {
  bool enabled = true;
  double sigma_lateral_mps = 0.1;
  double sigma_vertical_mps = 0.1;
  int every_n_states = 1;  ///< 1 = at every state

  Status Validate(const std::string& prefix = "nonholonomic") const;
};
void from_json(const nlohmann::json& j, NonHolonomicOptions& o);
void to_json(nlohmann::json& j, const NonHolonomicOptions& o);

/// Lateral/vertical velocity of V is zero (see file comment).
class NonHolonomicFactor {
 public:
  NonHolonomicFactor(const Eigen::Isometry3d& T_B_V, double sigma_lateral_mps, double sigma_vertical_mps,
                     const Eigen::Vector3d& omega_B = Eigen::Vector3d::Zero());
  template <typename T>
  bool operator()(const T* pose, const T* v_W, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_W_B(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> v(v_W);
    const Eigen::Matrix<T, 3, 1> v_B = q_W_B.normalized().conjugate() * v + lever_.cast<T>();
    const Eigen::Matrix<T, 3, 1> v_V = R_V_B_.cast<T>() * v_B;
    r[0] = v_V.y() * T(inv_sigma_lat_);
    r[1] = v_V.z() * T(inv_sigma_vert_);
    return true;
  }
  /// AutoDiffCostFunction<NonHolonomicFactor, 2, 7, 3>.
  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_B_V, double sigma_lateral_mps,
                                     double sigma_vertical_mps,
                                     const Eigen::Vector3d& omega_B = Eigen::Vector3d::Zero());
  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_B_V, const NonHolonomicOptions& o,
                                     const Eigen::Vector3d& omega_B = Eigen::Vector3d::Zero()) {
    return Create(T_B_V, o.sigma_lateral_mps, o.sigma_vertical_mps, omega_B);
  }

 private:
  Eigen::Matrix3d R_V_B_;
  Eigen::Vector3d lever_;  // omega_B x t_B_V
  double inv_sigma_lat_, inv_sigma_vert_;
};

/// The non-holonomic residual with the vehicle frame's mounting estimated:
/// a third block m = [dpitch, dyaw, dx] (rad, rad, m) corrects the nominal
/// T_B_V0 (from avslam::Calibration) to
///   R_B_V = R_B_V0 Exp([0, dpitch, dyaw]),   t_B_V = t_B_V0 + [dx, 0, 0],
/// and
///   v_V = R_B_V^T (R_W_B^T v_W + omega_B x t_B_V),   r = [v_V.y / sigma_lat, v_V.z / sigma_vert].
/// Why: an IMU is never mounted exactly along the car's axes, nor at the
/// point that does not slide (the rear axle). A pitch misalignment a makes
/// the true v_V.z = a |v| (KITTI's OXTS: 0.4-0.8 deg, ~0.15 m/s at 50 km/h),
/// and an IMU d metres behind the rear axle moves sideways at -d omega_z in
/// every turn. Forced to zero, the first pulls the estimated speed down and
/// the second the heading; as unknowns (the residual of Dissanayake et al.
/// 2001 above with the IMU-to-vehicle rotation and lever arm left free) both
/// are absorbed. Roll of V about its x axis does not change v_V.y/v_V.z
/// at first order for forward motion and is not estimated.
/// Blocks: pose T_W_B (7, avslam::PoseManifold), v_W (3), m (3). AutoDiff.
class NonHolonomicMountFactor {
 public:
  NonHolonomicMountFactor(const Eigen::Isometry3d& T_B_V0, double sigma_lateral_mps, double sigma_vertical_mps,
                          const Eigen::Vector3d& omega_B);
  template <typename T>
  bool operator()(const T* pose, const T* v_W, const T* mount, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_W_B(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> v(v_W);
    const Eigen::Matrix<T, 3, 1> t_B_V = t_B_V0_.cast<T>() + Eigen::Matrix<T, 3, 1>(mount[2], T(0), T(0));
    const Eigen::Matrix<T, 3, 1> v_B = q_W_B.normalized().conjugate() * v + omega_B_.cast<T>().cross(t_B_V);
    const Eigen::Matrix<T, 3, 1> v_V0 = R_V_B0_.cast<T>() * v_B;
    // v_V = Exp(-a) v_V0 with a = [0, dpitch, dyaw].
    const T minus_a[3] = {T(0), -mount[0], -mount[1]};
    T v_V[3];
    ceres::AngleAxisRotatePoint(minus_a, v_V0.data(), v_V);
    r[0] = v_V[1] * T(inv_sigma_lat_);
    r[1] = v_V[2] * T(inv_sigma_vert_);
    return true;
  }
  /// AutoDiffCostFunction<NonHolonomicMountFactor, 2, 7, 3, 3>.
  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_B_V0, double sigma_lateral_mps,
                                     double sigma_vertical_mps, const Eigen::Vector3d& omega_B);
  /// T_B_V0 corrected by the mounting m (the formula above): with it, the
  /// fixed NonHolonomicFactor gives this factor's residual at m.
  static Eigen::Isometry3d Mounted(const Eigen::Isometry3d& T_B_V0, const double* mount);

 private:
  Eigen::Matrix3d R_V_B0_;
  Eigen::Vector3d t_B_V0_, omega_B_;
  double inv_sigma_lat_, inv_sigma_vert_;
};

}  // namespace avslam
