#include "avslam/factors/reprojection_factor.h"

#include <cmath>
#include <string>

#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"

namespace avslam {

namespace {
double InvSigma(double sigma_px, const char* who) {
  if (!(sigma_px > 0.0) || !std::isfinite(sigma_px)) {
    throw ConfigError(std::string(who) + ": sigma_px = " + std::to_string(sigma_px) + "; must be > 0");
  }
  return 1.0 / sigma_px;
}
double Baseline(const Calibration& calib, const char* who) {
  if (!(calib.stereo_baseline_m > 0.0) || !std::isfinite(calib.stereo_baseline_m)) {
    throw ConfigError(std::string(who) + ": calibration.stereo_baseline_m = " +
                      std::to_string(calib.stereo_baseline_m) + "; must be > 0 for stereo");
  }
  return calib.stereo_baseline_m;
}
}  // namespace

Eigen::Vector3d HostBearing(const PinholeCamera& camera, const Eigen::Vector2d& uv_host) {
  const Eigen::Vector3d b = camera.Bearing(uv_host);
  return b / b.z();
}

ReprojectionFactor::ReprojectionFactor(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target,
                                       const Calibration& calib, double sigma_px)
    : f_host_(HostBearing(calib.camera, uv_host)),
      uv_target_(uv_target),
      T_B_C_(calib.T_B_C),
      camera_(calib.camera),
      inv_sigma_(InvSigma(sigma_px, "ReprojectionFactor")) {}

ceres::CostFunction* ReprojectionFactor::Create(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_target,
                                                const Calibration& calib, double sigma_px) {
  return new ceres::AutoDiffCostFunction<ReprojectionFactor, 2, 7, 7, 1>(
      new ReprojectionFactor(uv_host, uv_target, calib, sigma_px));
}

AnalyticReprojectionFactor::AnalyticReprojectionFactor(const Eigen::Vector2d& uv_host,
                                                       const Eigen::Vector2d& uv_target, const Calibration& calib,
                                                       double sigma_px)
    : f_host_(HostBearing(calib.camera, uv_host)),
      uv_target_(uv_target),
      R_B_C_(calib.T_B_C.linear()),
      t_B_C_(calib.T_B_C.translation()),
      camera_(calib.camera),
      inv_sigma_(InvSigma(sigma_px, "AnalyticReprojectionFactor")) {}

bool AnalyticReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                          double** jacobians) const {
  return Compute(parameters, residuals, jacobians, false);
}

bool AnalyticReprojectionFactor::EvaluateTangent(double const* const* parameters, double* residuals,
                                                 double** jacobians) const {
  return Compute(parameters, residuals, jacobians, true);
}

bool AnalyticReprojectionFactor::TangentSpaceOf(int block, const ceres::Manifold* manifold) const {
  if (block == 2) return manifold == nullptr;
  return (block == 0 || block == 1) && dynamic_cast<const PoseManifold*>(manifold) != nullptr;
}

bool AnalyticReprojectionFactor::Compute(double const* const* parameters, double* residuals, double** jacobians,
                                         bool tangent) const {
  if (!(parameters[2][0] >= 0.0)) return false;
  const internal::HostTargetPoint h = internal::HostToTarget(f_host_, R_B_C_, t_B_C_, parameters);
  if (!(h.q.z() > 1e-6)) return false;
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> Jpi;
  if (!camera_.Project(h.q, &uv, jacobians ? &Jpi : nullptr)) return false;
  residuals[0] = (uv.x() - uv_target_.x()) * inv_sigma_;
  residuals[1] = (uv.y() - uv_target_.y()) * inv_sigma_;
  if (!jacobians) return true;
  const Eigen::Matrix<double, 2, 3, Eigen::RowMajor> A = inv_sigma_ * Jpi;  // d r / d q
  internal::WriteHostTargetJacobians<2>(h, R_B_C_, A, tangent, jacobians);
  return true;
}

