// The Estimator's input and plausibility checks that need no data: the
// divergence monitor's matrix checks (positive (semi-)definiteness, finite
// values, symmetry) and Config values that JSON cannot express or that
// tests/estimator/config_test.cc does not try (NaN and infinity through the
// C++ API, wrong JSON types, out-of-range and fractional integers).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "avslam/core/error.h"
#include "avslam/estimator/config.h"
#include "avslam/estimator/divergence_monitor.h"

namespace avslam {
namespace {

Eigen::MatrixXd RandomJtJ(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd J(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) J(r, c) = n(rng);
  return J.transpose() * J;
}

TEST(DivergenceMonitor, InformationMatrixChecks) {
  // Full rank and rank-deficient J^T J (a gauge direction) are both fine.
  EXPECT_EQ(CheckInformationMatrix(RandomJtJ(40, 15, 1)), "");
  EXPECT_EQ(CheckInformationMatrix(RandomJtJ(10, 15, 2)), "");
  EXPECT_EQ(CheckInformationMatrix(Eigen::MatrixXd()), "");
  // Mixed scales: 1e8 on positions, 1e-4 on a bias: still fine.
  Eigen::MatrixXd H = RandomJtJ(40, 15, 3);
  H.topLeftCorner(3, 3) *= 1e8;
  EXPECT_EQ(CheckInformationMatrix(H), "");

  // A clearly negative eigenvalue.
  Eigen::MatrixXd bad = RandomJtJ(40, 15, 4);
  const Eigen::VectorXd u = Eigen::VectorXd::Unit(15, 7);
  bad -= 1e3 * u * u.transpose();
  EXPECT_NE(CheckInformationMatrix(bad).find("not positive semi-definite"), std::string::npos)
      << CheckInformationMatrix(bad);
  // Round-off negativity (-1e-12 relative) is tolerated.
  Eigen::MatrixXd tiny = RandomJtJ(10, 15, 5);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(tiny);
  const double hi = es.eigenvalues().maxCoeff();
  Eigen::VectorXd ev = es.eigenvalues();
  ev(0) = -1e-12 * hi;
  tiny = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  EXPECT_EQ(CheckInformationMatrix(tiny), "");
  // Just beyond the tolerance (-1e-7 relative, rel_tol 1e-8): reported, so
  // the Cholesky fast path accepts nothing that the eigenvalues reject.
  ev(0) = -1e-7 * hi;
  const Eigen::MatrixXd edge = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  EXPECT_NE(CheckInformationMatrix(edge).find("not positive semi-definite"), std::string::npos)
      << CheckInformationMatrix(edge);

  Eigen::MatrixXd nan = RandomJtJ(40, 15, 6);
  nan(3, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(CheckInformationMatrix(nan).find("non-finite"), std::string::npos);
  Eigen::MatrixXd inf = RandomJtJ(40, 15, 6);
  inf(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_NE(CheckInformationMatrix(inf).find("non-finite"), std::string::npos);
  Eigen::MatrixXd asym = RandomJtJ(40, 15, 7);
  asym(2, 9) += 1.0;
  EXPECT_NE(CheckInformationMatrix(asym).find("not symmetric"), std::string::npos);
  EXPECT_NE(CheckInformationMatrix(Eigen::MatrixXd::Identity(3, 4)).find("not square"), std::string::npos);
}

TEST(DivergenceMonitor, CovarianceChecks) {
  const Eigen::MatrixXd C = RandomJtJ(40, 15, 8).inverse();
  EXPECT_EQ(CheckCovarianceMatrix(C), "");
  // Singular (rank 10 of 15) and indefinite covariances are rejected.
  EXPECT_NE(CheckCovarianceMatrix(RandomJtJ(10, 15, 9)).find("not positive definite"), std::string::npos);
  Eigen::MatrixXd neg = C;
  neg(5, 5) = -neg(5, 5);
  EXPECT_NE(CheckCovarianceMatrix(neg).find("not positive definite"), std::string::npos);
  EXPECT_NE(CheckCovarianceMatrix(-C).find("not positive definite"), std::string::npos);
  Eigen::MatrixXd nan = C;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(CheckCovarianceMatrix(nan).find("non-finite"), std::string::npos);
  EXPECT_NE(CheckCovarianceMatrix(Eigen::MatrixXd()).find("empty"), std::string::npos);
}

// Every floating-point field of the Config, by name, to set it through the
// C++ API (JSON has no NaN or infinity).
struct DoubleField {
  const char* name;
  std::function<double*(Config*)> get;
};

std::vector<DoubleField> DoubleFields() {
  return {
      {"initializer_window_s", [](Config* c) { return &c->initializer_window_s; }},
      {"solver.max_time_s", [](Config* c) { return &c->solver.max_time_s; }},
      {"solver.function_tolerance", [](Config* c) { return &c->solver.function_tolerance; }},
      {"solver.gradient_tolerance", [](Config* c) { return &c->solver.gradient_tolerance; }},
      {"solver.parameter_tolerance", [](Config* c) { return &c->solver.parameter_tolerance; }},
      {"solver.initial_trust_region_radius", [](Config* c) { return &c->solver.initial_trust_region_radius; }},
      {"window.keyframe_parallax_px", [](Config* c) { return &c->window.keyframe_parallax_px; }},
      {"window.keyframe_min_interval_s", [](Config* c) { return &c->window.keyframe_min_interval_s; }},
      {"window.keyframe_max_interval_s", [](Config* c) { return &c->window.keyframe_max_interval_s; }},
      {"window.min_landmark_depth_m", [](Config* c) { return &c->window.min_landmark_depth_m; }},
      {"window.max_landmark_depth_m", [](Config* c) { return &c->window.max_landmark_depth_m; }},
      {"window.imu_mode_keyframe_interval_s", [](Config* c) { return &c->window.imu_mode_keyframe_interval_s; }},
      {"loss.reprojection_scale", [](Config* c) { return &c->loss.reprojection_scale; }},
      {"loss.depth_scale", [](Config* c) { return &c->loss.depth_scale; }},
      {"loss.chi2_gate", [](Config* c) { return &c->loss.chi2_gate; }},
      {"noise.imu.gyro_noise_density", [](Config* c) { return &c->noise.imu.gyro_noise_density; }},
      {"noise.imu.accel_noise_density", [](Config* c) { return &c->noise.imu.accel_noise_density; }},
      {"noise.imu.gyro_random_walk", [](Config* c) { return &c->noise.imu.gyro_random_walk; }},
      {"noise.imu.accel_random_walk", [](Config* c) { return &c->noise.imu.accel_random_walk; }},
      {"noise.pixel_sigma", [](Config* c) { return &c->noise.pixel_sigma; }},
      {"noise.depth_sigma_m", [](Config* c) { return &c->noise.depth_sigma_m; }},
      {"noise.depth_sigma_relative", [](Config* c) { return &c->noise.depth_sigma_relative; }},
      {"noise.nonholonomic_lateral_sigma", [](Config* c) { return &c->noise.nonholonomic_lateral_sigma; }},
      {"noise.nonholonomic_vertical_sigma", [](Config* c) { return &c->noise.nonholonomic_vertical_sigma; }},
      {"noise.zero_velocity_sigma", [](Config* c) { return &c->noise.zero_velocity_sigma; }},
      {"noise.stationary_gyro_threshold", [](Config* c) { return &c->noise.stationary_gyro_threshold; }},
      {"noise.stationary_accel_threshold", [](Config* c) { return &c->noise.stationary_accel_threshold; }},
      {"noise.stationary_window_s", [](Config* c) { return &c->noise.stationary_window_s; }},
      {"noise.zero_velocity_max_speed", [](Config* c) { return &c->noise.zero_velocity_max_speed; }},
      {"noise.gravity", [](Config* c) { return &c->noise.gravity; }},
      {"noise.initial_position_sigma_m", [](Config* c) { return &c->noise.initial_position_sigma_m; }},
      {"noise.initial_rotation_sigma_rad", [](Config* c) { return &c->noise.initial_rotation_sigma_rad; }},
      {"noise.initial_velocity_sigma", [](Config* c) { return &c->noise.initial_velocity_sigma; }},
      {"noise.initial_gyro_bias_sigma", [](Config* c) { return &c->noise.initial_gyro_bias_sigma; }},
      {"noise.initial_accel_bias_sigma", [](Config* c) { return &c->noise.initial_accel_bias_sigma; }},
      {"noise.rgbd_velocity_sigma", [](Config* c) { return &c->noise.rgbd_velocity_sigma; }},
      {"health.camera_timeout_s", [](Config* c) { return &c->health.camera_timeout_s; }},
      {"health.imu_timeout_s", [](Config* c) { return &c->health.imu_timeout_s; }},
      {"health.lidar_timeout_s", [](Config* c) { return &c->health.lidar_timeout_s; }},
      {"health.imu_max_gap_s", [](Config* c) { return &c->health.imu_max_gap_s; }},
      {"health.gyro_saturation", [](Config* c) { return &c->health.gyro_saturation; }},
      {"health.accel_saturation", [](Config* c) { return &c->health.accel_saturation; }},
      {"health.recovery_hold_s", [](Config* c) { return &c->health.recovery_hold_s; }},
      {"health.max_speed", [](Config* c) { return &c->health.max_speed; }},
      {"health.max_velocity_jump", [](Config* c) { return &c->health.max_velocity_jump; }},
      {"health.max_gyro_bias", [](Config* c) { return &c->health.max_gyro_bias; }},
      {"health.max_accel_bias", [](Config* c) { return &c->health.max_accel_bias; }},
      {"health.max_imu_visual_gap_m", [](Config* c) { return &c->health.max_imu_visual_gap_m; }},
      {"health.max_acceleration", [](Config* c) { return &c->health.max_acceleration; }},
  };
}

TEST(ConfigChecks, NanInEveryFloatingPointFieldIsRejectedByName) {
  for (const DoubleField& f : DoubleFields()) {
    Config c;
    *f.get(&c) = std::numeric_limits<double>::quiet_NaN();
    const Status s = c.Validate();
    EXPECT_FALSE(s.ok()) << f.name << " = nan accepted";
    EXPECT_NE(s.message().find(std::string(f.name) + " = nan; must be"), std::string::npos)
        << f.name << ": " << s.message();
  }
}

TEST(ConfigChecks, InfinityIsRejectedWhereItIsNotAMeaningfulLimit) {
  // A noise density, sigma, scale, gravity or tolerance of infinity makes a
  // factor weightless or the problem meaningless; thresholds and limits
  // (timeouts, max_speed, saturation, depths, the gate) may be infinite
  // ("no limit").
  const std::vector<std::string> must_be_finite = {
      "initializer_window_s", "solver.function_tolerance", "solver.gradient_tolerance",
      "solver.parameter_tolerance", "solver.initial_trust_region_radius", "window.keyframe_min_interval_s",
      "window.min_landmark_depth_m",
      "loss.reprojection_scale", "loss.depth_scale", "noise.imu.gyro_noise_density",
      "noise.imu.accel_noise_density", "noise.imu.gyro_random_walk", "noise.imu.accel_random_walk",
      "noise.pixel_sigma", "noise.depth_sigma_m", "noise.depth_sigma_relative",
      "noise.nonholonomic_lateral_sigma", "noise.nonholonomic_vertical_sigma", "noise.zero_velocity_sigma",
      "noise.gravity", "noise.initial_position_sigma_m", "noise.initial_rotation_sigma_rad",
      "noise.initial_velocity_sigma", "noise.initial_gyro_bias_sigma", "noise.initial_accel_bias_sigma",
      "noise.rgbd_velocity_sigma"};
  for (const DoubleField& f : DoubleFields()) {
    const bool finite_only =
        std::find(must_be_finite.begin(), must_be_finite.end(), f.name) != must_be_finite.end();
    Config c;
    *f.get(&c) = std::numeric_limits<double>::infinity();
    const Status s = c.Validate();
    if (finite_only) {
      EXPECT_FALSE(s.ok()) << f.name << " = inf accepted";
      EXPECT_NE(s.message().find(std::string(f.name) + " = inf; must be finite"), std::string::npos)
          << f.name << ": " << s.message();
    } else {
      EXPECT_TRUE(s.ok()) << f.name << " = inf: " << s.message();
    }
  }
}

void ExpectConfigError(const std::string& json, const std::string& expected) {
  try {
    ConfigFromJsonString(json);
    ADD_FAILURE() << "accepted: " << json;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
        << "json: " << json << "\nmessage: " << e.what() << "\nexpected: " << expected;
  }
}

TEST(ConfigChecks, WrongJsonTypesNameTheField) {
  ExpectConfigError(R"({"window": {"size": "ten"}})", "window.size");
  ExpectConfigError(R"({"health": {"max_speed": [1]}})", "health.max_speed");
  ExpectConfigError(R"({"mode": 3})", "mode");
  ExpectConfigError(R"({"noise": {"imu": 1}})", "imu");
  ExpectConfigError(R"({"window": 5})", "window");
  ExpectConfigError(R"({"window": {"keep_history": "yes"}})", "window.keep_history");
}

TEST(ConfigChecks, ReliabilityFieldsAreRangeChecked) {
  ExpectConfigError(R"({"health": {"frozen_camera_frames": 0}})", "health.frozen_camera_frames = 0; must be >= 1");
  ExpectConfigError(R"({"health": {"max_imu_visual_gap_m": 0}})", "health.max_imu_visual_gap_m = 0; must be > 0");
  ExpectConfigError(R"({"health": {"max_acceleration": -1}})", "health.max_acceleration = -1; must be > 0");
  EXPECT_TRUE(ConfigFromJsonString(R"({"window": {"keep_history": true}})").window.keep_history);
  EXPECT_FALSE(Config().window.keep_history);  // bounded memory by default
}

TEST(ConfigChecks, IntegersMustBeIntegersInRange) {
  // A fractional value is not silently truncated, and a value beyond the
  // range of the field is not converted (which is undefined behaviour).
  ExpectConfigError(R"({"window": {"size": 2.5}})", "window.size");
  ExpectConfigError(R"({"window": {"size": 1e20}})", "window.size");
  ExpectConfigError(R"({"window": {"size": 4294967306}})", "window.size");
  ExpectConfigError(R"({"solver": {"max_iterations": -1e30}})", "solver.max_iterations");
  // Integral values written as floats are fine.
  EXPECT_EQ(ConfigFromJsonString(R"({"window": {"size": 12.0}})").window.size, 12);
  EXPECT_EQ(ConfigFromJsonString(R"({"window": {"size": 12}})").window.size, 12);
}

}  // namespace
}  // namespace avslam
