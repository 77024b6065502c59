#pragma once
/// \file
/// Visual reprojection of an inverse-depth landmark anchored in its host keyframe.
///
/// Parametrisation (Civera, Davison, Montiel, "Inverse Depth Parametrization
/// for Monocular SLAM", T-RO 2008; host-anchored as in VINS-Mono, Qin et al.
/// T-RO 2018, eq. (16)): the landmark is p_Ch = f_h / rho, where f_h =
/// (x_n, y_n, 1) is the undistorted normalised bearing of the HOST observation
/// (fixed, not estimated) and rho = 1 / z_Ch is the inverse of the depth along
/// the host camera's optical axis (the quantity LidarDepthPriorFactor constrains).
///
/// Frames: poses T_W_B [qx qy qz qw px py pz] (avslam::PoseManifold); the camera
/// extrinsic T_B_C and intrinsics (PinholeCamera, radtan distortion) are CONSTANTS
/// taken from avslam::Calibration when the factor is built (the extrinsic is
/// calibrated offline; estimating it would need a fourth block). The point is
/// mapped in homogeneous form, scaled by rho,
///   q_Ct = R_Ct_Ch f_h + rho t_Ct_Ch,   T_Ct_Ch = T_C_B T_W_Bt^-1 T_W_Bh T_B_C,
/// which stays finite for points at infinity (rho -> 0).
///
/// Residuals (pixels / sigma_px, u right, v down):
///   ReprojectionFactor (2):       pi(q_Ct) - uv_target
///     blocks: pose_host (7), pose_target (7), inverse_depth (1)
///   StereoReprojectionFactor (4): [pi(q_Ct) - uv_left; pi(q_Ct - rho [b,0,0]) - uv_right]
///     in the target keyframe, right camera at +baseline b along C's x (rectified);
///     blocks as ReprojectionFactor
///   SameFrameStereoFactor (2):    pi(f_h - rho [b,0,0]) - uv_right in the host frame
///     blocks: inverse_depth (1)
/// Evaluate returns false when rho < 0 or the point is behind the target camera.
/// Jacobians: Ceres AutoDiff w.r.t. the ambient parameters (project default);
/// AnalyticReprojectionFactor is the mono residual with analytic Jacobians (the
/// hot factor of a visual window; benchmarked against the AutoDiff one):
///   d q/d theta_h = -R_C_B R_W_Bt^T R_W_Bh [q_Bh]x,  d q/d p_h = rho R_C_B R_W_Bt^T,
///   d q/d theta_t = R_C_B [q_Bt]x,                   d q/d p_t = -rho R_C_B R_W_Bt^T,
///   d q/d rho = R_C_B (R_W_Bt^T (R_W_Bh t_B_C + p_h - p_t) - t_B_C),
/// times d pi/d q (PinholeCamera::Project), rotation columns mapped to the ambient
/// quaternion with PoseManifold::MinusJacobian (see imu_factor.h); through
/// TangentCostFunction, the same Jacobians without that lift.
/// Use with a robust loss (FactorLossesConfig::reprojection, Cauchy by default).

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avslam/core/calibration.h"
#include "avslam/core/camera.h"
#include "avslam/core/tangent_cost_function.h"

