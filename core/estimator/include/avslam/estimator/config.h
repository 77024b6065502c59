#pragma once
/// \file
/// The whole configuration of the Estimator, as plain structs with defaults.
///
/// JSON (docs/config.md, docs/avslam.json) maps onto these structs with
/// hand-written from_json functions that reject unknown keys; Validate()
/// names the field, its value and the violated constraint, Ceres-style:
/// `window.size = 1; must be >= 2`. The library only takes validated configs;
/// `LoadConfig(path)` parses and validates a file.

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "avslam/core/conventions.h"
#include "avslam/core/status.h"
#include "avslam/core/types.h"

namespace avslam {

/// Ceres solver options used by the sliding window (and, with its own
/// overrides, by the batch smoother).
struct SolverConfig {
  /// "DENSE_SCHUR", "SPARSE_SCHUR" (SuiteSparse), "DENSE_QR",
  /// "SPARSE_NORMAL_CHOLESKY", "ITERATIVE_SCHUR".
  std::string linear_solver = "DENSE_SCHUR";
  /// "LEVENBERG_MARQUARDT" or "DOGLEG".
  std::string trust_region = "LEVENBERG_MARQUARDT";
  int max_iterations = 8;        ///< per window solve (docs/estimator.md: 6 vs 8)
  double max_time_s = 0.05;      ///< per window solve (wall clock)
  int num_threads = 1;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  double initial_trust_region_radius = 1e8;
  /// Batch smoother: linear solver and iteration limit.
  std::string batch_linear_solver = "SPARSE_SCHUR";
  int batch_max_iterations = 50;
  /// Window solves with DENSE_SCHUR and LEVENBERG_MARQUARDT: "schur" runs
  /// SchurSolver (Ceres' LM steps and DENSE_SCHUR algebra with kernels for
  /// the window's shapes; docs/estimator.md), "ceres" runs ceres::Solve.
  std::string window_solver = "schur";

  Status Validate(const std::string& prefix = "solver") const;
};

/// Sliding window and keyframe selection.
struct WindowConfig {
  int size = 10;                       ///< keyframes in the window (>= 2)
  double keyframe_parallax_px = 10.0;  ///< new keyframe when the mean parallax to the last keyframe exceeds this
  double keyframe_min_interval_s = 0.05;  ///< never closer than this
  double keyframe_max_interval_s = 0.5;   ///< always one after this long
  int keyframe_min_tracked = 30;          ///< new keyframe when fewer tracks survive from the last keyframe
  int max_landmarks = 150;                ///< landmarks kept in the window
  int min_observations = 2;               ///< observations before a landmark enters the solve
  double min_landmark_depth_m = 0.5;
  double max_landmark_depth_m = 200.0;
  double imu_mode_keyframe_interval_s = 0.1;  ///< keyframe period in `imu` mode
  /// A landmark's Lidar depth in every keyframe that sees it
  /// (LidarTargetDepthFactor), not only in its host (LidarDepthPriorFactor).
  bool lidar_depth_every_keyframe = true;
  /// Keep every marginalised keyframe and landmark for Estimator::SmoothBatch().
  /// Off: they are dropped once they leave the window, so memory does not grow
  /// with the length of the run (docs/reliability.md).
  bool keep_history = false;

  Status Validate(const std::string& prefix = "window") const;
};

/// Robust losses and the outlier gate.
struct LossConfig {
  std::string reprojection = "cauchy";  ///< "none", "huber", "cauchy"
  double reprojection_scale = 1.0;      ///< in whitened units (sigmas)
  std::string depth = "huber";
  double depth_scale = 1.0;
  /// Chi-square gate on the whitened 2-D reprojection error: observations
  /// above it after a solve are removed (13.82 = 99.9 % for 2 dof: a 95 %
  /// gate, applied after every solve of the window, removed 5 % of the good
  /// observations each time).
  double chi2_gate = 13.82;