namespace internal {

HostTargetPoint HostToTarget(const Eigen::Vector3d& f_host, const Eigen::Matrix3d& R_B_C,
                             const Eigen::Vector3d& t_B_C, double const* const* parameters) {
  using Eigen::Vector3d;
  HostTargetPoint h;
  h.rho = parameters[2][0];
  h.q_h = Eigen::Map<const Eigen::Quaterniond>(parameters[0]).normalized();
  h.q_t = Eigen::Map<const Eigen::Quaterniond>(parameters[1]).normalized();
  const Eigen::Map<const Vector3d> p_h(parameters[0] + 4), p_t(parameters[1] + 4);
  h.R_h = h.q_h.toRotationMatrix();
  const Eigen::Matrix3d R_tT = h.q_t.toRotationMatrix().transpose();
  h.q_Bh = R_B_C * f_host + h.rho * t_B_C;
  const Vector3d q_W = h.R_h * h.q_Bh + h.rho * p_h;
  h.q_Bt = R_tT * (q_W - h.rho * p_t);
  h.q = R_B_C.transpose() * (h.q_Bt - h.rho * t_B_C);
  h.R_C_Bt = R_B_C.transpose() * R_tT;
  h.d_rho = h.R_C_Bt * (h.R_h * t_B_C + p_h - p_t) - R_B_C.transpose() * t_B_C;
  return h;
}

template <int N>
void WriteHostTargetJacobians(const HostTargetPoint& h, const Eigen::Matrix3d& R_B_C,
                              const Eigen::Matrix<double, N, 3, Eigen::RowMajor>& A, bool tangent,
                              double** jacobians) {
  using MN3 = Eigen::Matrix<double, N, 3, Eigen::RowMajor>;
  const MN3 AR = A * h.R_C_Bt;  // d r / d q_W
  auto rotation_ambient = [](const Eigen::Quaterniond& qq) {
    const double x[7] = {qq.x(), qq.y(), qq.z(), qq.w(), 0.0, 0.0, 0.0};
    Eigen::Matrix<double, 6, 7, Eigen::RowMajor> M;
    PoseManifold().MinusJacobian(x, M.data());
    return Eigen::Matrix<double, 3, 4>(M.topLeftCorner<3, 4>());
  };
  // Pose block: rotation columns d r / d theta (lifted to the quaternion for
  // Ceres), then the translation columns.
  auto pose_block = [&](double* out, const MN3& d_theta, const Eigen::Quaterniond& qq, const MN3& d_p) {
    if (tangent) {
      Eigen::Map<Eigen::Matrix<double, N, 6, Eigen::RowMajor>> J(out);
      J.template leftCols<3>() = d_theta;
      J.template rightCols<3>() = d_p;
    } else {
      Eigen::Map<Eigen::Matrix<double, N, 7, Eigen::RowMajor>> J(out);
      J.template leftCols<4>() = d_theta * rotation_ambient(qq);
      J.template rightCols<3>() = d_p;
    }
  };
  if (jacobians[0]) pose_block(jacobians[0], -AR * h.R_h * Hat(h.q_Bh), h.q_h, h.rho * AR);
  if (jacobians[1]) pose_block(jacobians[1], A * R_B_C.transpose() * Hat(h.q_Bt), h.q_t, -h.rho * AR);
  if (jacobians[2]) {
    Eigen::Map<Eigen::Matrix<double, N, 1>> d(jacobians[2]);
    d = A * h.d_rho;
  }
}

template void WriteHostTargetJacobians<1>(const HostTargetPoint&, const Eigen::Matrix3d&,
                                          const Eigen::Matrix<double, 1, 3, Eigen::RowMajor>&, bool, double**);
template void WriteHostTargetJacobians<2>(const HostTargetPoint&, const Eigen::Matrix3d&,
                                          const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>&, bool, double**);

}  // namespace internal

StereoReprojectionFactor::StereoReprojectionFactor(const Eigen::Vector2d& uv_host,
                                                   const Eigen::Vector2d& uv_target_left,
                                                   const Eigen::Vector2d& uv_target_right,
                                                   const Calibration& calib, double sigma_px)
    : f_host_(HostBearing(calib.camera, uv_host)),
      uv_left_(uv_target_left),
      uv_right_(uv_target_right),
      T_B_C_(calib.T_B_C),
      camera_(calib.camera),
      baseline_(Baseline(calib, "StereoReprojectionFactor")),
      inv_sigma_(InvSigma(sigma_px, "StereoReprojectionFactor")) {}

ceres::CostFunction* StereoReprojectionFactor::Create(const Eigen::Vector2d& uv_host,
                                                      const Eigen::Vector2d& uv_target_left,
                                                      const Eigen::Vector2d& uv_target_right,
                                                      const Calibration& calib, double sigma_px) {
  return new ceres::AutoDiffCostFunction<StereoReprojectionFactor, 4, 7, 7, 1>(
      new StereoReprojectionFactor(uv_host, uv_target_left, uv_target_right, calib, sigma_px));
}

SameFrameStereoFactor::SameFrameStereoFactor(const Eigen::Vector2d& uv_host, const Eigen::Vector2d& uv_host_right,
                                             const Calibration& calib, double sigma_px)
    : f_host_(HostBearing(calib.camera, uv_host)),
      uv_right_(uv_host_right),
      camera_(calib.camera),
      baseline_(Baseline(calib, "SameFrameStereoFactor")),
      inv_sigma_(InvSigma(sigma_px, "SameFrameStereoFactor")) {}

ceres::CostFunction* SameFrameStereoFactor::Create(const Eigen::Vector2d& uv_host,
                                                   const Eigen::Vector2d& uv_host_right, const Calibration& calib,
                                                   double sigma_px) {
  return new ceres::AutoDiffCostFunction<SameFrameStereoFactor, 2, 1>(
      new SameFrameStereoFactor(uv_host, uv_host_right, calib, sigma_px));
}

}  // namespace avslam