namespace avslam {

namespace internal {
/// Pinhole + radtan projection of a homogeneous camera-frame point (the templated
/// twin of PinholeCamera::Project for automatic differentiation; tested equal).
template <typename T>
bool ProjectPinhole(const PinholeCamera& cam, const Eigen::Matrix<T, 3, 1>& p, T* uv) {
  if (!(p.z() > T(1e-6))) return false;
  const T x = p.x() / p.z(), y = p.y() / p.z();
  T xd = x, yd = y;
  if (cam.HasDistortion()) {
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + T(cam.k1) * r2 + T(cam.k2) * r2 * r2;
    xd = x * radial + T(2.0 * cam.p1) * x * y + T(cam.p2) * (r2 + T(2.0) * x * x);
    yd = y * radial + T(cam.p1) * (r2 + T(2.0) * y * y) + T(2.0 * cam.p2) * x * y;
  }
  uv[0] = T(cam.fx) * xd + T(cam.cx);
  uv[1] = T(cam.fy) * yd + T(cam.cy);
  return true;
}

/// Host-to-target homogeneous point q_Ct = R_Ct_Ch f + rho t_Ct_Ch (see file comment).
template <typename T>
Eigen::Matrix<T, 3, 1> HostToTarget(const Eigen::Vector3d& f_host, const Eigen::Isometry3d& T_B_C,
                                    const T* pose_host, const T* pose_target, const T& rho) {
  const Eigen::Map<const Eigen::Quaternion<T>> q_W_Bh(pose_host), q_W_Bt(pose_target);
  const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_W_Bh(pose_host + 4), p_W_Bt(pose_target + 4);
  const Eigen::Matrix<T, 3, 3> R_B_C = T_B_C.linear().cast<T>();
  const Eigen::Matrix<T, 3, 1> t_B_C = T_B_C.translation().cast<T>();
  const Eigen::Matrix<T, 3, 1> q_Bh = R_B_C * f_host.cast<T>() + rho * t_B_C;
  const Eigen::Matrix<T, 3, 1> q_W = q_W_Bh.normalized() * q_Bh + rho * p_W_Bh;
  const Eigen::Matrix<T, 3, 1> q_Bt = q_W_Bt.normalized().conjugate() * (q_W - rho * p_W_Bt);
  return R_B_C.transpose() * (q_Bt - rho * t_B_C);
}
}  // namespace internal

/// Normalised host bearing f = (x_n, y_n, 1) of a (distorted) pixel.
Eigen::Vector3d HostBearing(const PinholeCamera& camera, const Eigen::Vector2d& uv_host);

namespace internal {
/// The homogeneous target point q_Ct of blocks (pose_host, pose_target,
/// inverse_depth) and the pieces of its Jacobians (the file comment's
/// formulas): what the analytic factors on a host-anchored landmark
/// (AnalyticReprojectionFactor, AnalyticLidarTargetDepthFactor) share.
struct HostTargetPoint {
  Eigen::Vector3d q;            ///< q_Ct
  Eigen::Quaterniond q_h, q_t;  ///< the normalised pose rotations
  Eigen::Matrix3d R_h;          ///< R_W_Bh
  Eigen::Matrix3d R_C_Bt;       ///< R_C_B R_W_Bt^T = d q / d q_W
  Eigen::Vector3d q_Bh, q_Bt;
  Eigen::Vector3d d_rho;        ///< d q / d rho
  double rho = 0.0;
};
HostTargetPoint HostToTarget(const Eigen::Vector3d& f_host, const Eigen::Matrix3d& R_B_C,
                             const Eigen::Vector3d& t_B_C, double const* const* parameters);
/// Given A = d r / d q (N x 3, row major), writes the residuals' Jacobians
/// of blocks 0 and 1 (N x 7 ambient, rotation columns lifted to the
/// quaternion with PoseManifold::MinusJacobian, or N x 6 tangent) and
/// A d q / d rho into block 2 (N x 1), for the blocks requested. N = 1, 2.
template <int N>
void WriteHostTargetJacobians(const HostTargetPoint& h, const Eigen::Matrix3d& R_B_C,
                              const Eigen::Matrix<double, N, 3, Eigen::RowMajor>& A, bool tangent,
                              double** jacobians);
}  // namespace internal

/// Mono reprojection into a target keyframe (see file comment). 2 residuals.
class ReprojectionFactor {
 public:
  ReprojectionFactor(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target, const Calibration& calib,
                     double sigma_px);
  template <typename T>
  bool operator()(const T* pose_host, const T* pose_target, const T* inv_depth, T* r) const {
    if (inv_depth[0] < T(0.0)) return false;
    const Eigen::Matrix<T, 3, 1> q = internal::HostToTarget(f_host_, T_B_C_, pose_host, pose_target, inv_depth[0]);
    T uv[2];
    if (!internal::ProjectPinhole(camera_, q, uv)) return false;
    r[0] = (uv[0] - T(uv_target_.x())) * T(inv_sigma_);
    r[1] = (uv[1] - T(uv_target_.y())) * T(inv_sigma_);
    return true;
  }
  /// AutoDiffCostFunction<ReprojectionFactor, 2, 7, 7, 1>.
  static ceres::CostFunction* Create(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target,
                                     const Calibration& calib, double sigma_px);
  const Eigen::Vector3d& host_bearing() const { return f_host_; }