  Status Validate(const std::string& prefix = "loss") const;
};

/// Measurement noise.
struct NoiseConfig {
  ImuNoise imu;                          ///< continuous-time densities
  double pixel_sigma = 1.0;              ///< px
  double depth_sigma_m = 0.1;            ///< Lidar depth prior at 10 m ...
  double depth_sigma_relative = 0.01;    ///< ... plus this fraction of the depth
  /// m/s, vehicle-frame y velocity. 1.0 = 0.3 m/s of unmodelled sideslip per
  /// factor, inflated by sqrt(1 s / 0.1 s): the error is correlated over ~1 s
  /// (a turn) while a factor is applied at every 0.1 s keyframe.
  double nonholonomic_lateral_sigma = 1.0;
  double nonholonomic_vertical_sigma = 1.0;   ///< m/s, vehicle-frame z velocity (as the lateral)
  /// m/s; > 0: a keyframe whose predicted vehicle-frame vertical speed
  /// exceeds this gets no vertical row (the factor's assumption plainly
  /// fails there: a ramp, or a reference trajectory whose attitude and
  /// velocity disagree). 0: never gated.
  double nonholonomic_vertical_gate = 0.0;
  /// s: the lateral sigma grows with the lateral acceleration |omega_z| |v|
  /// (tyre slip in turns): sigma^2 = nonholonomic_lateral_sigma^2 +
  /// (gain |omega_z| |v|)^2, omega_z the keyframe's mean yaw rate and |v| its
  /// current speed estimate. 0 = a constant sigma.
  double nonholonomic_lateral_accel_gain = 0.0;
  /// Prior sigmas of the vehicle-frame mounting estimated with the
  /// non-holonomic factors (NonHolonomicMountFactor: pitch and yaw of R_B_V,
  /// rad, and the x offset of the non-sliding point, m, about
  /// Calibration::T_B_V). Both 0: T_B_V taken as exact (no lever arm).
  double nonholonomic_mount_angle_sigma_rad = 0.035;
  double nonholonomic_mount_lever_sigma_m = 1.0;
  /// What an IMU sample's value stands for: "held" (it holds until the next
  /// sample: averaging IMUs; docs/conventions.md) or "instant" (the
  /// instantaneous value at its time stamp: KITTI's OXTS, avslam's
  /// simulator), integrated as the linear interpolation between samples.
  std::string imu_sample_model = "held";
  /// White-noise densities (rad/s/sqrt(Hz), m/s^2/sqrt(Hz)) of an IMU gap
  /// bridged in `imu` mode (health.imu_bridge_max_gap_s): the motion there is
  /// the line between the samples around the gap (the yaw rate: the cubic
  /// through them, Estimator BridgeGap), and these cover its error.
  /// Over KITTI's 1.6 s gaps: 0.013 rad and 0.38 m/s.
  double imu_gap_gyro_density = 0.01;
  double imu_gap_accel_density = 0.3;
  double zero_velocity_sigma = 0.01;     ///< m/s when stationary
  double stationary_gyro_threshold = 0.01;   ///< rad/s (std over stationary_window_s)
  double stationary_accel_threshold = 0.05;  ///< m/s^2 (std over stationary_window_s)
  /// The stationarity test looks at the IMU samples of the last this many
  /// seconds (five samples at least), not only the keyframe interval.
  double stationary_window_s = 1.0;
  /// Zero velocity is applied only when the estimated speed is also below
  /// this (m/s): the guard against smooth constant-velocity motion, which an
  /// IMU cannot tell from rest. An IMU-only window builds up speed errors
  /// (1.3 m/s before KITTI 07's stop on its real 10 Hz IMU): with a vibrating
  /// vehicle's IMU, 2.0 lets the stop correct it (07: t_err 13.5 % -> 9.6 %).
  double zero_velocity_max_speed = 0.2;
  double gravity = kDefaultGravity;      ///< m/s^2
  double initial_position_sigma_m = 0.01;
  double initial_rotation_sigma_rad = 0.001;
  double initial_velocity_sigma = 0.1;
  double initial_gyro_bias_sigma = 0.01;
  double initial_accel_bias_sigma = 0.1;
  double rgbd_velocity_sigma = 1.0;  ///< m/s: constant-velocity smoothness in `rgbd` mode

  /// The non-holonomic lateral sigma at yaw rate `omega_z` (rad/s) and speed
  /// `speed` (m/s): sqrt(lateral_sigma^2 + (lateral_accel_gain |omega_z| speed)^2).
  double NonholonomicLateralSigma(double omega_z, double speed) const;

