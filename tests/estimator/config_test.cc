// The aggregate Config: defaults, JSON round trip, unknown keys, validation.
#include "avslam/estimator/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "avslam/core/error.h"
#include "support/data.h"
#include "avslam_build_paths.h"

namespace avslam {
namespace {

TEST(Config, DefaultsAreValidAndDocumented) {
  Config c;
  EXPECT_TRUE(c.Validate().ok()) << c.Validate().message();
  EXPECT_EQ(c.window.size, 10);
  EXPECT_EQ(c.solver.linear_solver, "DENSE_SCHUR");
  EXPECT_EQ(c.solver.batch_linear_solver, "SPARSE_SCHUR");
  EXPECT_EQ(c.mode, "auto");
  EXPECT_DOUBLE_EQ(c.noise.gravity, kDefaultGravity);
  // docs/avslam.json holds every option at its default.
  const Config from_doc = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/avslam.json");
  EXPECT_EQ(nlohmann::json(from_doc), nlohmann::json(c));
  std::ifstream in(std::string(AVSLAM_SOURCE_DIR) + "/docs/avslam.json");
  nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc, nlohmann::json(c)) << "docs/avslam.json must list every option with its default";
}

TEST(Config, JsonRoundTrip) {
  Config c;
  c.mode = "vi";
  c.initializer = "vins";
  c.window.size = 7;
  c.window.keyframe_parallax_px = 12.5;
  c.solver.linear_solver = "SPARSE_SCHUR";
  c.solver.max_iterations = 3;
  c.loss.reprojection = "huber";
  c.noise.imu.gyro_noise_density = 3e-3;
  c.noise.pixel_sigma = 0.7;
  c.health.camera_timeout_s = 0.25;
  const std::string text = ConfigToJsonString(c);
  const Config back = ConfigFromJsonString(text);
  EXPECT_EQ(nlohmann::json(back), nlohmann::json(c));
  EXPECT_EQ(back.window.size, 7);
  EXPECT_DOUBLE_EQ(back.noise.imu.gyro_noise_density, 3e-3);
  EXPECT_EQ(back.solver.linear_solver, "SPARSE_SCHUR");
}

TEST(Config, PartialJsonKeepsDefaults) {
  const Config c = ConfigFromJsonString(R"({"window": {"size": 5}})");
  EXPECT_EQ(c.window.size, 5);
  EXPECT_DOUBLE_EQ(c.window.keyframe_parallax_px, Config().window.keyframe_parallax_px);
  EXPECT_EQ(c.mode, "auto");
}

TEST(Config, UnknownKeysAreRejectedWithTheirSection) {
  try {
    ConfigFromJsonString(R"({"window": {"sise": 5}})");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'sise'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'window'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ConfigFromJsonString(R"({"modes": "vi"})"), ConfigError);
  EXPECT_THROW(ConfigFromJsonString(R"({"noise": {"imu": {"gyro": 1}}})"), ConfigError);
  EXPECT_THROW(ConfigFromJsonString(R"({"window": {"size": "ten"}})"), ConfigError);
  // nlohmann would read true as 1: a boolean for a number is refused, naming the field.
  try {
    ConfigFromJsonString(R"({"window": {"size": true}})");
    FAIL() << "a boolean was accepted for an integer field";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("window.size"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ConfigFromJsonString(R"({"window": )"), InputError);
}

// Each validation error names the field, the value and the constraint.
struct BadCase {
  const char* json;
  const char* expected;
};

TEST(Config, EachValidationErrorNamesFieldValueAndConstraint) {
  const BadCase cases[] = {
      {R"({"mode": "lidar"})", "mode = lidar; must be imu, rgbd, vi or auto"},
      {R"({"initializer": "magic"})", "initializer = magic; must be agi, vins, zero or static"},
      {R"({"initializer_window_s": 0})", "initializer_window_s = 0; must be > 0"},
      {R"({"window": {"size": 1}})", "window.size = 1; must be >= 2"},
      {R"({"window": {"size": 5000}})", "window.size = 5000; must be <= 1000"},
      {R"({"window": {"keyframe_parallax_px": -1}})", "window.keyframe_parallax_px = -1; must be >= 0"},
      {R"({"window": {"keyframe_min_interval_s": 0}})", "window.keyframe_min_interval_s = 0; must be > 0"},
      {R"({"window": {"keyframe_max_interval_s": 0.01}})", "window.keyframe_max_interval_s = 0.01; must be >= window.keyframe_min_interval_s"},
      {R"({"window": {"keyframe_min_tracked": -1}})", "window.keyframe_min_tracked = -1; must be >= 0"},
      {R"({"window": {"max_landmarks": -1}})", "window.max_landmarks = -1; must be >= 0"},
      {R"({"window": {"min_observations": 1}})", "window.min_observations = 1; must be >= 2"},
      {R"({"window": {"min_landmark_depth_m": 0}})", "window.min_landmark_depth_m = 0; must be > 0"},
      {R"({"window": {"max_landmark_depth_m": 0.1}})", "window.max_landmark_depth_m = 0.1; must be > window.min_landmark_depth_m"},
      {R"({"window": {"imu_mode_keyframe_interval_s": 0}})", "window.imu_mode_keyframe_interval_s = 0; must be > 0"},
      {R"({"solver": {"linear_solver": "CHOLMOD"}})", "solver.linear_solver = CHOLMOD; must be one of"},
      {R"({"solver": {"batch_linear_solver": "X"}})", "solver.batch_linear_solver = X; must be one of"},
      {R"({"solver": {"trust_region": "LBFGS"}})", "solver.trust_region = LBFGS; must be LEVENBERG_MARQUARDT or DOGLEG"},
      {R"({"solver": {"window_solver": "gtsam"}})", "solver.window_solver = gtsam; must be schur or ceres"},
      {R"({"solver": {"max_iterations": 0}})", "solver.max_iterations = 0; must be >= 1"},
      {R"({"solver": {"max_time_s": 0}})", "solver.max_time_s = 0; must be > 0"},
      {R"({"solver": {"num_threads": 0}})", "solver.num_threads = 0; must be >= 1"},
      {R"({"solver": {"function_tolerance": 0}})", "solver.function_tolerance = 0; must be > 0"},
      {R"({"solver": {"gradient_tolerance": 0}})", "solver.gradient_tolerance = 0; must be > 0"},
      {R"({"solver": {"parameter_tolerance": 0}})", "solver.parameter_tolerance = 0; must be > 0"},
      {R"({"solver": {"initial_trust_region_radius": 0}})", "solver.initial_trust_region_radius = 0; must be > 0"},
      {R"({"solver": {"batch_max_iterations": 0}})", "solver.batch_max_iterations = 0; must be >= 1"},
      {R"({"loss": {"reprojection": "tukey"}})", "loss.reprojection = tukey; must be none, huber or cauchy"},
      {R"({"noise": {"imu_sample_model": "midpoint"}})", "noise.imu_sample_model = midpoint; must be held or instant"},
      {R"({"noise": {"stationary_window_s": 0}})", "noise.stationary_window_s = 0; must be > 0"},
      {R"({"noise": {"nonholonomic_lateral_accel_gain": -0.1}})", "noise.nonholonomic_lateral_accel_gain = -0.1; must be >= 0"},
      {R"({"loss": {"depth": "tukey"}})", "loss.depth = tukey; must be none, huber or cauchy"},
      {R"({"loss": {"reprojection_scale": 0}})", "loss.reprojection_scale = 0; must be > 0"},
      {R"({"loss": {"depth_scale": 0}})", "loss.depth_scale = 0; must be > 0"},
      {R"({"loss": {"chi2_gate": 0}})", "loss.chi2_gate = 0; must be > 0"},
      {R"({"noise": {"imu": {"gyro_noise_density": 0}}})", "noise.imu.gyro_noise_density = 0; must be > 0"},
      {R"({"noise": {"imu": {"accel_noise_density": 0}}})", "noise.imu.accel_noise_density = 0; must be > 0"},
      {R"({"noise": {"imu": {"gyro_random_walk": 0}}})", "noise.imu.gyro_random_walk = 0; must be > 0"},
      {R"({"noise": {"imu": {"accel_random_walk": 0}}})", "noise.imu.accel_random_walk = 0; must be > 0"},
      {R"({"noise": {"pixel_sigma": 0}})", "noise.pixel_sigma = 0; must be > 0"},
      {R"({"noise": {"depth_sigma_m": 0}})", "noise.depth_sigma_m = 0; must be > 0"},
      {R"({"noise": {"depth_sigma_relative": -1}})", "noise.depth_sigma_relative = -1; must be >= 0"},
      {R"({"noise": {"nonholonomic_lateral_sigma": 0}})", "noise.nonholonomic_lateral_sigma = 0; must be > 0"},
      {R"({"noise": {"nonholonomic_vertical_sigma": 0}})", "noise.nonholonomic_vertical_sigma = 0; must be > 0"},
      {R"({"noise": {"nonholonomic_vertical_gate": -1}})", "noise.nonholonomic_vertical_gate = -1; must be >= 0"},
      {R"({"noise": {"zero_velocity_sigma": 0}})", "noise.zero_velocity_sigma = 0; must be > 0"},
      {R"({"noise": {"stationary_gyro_threshold": 0}})", "noise.stationary_gyro_threshold = 0; must be > 0"},
      {R"({"noise": {"stationary_accel_threshold": 0}})", "noise.stationary_accel_threshold = 0; must be > 0"},
      {R"({"noise": {"zero_velocity_max_speed": 0}})", "noise.zero_velocity_max_speed = 0; must be > 0"},
      {R"({"noise": {"gravity": 0}})", "noise.gravity = 0; must be > 0"},
      {R"({"noise": {"initial_position_sigma_m": 0}})", "noise.initial_position_sigma_m = 0; must be > 0"},
      {R"({"noise": {"initial_rotation_sigma_rad": 0}})", "noise.initial_rotation_sigma_rad = 0; must be > 0"},
      {R"({"noise": {"initial_velocity_sigma": 0}})", "noise.initial_velocity_sigma = 0; must be > 0"},
      {R"({"noise": {"initial_gyro_bias_sigma": 0}})", "noise.initial_gyro_bias_sigma = 0; must be > 0"},
      {R"({"noise": {"initial_accel_bias_sigma": 0}})", "noise.initial_accel_bias_sigma = 0; must be > 0"},
      {R"({"noise": {"rgbd_velocity_sigma": 0}})", "noise.rgbd_velocity_sigma = 0; must be > 0"},
      {R"({"health": {"camera_timeout_s": 0}})", "health.camera_timeout_s = 0; must be > 0"},
      {R"({"health": {"imu_timeout_s": 0}})", "health.imu_timeout_s = 0; must be > 0"},
      {R"({"health": {"lidar_timeout_s": 0}})", "health.lidar_timeout_s = 0; must be > 0"},
      {R"({"health": {"min_tracked_features": -1}})", "health.min_tracked_features = -1; must be >= 0"},
      {R"({"health": {"min_features_alone": -1}})", "health.min_features_alone = -1; must be >= 0"},
      {R"({"health": {"imu_max_gap_s": 0}})", "health.imu_max_gap_s = 0; must be > 0"},
      {R"({"health": {"gyro_saturation": 0}})", "health.gyro_saturation = 0; must be > 0"},
      {R"({"health": {"accel_saturation": 0}})", "health.accel_saturation = 0; must be > 0"},
      {R"({"health": {"min_lidar_points": -1}})", "health.min_lidar_points = -1; must be >= 0"},
      {R"({"health": {"recovery_hold_s": -1}})", "health.recovery_hold_s = -1; must be >= 0"},
      {R"({"health": {"max_speed": 0}})", "health.max_speed = 0; must be > 0"},
      {R"({"health": {"max_velocity_jump": 0}})", "health.max_velocity_jump = 0; must be > 0"},
      {R"({"health": {"max_gyro_bias": 0}})", "health.max_gyro_bias = 0; must be > 0"},
      {R"({"health": {"max_accel_bias": 0}})", "health.max_accel_bias = 0; must be > 0"},
  };
  for (const BadCase& bc : cases) {
    try {
      ConfigFromJsonString(bc.json);
      ADD_FAILURE() << "accepted: " << bc.json;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(bc.expected), std::string::npos)
          << "json: " << bc.json << "\nmessage: " << e.what() << "\nexpected: " << bc.expected;
    }
  }
}

// The lateral non-holonomic sigma: constant without the gain; with it, the
// root sum of squares with gain * lateral acceleration (|omega_z| speed).
TEST(Config, NonholonomicLateralSigmaGrowsWithLateralAcceleration) {
  NoiseConfig n;
  n.nonholonomic_lateral_sigma = 0.1;
  EXPECT_DOUBLE_EQ(n.NonholonomicLateralSigma(0.5, 20.0), 0.1);
  n.nonholonomic_lateral_accel_gain = 0.2;
  EXPECT_DOUBLE_EQ(n.NonholonomicLateralSigma(0.0, 20.0), 0.1);
  EXPECT_DOUBLE_EQ(n.NonholonomicLateralSigma(-0.1, 0.0), 0.1);
  // 0.2 s * 0.1 rad/s * 15 m/s = 0.3 m/s, with 0.1 m/s: sqrt(0.1).
  EXPECT_NEAR(n.NonholonomicLateralSigma(-0.1, 15.0), std::sqrt(0.1), 1e-15);
}

// docs/imu_mode_true_noise.json (docs/estimator.md, "IMU noise from the
// recording") loads, validates and sets what the table was measured with.
TEST(Config, ImuModeTrueNoiseFileLoads) {
  const Config c = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/imu_mode_true_noise.json");
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.mode, "imu");
  EXPECT_EQ(c.noise.nonholonomic_lateral_sigma, 0.1);
  EXPECT_EQ(c.noise.nonholonomic_lateral_accel_gain, 0.3);
  EXPECT_EQ(c.noise.nonholonomic_vertical_sigma, Config().noise.nonholonomic_vertical_sigma);
}

