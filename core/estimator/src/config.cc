#include "avslam/estimator/config.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "avslam/core/error.h"
#include "avslam/core/json_util.h"

namespace avslam {

namespace {
bool OneOf(const std::string& v, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (v == n) return true;
  return false;
}
}  // namespace

bool IsValidModeName(const std::string& mode) { return OneOf(mode, {"imu", "rgbd", "vi", "auto"}); }

// Field lists: each X(name) expands once per member, so to_json, from_json
// and the list of known keys cannot disagree.
#define AVSLAM_SOLVER_FIELDS(X)                                                                          \
  X(linear_solver) X(trust_region) X(max_iterations) X(max_time_s) X(num_threads) X(function_tolerance) \
      X(gradient_tolerance) X(parameter_tolerance) X(initial_trust_region_radius) X(batch_linear_solver) \
          X(batch_max_iterations) X(window_solver)
#define AVSLAM_WINDOW_FIELDS(X)                                                                          \
  X(size) X(keyframe_parallax_px) X(keyframe_min_interval_s) X(keyframe_max_interval_s)                  \
      X(keyframe_min_tracked) X(max_landmarks) X(min_observations) X(min_landmark_depth_m)               \
          X(max_landmark_depth_m) X(imu_mode_keyframe_interval_s) X(keep_history) X(lidar_depth_every_keyframe)
#define AVSLAM_LOSS_FIELDS(X) X(reprojection) X(reprojection_scale) X(depth) X(depth_scale) X(chi2_gate)
#define AVSLAM_NOISE_FIELDS(X)                                                                             \
  X(pixel_sigma) X(depth_sigma_m) X(depth_sigma_relative) X(nonholonomic_lateral_sigma)                    \
      X(nonholonomic_vertical_sigma) X(nonholonomic_vertical_gate) X(nonholonomic_lateral_accel_gain) X(nonholonomic_mount_angle_sigma_rad) X(nonholonomic_mount_lever_sigma_m) X(imu_sample_model) X(imu_gap_gyro_density) X(imu_gap_accel_density) X(zero_velocity_sigma) X(stationary_gyro_threshold)                   \
          X(stationary_accel_threshold) X(stationary_window_s) X(zero_velocity_max_speed) X(gravity) X(initial_position_sigma_m) X(initial_rotation_sigma_rad) \
              X(initial_velocity_sigma) X(initial_gyro_bias_sigma) X(initial_accel_bias_sigma)             \
                  X(rgbd_velocity_sigma)
#define AVSLAM_IMU_NOISE_FIELDS(X) X(gyro_noise_density) X(accel_noise_density) X(gyro_random_walk) X(accel_random_walk)
#define AVSLAM_HEALTH_FIELDS(X)                                                                        \
  X(camera_timeout_s) X(imu_timeout_s) X(lidar_timeout_s) X(min_tracked_features) X(min_features_alone) X(imu_max_gap_s) X(imu_bridge_max_gap_s)     \
      X(gyro_saturation) X(accel_saturation) X(min_lidar_points) X(recovery_hold_s) X(max_speed)       \
          X(max_velocity_jump) X(max_gyro_bias) X(max_accel_bias) X(frozen_camera_frames)     \
              X(max_imu_visual_gap_m) X(max_acceleration)

#define AVSLAM_TO(name) j[#name] = c.name;
#define AVSLAM_KEY(name) #name,
#define AVSLAM_FROM(name) ReadOptional(j, #name, &c.name, kSection);

#define AVSLAM_DEFINE_JSON(Type, section, FIELDS)          \
  void to_json(nlohmann::json& j, const Type& c) {         \
    j = nlohmann::json::object();                          \
    FIELDS(AVSLAM_TO)                                      \
  }                                                        \
  void from_json(const nlohmann::json& j, Type& c) {       \
    static const std::string kSection = section;           \
    RejectUnknownKeys(j, {FIELDS(AVSLAM_KEY)}, kSection);  \
    FIELDS(AVSLAM_FROM)                                    \
  }

AVSLAM_DEFINE_JSON(SolverConfig, "solver", AVSLAM_SOLVER_FIELDS)
AVSLAM_DEFINE_JSON(WindowConfig, "window", AVSLAM_WINDOW_FIELDS)
AVSLAM_DEFINE_JSON(LossConfig, "loss", AVSLAM_LOSS_FIELDS)
AVSLAM_DEFINE_JSON(HealthConfig, "health", AVSLAM_HEALTH_FIELDS)

namespace {
void ImuNoiseToJson(nlohmann::json& j, const ImuNoise& c) {
  j = nlohmann::json::object();
  AVSLAM_IMU_NOISE_FIELDS(AVSLAM_TO)
}
void ImuNoiseFromJson(const nlohmann::json& j, ImuNoise& c) {
  static const std::string kSection = "noise.imu";
  RejectUnknownKeys(j, {AVSLAM_IMU_NOISE_FIELDS(AVSLAM_KEY)}, kSection);
  AVSLAM_IMU_NOISE_FIELDS(AVSLAM_FROM)
}
}  // namespace

void to_json(nlohmann::json& j, const NoiseConfig& c) {
  j = nlohmann::json::object();
  AVSLAM_NOISE_FIELDS(AVSLAM_TO)
  ImuNoiseToJson(j["imu"], c.imu);
}

void from_json(const nlohmann::json& j, NoiseConfig& c) {
  static const std::string kSection = "noise";
  RejectUnknownKeys(j, {AVSLAM_NOISE_FIELDS(AVSLAM_KEY) "imu"}, kSection);
  AVSLAM_NOISE_FIELDS(AVSLAM_FROM)
  if (j.contains("imu")) ImuNoiseFromJson(j.at("imu"), c.imu);
}

void to_json(nlohmann::json& j, const Config& c) {
  j = nlohmann::json::object();
  j["mode"] = c.mode;
  j["initializer"] = c.initializer;
  j["initializer_window_s"] = c.initializer_window_s;
  j["solver"] = c.solver;
  j["window"] = c.window;
  j["loss"] = c.loss;
  j["noise"] = c.noise;
  j["health"] = c.health;
}

void from_json(const nlohmann::json& j, Config& c) {
  static const std::string kSection = "config";
  RejectUnknownKeys(j, {"mode", "initializer", "initializer_window_s", "solver", "window", "loss", "noise", "health"},
                    kSection);
  ReadOptional(j, "mode", &c.mode, kSection);
  ReadOptional(j, "initializer", &c.initializer, kSection);
  ReadOptional(j, "initializer_window_s", &c.initializer_window_s, kSection);
  if (j.contains("solver")) from_json(j.at("solver"), c.solver);
  if (j.contains("window")) from_json(j.at("window"), c.window);
  if (j.contains("loss")) from_json(j.at("loss"), c.loss);
  if (j.contains("noise")) from_json(j.at("noise"), c.noise);
  if (j.contains("health")) from_json(j.at("health"), c.health);
}

#undef AVSLAM_TO
#undef AVSLAM_KEY
#undef AVSLAM_FROM
#undef AVSLAM_DEFINE_JSON

namespace {
// NaN fails the ordering checks already; this rejects infinity.
void RequireFinite(Validator* v, const char* field, double value) {
  v->Require(std::isnan(value) || std::isfinite(value), field, value, "must be finite");
}
}  // namespace

Status SolverConfig::Validate(const std::string& prefix) const {
  Validator v(prefix);
  const auto solvers = {"DENSE_SCHUR", "SPARSE_SCHUR", "DENSE_QR", "SPARSE_NORMAL_CHOLESKY", "ITERATIVE_SCHUR",
                        "DENSE_NORMAL_CHOLESKY"};
  v.Require(OneOf(linear_solver, solvers), "linear_solver", linear_solver,
            "must be one of DENSE_SCHUR, SPARSE_SCHUR, DENSE_QR, DENSE_NORMAL_CHOLESKY, SPARSE_NORMAL_CHOLESKY, "
            "ITERATIVE_SCHUR");
  v.Require(OneOf(batch_linear_solver, solvers), "batch_linear_solver", batch_linear_solver,
            "must be one of DENSE_SCHUR, SPARSE_SCHUR, DENSE_QR, DENSE_NORMAL_CHOLESKY, SPARSE_NORMAL_CHOLESKY, "
            "ITERATIVE_SCHUR");
  v.Require(OneOf(trust_region, {"LEVENBERG_MARQUARDT", "DOGLEG"}), "trust_region", trust_region,
            "must be LEVENBERG_MARQUARDT or DOGLEG");
  v.Require(OneOf(window_solver, {"schur", "ceres"}), "window_solver", window_solver, "must be schur or ceres");
  v.Ge("max_iterations", max_iterations, 1);
  v.Gt("max_time_s", max_time_s, 0.0);
  v.Ge("num_threads", num_threads, 1);
  v.Gt("function_tolerance", function_tolerance, 0.0);
  v.Gt("gradient_tolerance", gradient_tolerance, 0.0);
  v.Gt("parameter_tolerance", parameter_tolerance, 0.0);
  v.Gt("initial_trust_region_radius", initial_trust_region_radius, 0.0);
  v.Ge("batch_max_iterations", batch_max_iterations, 1);
  // Infinite values make a factor weightless or the problem meaningless.
  RequireFinite(&v, "function_tolerance", function_tolerance);
  RequireFinite(&v, "gradient_tolerance", gradient_tolerance);
  RequireFinite(&v, "parameter_tolerance", parameter_tolerance);
  RequireFinite(&v, "initial_trust_region_radius", initial_trust_region_radius);
  return v.status();
}

Status WindowConfig::Validate(const std::string& prefix) const {
  Validator v(prefix);
  v.Ge("size", size, 2);
  v.Le("size", size, 1000);
  v.Ge("keyframe_parallax_px", keyframe_parallax_px, 0.0);
  v.Gt("keyframe_min_interval_s", keyframe_min_interval_s, 0.0);
  v.Require(keyframe_max_interval_s >= keyframe_min_interval_s, "keyframe_max_interval_s", keyframe_max_interval_s,
            "must be >= window.keyframe_min_interval_s (" + std::to_string(keyframe_min_interval_s) + ")");
  v.Ge("keyframe_min_tracked", keyframe_min_tracked, 0);
  v.Ge("max_landmarks", max_landmarks, 0);
  v.Ge("min_observations", min_observations, 2);
  v.Gt("min_landmark_depth_m", min_landmark_depth_m, 0.0);
  v.Require(max_landmark_depth_m > min_landmark_depth_m, "max_landmark_depth_m", max_landmark_depth_m,
            "must be > window.min_landmark_depth_m (" + std::to_string(min_landmark_depth_m) + ")");
  v.Gt("imu_mode_keyframe_interval_s", imu_mode_keyframe_interval_s, 0.0);
  // Infinite values make a factor weightless or the problem meaningless.
  RequireFinite(&v, "keyframe_min_interval_s", keyframe_min_interval_s);
  RequireFinite(&v, "min_landmark_depth_m", min_landmark_depth_m);
  return v.status();
}

Status LossConfig::Validate(const std::string& prefix) const {
  Validator v(prefix);
  v.Require(OneOf(reprojection, {"none", "huber", "cauchy"}), "reprojection", reprojection,
            "must be none, huber or cauchy");
  v.Require(OneOf(depth, {"none", "huber", "cauchy"}), "depth", depth, "must be none, huber or cauchy");
  v.Gt("reprojection_scale", reprojection_scale, 0.0);
  v.Gt("depth_scale", depth_scale, 0.0);
  v.Gt("chi2_gate", chi2_gate, 0.0);
  // Infinite values make a factor weightless or the problem meaningless.
  RequireFinite(&v, "reprojection_scale", reprojection_scale);
  RequireFinite(&v, "depth_scale", depth_scale);
  return v.status();
}

double NoiseConfig::NonholonomicLateralSigma(double omega_z, double speed) const {
  const double a = nonholonomic_lateral_accel_gain * std::abs(omega_z) * speed;
  return std::sqrt(nonholonomic_lateral_sigma * nonholonomic_lateral_sigma + a * a);
}

Status NoiseConfig::Validate(const std::string& prefix) const {
  Validator v(prefix);
  v.Gt("imu.gyro_noise_density", imu.gyro_noise_density, 0.0);
  v.Gt("imu.accel_noise_density", imu.accel_noise_density, 0.0);
  v.Gt("imu.gyro_random_walk", imu.gyro_random_walk, 0.0);
  v.Gt("imu.accel_random_walk", imu.accel_random_walk, 0.0);
  v.Gt("pixel_sigma", pixel_sigma, 0.0);
  v.Gt("depth_sigma_m", depth_sigma_m, 0.0);
  v.Ge("depth_sigma_relative", depth_sigma_relative, 0.0);
  v.Gt("nonholonomic_lateral_sigma", nonholonomic_lateral_sigma, 0.0);
  v.Gt("nonholonomic_vertical_sigma", nonholonomic_vertical_sigma, 0.0);
  v.Ge("nonholonomic_vertical_gate", nonholonomic_vertical_gate, 0.0);
  v.Ge("nonholonomic_lateral_accel_gain", nonholonomic_lateral_accel_gain, 0.0);
  v.Ge("nonholonomic_mount_angle_sigma_rad", nonholonomic_mount_angle_sigma_rad, 0.0);
  v.Ge("nonholonomic_mount_lever_sigma_m", nonholonomic_mount_lever_sigma_m, 0.0);
  v.Require(OneOf(imu_sample_model, {"held", "instant"}), "imu_sample_model", imu_sample_model,
            "must be held or instant");
  v.Gt("zero_velocity_sigma", zero_velocity_sigma, 0.0);
  v.Gt("imu_gap_gyro_density", imu_gap_gyro_density, 0.0);
  v.Gt("imu_gap_accel_density", imu_gap_accel_density, 0.0);
  v.Gt("stationary_gyro_threshold", stationary_gyro_threshold, 0.0);
  v.Gt("stationary_accel_threshold", stationary_accel_threshold, 0.0);
  v.Gt("stationary_window_s", stationary_window_s, 0.0);
  v.Gt("zero_velocity_max_speed", zero_velocity_max_speed, 0.0);
  v.Gt("gravity", gravity, 0.0);
  v.Gt("initial_position_sigma_m", initial_position_sigma_m, 0.0);
  v.Gt("initial_rotation_sigma_rad", initial_rotation_sigma_rad, 0.0);
  v.Gt("initial_velocity_sigma", initial_velocity_sigma, 0.0);
  v.Gt("initial_gyro_bias_sigma", initial_gyro_bias_sigma, 0.0);
  v.Gt("initial_accel_bias_sigma", initial_accel_bias_sigma, 0.0);
  v.Gt("rgbd_velocity_sigma", rgbd_velocity_sigma, 0.0);
  // Infinite values make a factor weightless or the problem meaningless.
  RequireFinite(&v, "imu.gyro_noise_density", imu.gyro_noise_density);
  RequireFinite(&v, "imu.accel_noise_density", imu.accel_noise_density);
  RequireFinite(&v, "imu.gyro_random_walk", imu.gyro_random_walk);
  RequireFinite(&v, "imu.accel_random_walk", imu.accel_random_walk);
  RequireFinite(&v, "pixel_sigma", pixel_sigma);
  RequireFinite(&v, "depth_sigma_m", depth_sigma_m);
  RequireFinite(&v, "depth_sigma_relative", depth_sigma_relative);
  RequireFinite(&v, "nonholonomic_lateral_sigma", nonholonomic_lateral_sigma);
  RequireFinite(&v, "nonholonomic_vertical_sigma", nonholonomic_vertical_sigma);
  RequireFinite(&v, "nonholonomic_vertical_gate", nonholonomic_vertical_gate);
  RequireFinite(&v, "nonholonomic_lateral_accel_gain", nonholonomic_lateral_accel_gain);
  RequireFinite(&v, "nonholonomic_mount_angle_sigma_rad", nonholonomic_mount_angle_sigma_rad);
  RequireFinite(&v, "nonholonomic_mount_lever_sigma_m", nonholonomic_mount_lever_sigma_m);
  RequireFinite(&v, "zero_velocity_sigma", zero_velocity_sigma);
  RequireFinite(&v, "imu_gap_gyro_density", imu_gap_gyro_density);
  RequireFinite(&v, "imu_gap_accel_density", imu_gap_accel_density);
  RequireFinite(&v, "gravity", gravity);
  RequireFinite(&v, "initial_position_sigma_m", initial_position_sigma_m);
  RequireFinite(&v, "initial_rotation_sigma_rad", initial_rotation_sigma_rad);
  RequireFinite(&v, "initial_velocity_sigma", initial_velocity_sigma);
  RequireFinite(&v, "initial_gyro_bias_sigma", initial_gyro_bias_sigma);
  RequireFinite(&v, "initial_accel_bias_sigma", initial_accel_bias_sigma);
  RequireFinite(&v, "rgbd_velocity_sigma", rgbd_velocity_sigma);
  return v.status();
}

Status HealthConfig::Validate(const std::string& prefix) const {
  Validator v(prefix);
  v.Gt("camera_timeout_s", camera_timeout_s, 0.0);
  v.Gt("imu_timeout_s", imu_timeout_s, 0.0);
  v.Gt("lidar_timeout_s", lidar_timeout_s, 0.0);
  v.Ge("min_tracked_features", min_tracked_features, 0);
  v.Ge("min_features_alone", min_features_alone, 0);
  v.Gt("imu_max_gap_s", imu_max_gap_s, 0.0);
  v.Ge("imu_bridge_max_gap_s", imu_bridge_max_gap_s, 0.0);
  v.Gt("gyro_saturation", gyro_saturation, 0.0);
  v.Gt("accel_saturation", accel_saturation, 0.0);
  v.Ge("min_lidar_points", min_lidar_points, 0);
  v.Ge("recovery_hold_s", recovery_hold_s, 0.0);
  v.Gt("max_speed", max_speed, 0.0);
  v.Gt("max_velocity_jump", max_velocity_jump, 0.0);
  v.Gt("max_gyro_bias", max_gyro_bias, 0.0);
  v.Gt("max_accel_bias", max_accel_bias, 0.0);
  v.Ge("frozen_camera_frames", frozen_camera_frames, 1);
  v.Gt("max_imu_visual_gap_m", max_imu_visual_gap_m, 0.0);
  v.Gt("max_acceleration", max_acceleration, 0.0);
  return v.status();
}

Status Config::Validate() const {
  Validator v("");
  v.Require(IsValidModeName(mode), "mode", mode, "must be imu, rgbd, vi or auto");
  v.Require(OneOf(initializer, {"agi", "vins", "zero", "static"}), "initializer", initializer,
            "must be agi, vins, zero or static");
  v.Gt("initializer_window_s", initializer_window_s, 0.0);
  RequireFinite(&v, "initializer_window_s", initializer_window_s);
  v.Merge(solver.Validate());
  v.Merge(window.Validate());
  v.Merge(loss.Validate());
  v.Merge(noise.Validate());
  v.Merge(health.Validate());
  return v.status();
}

Config ConfigFromJsonString(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error; out_of_range for a number overflow (1e999)
    throw InputError(source, 0, "", std::string("not valid JSON: ") + e.what());
  }
  Config c;
  from_json(j, c);
  c.Validate().ThrowIfError();
  return c;
}

Config LoadConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ConfigFromJsonString(ss.str(), path);
}

std::string ConfigToJsonString(const Config& config) {
  nlohmann::json j = config;
  return j.dump(2);
}

}  // namespace avslam
