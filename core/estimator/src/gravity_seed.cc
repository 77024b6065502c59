#include "gravity_seed.h"

#include <algorithm>
#include <cmath>

#include "avslam/core/error.h"

namespace avslam {

bool SeedGravity(const Config& config, const std::vector<TimedPose>& body_poses, const std::vector<ImuSample>& imu,
                 GravitySeed* seed, std::string* why) {
  GravityInitInput in;
  in.imu = imu;
  in.poses = body_poses;
  in.T_B_S = Eigen::Isometry3d::Identity();
  in.gravity_magnitude = config.noise.gravity;
  in.noise = config.noise.imu;
  in.imu_sample_model = config.noise.imu_sample_model == "instant" ? ImuSampleModel::kInstant : ImuSampleModel::kHeld;
  in.pose_position_sigma_m = 0.05;
  in.pose_rotation_sigma_rad = 2e-3;
  GravityInitResult r;
  try {
    r = MakeGravityInitializer(config.initializer)->Initialize(in);
  } catch (const Error& e) {
    *why = e.what();
    return false;
  }
  if (!r.success) {
    *why = r.method + ": " + r.reason;
    return false;
  }
  seed->method = r.method;
  seed->R_W_V = r.R_W_V;
  seed->roll = r.roll;
  seed->pitch = r.pitch;
  seed->roll_sigma = std::sqrt(std::max(0.0, r.rp_covariance(0, 0)));
  seed->pitch_sigma = std::sqrt(std::max(0.0, r.rp_covariance(1, 1)));
  seed->has_gyro_bias = r.has_gyro_bias;
  seed->gyro_bias = r.gyro_bias;
  seed->has_accel_bias = r.has_accel_bias;
  seed->accel_bias = r.accel_bias;
  return true;
}

}  // namespace avslam