// The configuration of docs/estimator.md's bench "B" (docs/vi_true_noise.json).
TEST(Config, ViTrueNoiseFileLoads) {
  const Config c = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/vi_true_noise.json");
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.mode, Config().mode);  // the bench sets each run's mode
  EXPECT_EQ(c.solver.max_iterations, 30);
  EXPECT_EQ(c.noise.nonholonomic_lateral_sigma, 0.1);
  EXPECT_EQ(c.noise.nonholonomic_lateral_accel_gain, 0.3);
}

// docs/kitti_oxts_10hz.json: ten times the config's white-noise densities
// for KITTI's 10 Hz OXTS packets (docs/bench.md, the real-IMU runs); the
// random walks stay the config's.
TEST(Config, KittiOxtsTenHertzFileLoads) {
  const Config c = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/kitti_oxts_10hz.json");
  EXPECT_TRUE(c.Validate().ok());
  const Config d;
  EXPECT_NEAR(c.noise.imu.gyro_noise_density, 10.0 * d.noise.imu.gyro_noise_density, 1e-12);
  EXPECT_NEAR(c.noise.imu.accel_noise_density, 10.0 * d.noise.imu.accel_noise_density, 1e-12);
  EXPECT_EQ(c.noise.imu.gyro_random_walk, d.noise.imu.gyro_random_walk);
  EXPECT_EQ(c.noise.imu.accel_random_walk, d.noise.imu.accel_random_walk);
}

