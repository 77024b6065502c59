#include "avslam/factors/nonholonomic_factor.h"

#include <cmath>

#include "avslam/core/error.h"
#include "avslam/core/json_util.h"
#include "avslam/core/lie.h"

namespace avslam {

Status NonHolonomicOptions::Validate(const std::string& prefix) const {
  Validator v(prefix);
  v.Gt("sigma_lateral_mps", sigma_lateral_mps, 0.0);
  v.Gt("sigma_vertical_mps", sigma_vertical_mps, 0.0);
  v.Ge("every_n_states", every_n_states, 1);
  v.Require(std::isfinite(sigma_lateral_mps) && std::isfinite(sigma_vertical_mps), "sigma", "non-finite",
            "must be finite");
  return v.status();
}

void from_json(const nlohmann::json& j, NonHolonomicOptions& o) {
  const std::string s = "nonholonomic";
  RejectUnknownKeys(j, {"enabled", "sigma_lateral_mps", "sigma_vertical_mps", "every_n_states"}, s);
  ReadOptional(j, "enabled", &o.enabled, s);
  ReadOptional(j, "sigma_lateral_mps", &o.sigma_lateral_mps, s);
  ReadOptional(j, "sigma_vertical_mps", &o.sigma_vertical_mps, s);
  ReadOptional(j, "every_n_states", &o.every_n_states, s);
}

void to_json(nlohmann::json& j, const NonHolonomicOptions& o) {
  j = nlohmann::json{{"enabled", o.enabled},
                     {"sigma_lateral_mps", o.sigma_lateral_mps},
                     {"sigma_vertical_mps", o.sigma_vertical_mps},
                     {"every_n_states", o.every_n_states}};
}

NonHolonomicFactor::NonHolonomicFactor(const Eigen::Isometry3d& T_B_V, double sigma_lateral_mps,
                                       double sigma_vertical_mps, const Eigen::Vector3d& omega_B)
    : R_V_B_(T_B_V.linear().transpose()), lever_(omega_B.cross(T_B_V.translation())) {
  NonHolonomicOptions o;
  o.sigma_lateral_mps = sigma_lateral_mps;
  o.sigma_vertical_mps = sigma_vertical_mps;
  o.Validate("NonHolonomicFactor").ThrowIfError();
  inv_sigma_lat_ = 1.0 / sigma_lateral_mps;
  inv_sigma_vert_ = 1.0 / sigma_vertical_mps;
}

ceres::CostFunction* NonHolonomicFactor::Create(const Eigen::Isometry3d& T_B_V, double sigma_lateral_mps,
                                                double sigma_vertical_mps, const Eigen::Vector3d& omega_B) {
  return new ceres::AutoDiffCostFunction<NonHolonomicFactor, 2, 7, 3>(
      new NonHolonomicFactor(T_B_V, sigma_lateral_mps, sigma_vertical_mps, omega_B));
}

NonHolonomicMountFactor::NonHolonomicMountFactor(const Eigen::Isometry3d& T_B_V0, double sigma_lateral_mps,
                                                 double sigma_vertical_mps, const Eigen::Vector3d& omega_B)
    : R_V_B0_(T_B_V0.linear().transpose()), t_B_V0_(T_B_V0.translation()), omega_B_(omega_B) {
  NonHolonomicOptions o;
  o.sigma_lateral_mps = sigma_lateral_mps;
  o.sigma_vertical_mps = sigma_vertical_mps;
  o.Validate("NonHolonomicMountFactor").ThrowIfError();
  if (!omega_B.allFinite()) throw ConfigError("NonHolonomicMountFactor: omega_B is not finite");
  inv_sigma_lat_ = 1.0 / sigma_lateral_mps;
  inv_sigma_vert_ = 1.0 / sigma_vertical_mps;
}

ceres::CostFunction* NonHolonomicMountFactor::Create(const Eigen::Isometry3d& T_B_V0, double sigma_lateral_mps,
                                                     double sigma_vertical_mps, const Eigen::Vector3d& omega_B) {
  return new ceres::AutoDiffCostFunction<NonHolonomicMountFactor, 2, 7, 3, 3>(
      new NonHolonomicMountFactor(T_B_V0, sigma_lateral_mps, sigma_vertical_mps, omega_B));
}

Eigen::Isometry3d NonHolonomicMountFactor::Mounted(const Eigen::Isometry3d& T_B_V0, const double* mount) {
  Eigen::Isometry3d T = T_B_V0;
  T.linear() = T_B_V0.linear() * ExpSO3(Eigen::Vector3d(0.0, mount[0], mount[1]));
  T.translation() = T_B_V0.translation() + Eigen::Vector3d(mount[2], 0.0, 0.0);
  return T;
}

}  // namespace avslam
