// RunOnInput gives the estimator the IMU that a simulated recording declares
// (RunInput::imu_spec): the grade's densities, turn-on bias spread and
// instantaneous samples, when RunOptions::imu_noise_from_recording is set.
#include <gtest/gtest.h>

#include "avslam/tools/run_pipeline.h"
#include "avslam/tools/sim/simulator.h"

namespace avslam {
namespace {

const sim::SimRecording& Drive() {
  static const sim::SimRecording rec = [] {
    sim::SimOptions o;
    o.source = sim::SimOptions::Source::kRoute;
    o.route.kind = sim::RouteKind::kMixed;
    o.route.duration_s = 90.0;
    o.seed = 5;
    o.lidar = false;
    return sim::SimulateRecording(o);
  }();
  return rec;
}

TEST(RunPipeline, SimulatedRecordingDeclaresItsImuGrade) {
  const RunInput in = InputFromSimulation(Drive(), DepthSource::kTruth);
  ASSERT_TRUE(in.imu_spec.has_value());
  const sim::ImuGradeSpec g = sim::GradeSpec(sim::ImuGrade::kOxts);
  EXPECT_EQ(in.imu_spec->noise.gyro_noise_density, g.noise.gyro_noise_density);
  EXPECT_EQ(in.imu_spec->noise.accel_random_walk, g.noise.accel_random_walk);
  EXPECT_EQ(in.imu_spec->gyro_bias_sigma, g.gyro_bias_sigma);
  EXPECT_EQ(in.imu_spec->sample_model, "instant");
  EXPECT_EQ(in.imu_spec->source, "simulated oxts grade");
  Config c;
  ApplyRecordingImuSpec(*in.imu_spec, &c);
  EXPECT_EQ(c.noise.imu.accel_noise_density, g.noise.accel_noise_density);
  EXPECT_EQ(c.noise.initial_accel_bias_sigma, g.accel_bias_sigma);
  EXPECT_EQ(c.noise.imu_sample_model, "instant");
  // A spec the config cannot hold is refused with the field's name.
  RecordingImuSpec bad = *in.imu_spec;
  bad.noise.gyro_random_walk = 0.0;
  EXPECT_THROW(ApplyRecordingImuSpec(bad, &c), ConfigError);
}

// imu mode from the true start on a 90 s mixed route: told the true
// (oxts-grade) IMU, the window drifts far less than with the config's
// MEMS-grade IMU noise on the same data (measured: t_err 3.3 % against
// 19.4 %, ATE 7.8 m against 38.7 m).
TEST(RunPipeline, ImuModeUsesTheRecordingsImuNoise) {
  const RunInput in = InputFromSimulation(Drive(), DepthSource::kTruth);
  RunOptions ro;
  ro.config.mode = "imu";
  const RunResult config = RunOnInput(in, ro);
  ro.imu_noise_from_recording = true;
  const RunResult told = RunOnInput(in, ro);
  EXPECT_EQ(told.imu_noise_source, "simulated oxts grade");
  EXPECT_EQ(config.imu_noise_source, "config");
  ASSERT_TRUE(told.has_gt);
  ASSERT_GT(told.kitti.count, 0u);
  std::cerr << "t_err told " << told.kitti.t_err_pct << " %, config " << config.kitti.t_err_pct << " %; ATE "
            << told.ate.translation_m.rmse << " / " << config.ate.translation_m.rmse << " m\n";
  EXPECT_LT(told.kitti.t_err_pct, 5.0);
  EXPECT_LT(told.ate.translation_m.rmse, 12.0);
  EXPECT_LT(told.kitti.t_err_pct, 0.5 * config.kitti.t_err_pct);
}

}  // namespace
}  // namespace avslam