// docs/kitti_oxts_gyro.json: the gyro bias of KITTI's OXTS held to 1e-4
// rad/s at the start and a hundredth of the config's random walk (its rates
// integrate to the unit's own heading within 1e-4 rad/s per second of drive,
// docs/bench.md); the rest stays the config's.
TEST(Config, KittiOxtsGyroFileLoads) {
  const Config c = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/kitti_oxts_gyro.json");
  EXPECT_TRUE(c.Validate().ok());
  const Config d;
  EXPECT_EQ(c.noise.initial_gyro_bias_sigma, 1e-4);
  EXPECT_NEAR(c.noise.imu.gyro_random_walk, 0.01 * d.noise.imu.gyro_random_walk, 1e-15);
  EXPECT_EQ(c.noise.imu.gyro_noise_density, d.noise.imu.gyro_noise_density);
  EXPECT_EQ(c.noise.imu.accel_random_walk, d.noise.imu.accel_random_walk);
  EXPECT_EQ(c.noise.initial_accel_bias_sigma, d.noise.initial_accel_bias_sigma);
}

// docs/kitti_oxts_batch.json: kitti_oxts_gyro.json's gyro bias plus
// non-holonomic sigmas 0.3 of the config's (lateral and vertical), for
// batch smoothing of the real OXTS in imu mode (docs/bench.md).
TEST(Config, KittiOxtsBatchFileLoads) {
  const Config c = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/kitti_oxts_batch.json");
  EXPECT_TRUE(c.Validate().ok());
  const Config g = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/kitti_oxts_gyro.json");
  const Config d;
  EXPECT_EQ(c.noise.initial_gyro_bias_sigma, g.noise.initial_gyro_bias_sigma);
  EXPECT_EQ(c.noise.imu.gyro_random_walk, g.noise.imu.gyro_random_walk);
  EXPECT_NEAR(c.noise.nonholonomic_lateral_sigma, 0.3 * d.noise.nonholonomic_lateral_sigma, 1e-12);
  EXPECT_NEAR(c.noise.nonholonomic_vertical_sigma, 0.3 * d.noise.nonholonomic_vertical_sigma, 1e-12);
  EXPECT_EQ(c.noise.imu.accel_random_walk, d.noise.imu.accel_random_walk);
}

TEST(Config, LoadConfigReportsMissingFile) {
  EXPECT_THROW(LoadConfig("/nonexistent/avslam.json"), InputError);
}

}  // namespace
}  // namespace avslam