  Status Validate(const std::string& prefix = "noise") const;
};

/// Health monitor thresholds (which sensors are usable) and the divergence
/// monitor.
struct HealthConfig {
  double camera_timeout_s = 0.5;   ///< no frame for this long = camera dead
  double imu_timeout_s = 0.1;      ///< no sample for this long = IMU dead
  double lidar_timeout_s = 1.0;
  int min_tracked_features = 15;   ///< fewer = camera unusable
  /// When the camera is the only sensor left (`rgbd` mode, no usable IMU), a
  /// frame with at least this many features keeps it in use: giving up the
  /// only sensor over a short dip below min_tracked_features (a sharp turn)
  /// loses the motion of the whole recovery hold.
  int min_features_alone = 8;
  double imu_max_gap_s = 0.05;     ///< a gap longer than this is reported
  /// In `imu` mode (the IMU the only sensor in use) an IMU gap up to this
  /// long (s) is bridged (noise.imu_gap_*_density) instead of ending the
  /// IMU's use: nothing else could carry the state over it, and a restart
  /// from the last state loses the attitude (KITTI 00's OXTS stream has eight
  /// 1.6 s gaps; docs/estimator.md). 0 = never bridged.
  double imu_bridge_max_gap_s = 2.0;
  double gyro_saturation = 20.0;   ///< rad/s
  double accel_saturation = 150.0;  ///< m/s^2
  int min_lidar_points = 100;      ///< fewer = scan implausible
  double recovery_hold_s = 1.0;    ///< a sensor must be healthy this long before it is used again
  double max_speed = 70.0;         ///< m/s: above = divergence
  double max_velocity_jump = 10.0;  ///< m/s between keyframes: above = divergence
  double max_gyro_bias = 0.1;      ///< rad/s
  double max_accel_bias = 2.0;     ///< m/s^2
  /// The same image (or exactly the same feature pixels) this many frames in a
  /// row = camera frozen; repeated frames are never used as measurements.
  int frozen_camera_frames = 3;
  /// IMU plausibility in `vi`: a keyframe's IMU-predicted position more than
  /// this (m) + 10 % of the keyframe's motion from the camera-only pose = IMU
  /// implausible (a coarse gate: clean runs stay below ~0.2 m).
  double max_imu_visual_gap_m = 0.5;
  /// m/s^2: a mean acceleration between IMU-linked keyframes above this = divergence.
  double max_acceleration = 25.0;

  Status Validate(const std::string& prefix = "health") const;
};

/// The aggregate configuration.
struct Config {
  /// "imu", "rgbd", "vi" or "auto".
  std::string mode = "auto";
  /// Gravity initialiser for `vi`: "agi", "vins", "zero", "static".
  std::string initializer = "agi";
  double initializer_window_s = 2.0;  ///< data gathered before the initialiser runs
  SolverConfig solver;
  WindowConfig window;
  LossConfig loss;
  NoiseConfig noise;
  HealthConfig health;

  Status Validate() const;
};

/// Mode names accepted by Config::mode.
bool IsValidModeName(const std::string& mode);

void to_json(nlohmann::json& j, const SolverConfig& c);
void from_json(const nlohmann::json& j, SolverConfig& c);
void to_json(nlohmann::json& j, const WindowConfig& c);
void from_json(const nlohmann::json& j, WindowConfig& c);
void to_json(nlohmann::json& j, const LossConfig& c);
void from_json(const nlohmann::json& j, LossConfig& c);
void to_json(nlohmann::json& j, const NoiseConfig& c);
void from_json(const nlohmann::json& j, NoiseConfig& c);
void to_json(nlohmann::json& j, const HealthConfig& c);
void from_json(const nlohmann::json& j, HealthConfig& c);
void to_json(nlohmann::json& j, const Config& c);
/// Missing keys keep their defaults; unknown keys throw ConfigError.
void from_json(const nlohmann::json& j, Config& c);

/// Parses a JSON string into a validated Config (ConfigError on any problem).
Config ConfigFromJsonString(const std::string& text, const std::string& source = "<string>");
/// Reads and validates a JSON config file; throws InputError if it cannot be
/// read or parsed, ConfigError for unknown keys or invalid values.
Config LoadConfig(const std::string& path);
/// The config as pretty-printed JSON (every option, defaults included).
std::string ConfigToJsonString(const Config& config);

}  // namespace avslam