 private:
  Eigen::Vector3d f_host_;
  Eigen::Vector2d uv_target_;
  Eigen::Isometry3d T_B_C_;
  PinholeCamera camera_;
  double inv_sigma_;
};

/// ReprojectionFactor with analytic Jacobians (see file comment). 2 residuals,
/// blocks pose_host (7), pose_target (7), inverse_depth (1).
class AnalyticReprojectionFactor final : public ceres::SizedCostFunction<2, 7, 7, 1>, public TangentCostFunction {
 public:
  AnalyticReprojectionFactor(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target,
                             const Calibration& calib, double sigma_px);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  /// Pose Jacobians 2 x 6 in PoseManifold's tangent space (d theta, d p).
  bool EvaluateTangent(double const* const* parameters, double* residuals, double** jacobians) const override;
  bool TangentSpaceOf(int block, const ceres::Manifold* manifold) const override;

 private:
  bool Compute(double const* const* parameters, double* residuals, double** jacobians, bool tangent) const;
  Eigen::Vector3d f_host_;
  Eigen::Vector2d uv_target_;
  Eigen::Matrix3d R_B_C_;
  Eigen::Vector3d t_B_C_;
  PinholeCamera camera_;
  double inv_sigma_;
};

/// Stereo reprojection (left and right camera) into a target keyframe. 4 residuals.
class StereoReprojectionFactor {
 public:
  /// uv_right = (u_left - disparity, v_left) for rectified stereo.
  StereoReprojectionFactor(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target_left,
                           const Eigen::Vector2d& uv_target_right, const Calibration& calib, double sigma_px);
  template <typename T>
  bool operator()(const T* pose_host, const T* pose_target, const T* inv_depth, T* r) const {
    if (inv_depth[0] < T(0.0)) return false;
    const Eigen::Matrix<T, 3, 1> q = internal::HostToTarget(f_host_, T_B_C_, pose_host, pose_target, inv_depth[0]);
    Eigen::Matrix<T, 3, 1> q_right = q;
    q_right.x() -= inv_depth[0] * T(baseline_);
    T uv[2], uv_r[2];
    if (!internal::ProjectPinhole(camera_, q, uv) || !internal::ProjectPinhole(camera_, q_right, uv_r)) return false;
    r[0] = (uv[0] - T(uv_left_.x())) * T(inv_sigma_);
    r[1] = (uv[1] - T(uv_left_.y())) * T(inv_sigma_);
    r[2] = (uv_r[0] - T(uv_right_.x())) * T(inv_sigma_);
    r[3] = (uv_r[1] - T(uv_right_.y())) * T(inv_sigma_);
    return true;
  }
  /// AutoDiffCostFunction<StereoReprojectionFactor, 4, 7, 7, 1>.
  static ceres::CostFunction* Create(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target_left,
                                     const Eigen::Vector2d& uv_target_right, const Calibration& calib,
                                     double sigma_px);

 private:
  Eigen::Vector3d f_host_;
  Eigen::Vector2d uv_left_, uv_right_;
  Eigen::Isometry3d T_B_C_;
  PinholeCamera camera_;
  double baseline_;
  double inv_sigma_;
};

/// The host frame's own right-camera observation: constrains the inverse depth
/// alone (2 residuals, block: inverse_depth).
class SameFrameStereoFactor {
 public:
  SameFrameStereoFactor(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_host_right,
                        const Calibration& calib, double sigma_px);
  template <typename T>
  bool operator()(const T* inv_depth, T* r) const {
    if (inv_depth[0] < T(0.0)) return false;
    Eigen::Matrix<T, 3, 1> q = f_host_.cast<T>();
    q.x() -= inv_depth[0] * T(baseline_);
    T uv[2];
    if (!internal::ProjectPinhole(camera_, q, uv)) return false;
    r[0] = (uv[0] - T(uv_right_.x())) * T(inv_sigma_);
    r[1] = (uv[1] - T(uv_right_.y())) * T(inv_sigma_);
    return true;
  }
  /// AutoDiffCostFunction<SameFrameStereoFactor, 2, 1>.
  static ceres::CostFunction* Create(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_host_right,
                                     const Calibration& calib, double sigma_px);

 private:
  Eigen::Vector3d f_host_;
  Eigen::Vector2d uv_right_;
  PinholeCamera camera_;
  double baseline_;
  double inv_sigma_;
};

}  // namespace avslam
