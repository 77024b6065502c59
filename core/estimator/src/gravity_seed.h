#pragma once
// Private: seeds gravity (roll/pitch), velocities and biases of the window
// from metric visual poses and IMU samples, for the switch to `vi`.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "avslam/core/types.h"
#include "avslam/estimator/config.h"
#include "avslam/initialization/gravity_initializer.h"

namespace avslam {

struct GravitySeed {
  std::string method;
  Eigen::Matrix3d R_W_V = Eigen::Matrix3d::Identity();
  double roll = 0.0, pitch = 0.0;  ///< of the first body frame, rad
  double roll_sigma = 0.0, pitch_sigma = 0.0;  ///< the initialiser's reported 1-sigma, rad
  bool has_gyro_bias = false, has_accel_bias = false;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero(), accel_bias = Eigen::Vector3d::Zero();
};

/// Runs the configured initialiser (config.initializer) on body poses T_V_B
/// and IMU samples; false (with the reason) when it fails.
bool SeedGravity(const Config& config, const std::vector<TimedPose>& body_poses, const std::vector<ImuSample>& imu,
                 GravitySeed* seed, std::string* why);

}  // namespace avslam
