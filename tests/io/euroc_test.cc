// EuRoC ASL readers on the bundled files (LF and CRLF copies).
#include <gtest/gtest.h>

#include <cmath>

#include "avslam/core/lie.h"
#include "avslam/tools/dataset.h"
#include "support/data.h"

namespace avslam {
namespace {

TEST(Euroc, ImuLfAndCrlf) {
  AVSLAM_REQUIRE_DATA(lf, "euroc/V1_01_easy/mav0/imu0/data.csv");
  AVSLAM_REQUIRE_DATA(crlf, "euroc/V1_02_medium/mav0/imu0/data.csv");
  ReadReport r1, r2;
  const auto a = ReadEurocImu(lf, {}, &r1);
  const auto b = ReadEurocImu(crlf, {}, &r2);
  EXPECT_EQ(a.size(), 29120u);
  EXPECT_EQ(b.size(), 17100u);
  EXPECT_EQ(r1.skipped + r2.skipped, 0u);
  EXPECT_NEAR(DtSec(a.front().t_ns, a.back().t_ns), 145.6, 0.05);
  EXPECT_NEAR(DtSec(b.front().t_ns, b.back().t_ns), 85.5, 0.05);
  // First and last lines of the files.
  EXPECT_EQ(a[0].t_ns, 1403715273262142976LL);
  EXPECT_DOUBLE_EQ(a[0].gyro.x(), -0.0020943951023931952);
  EXPECT_DOUBLE_EQ(a[0].accel.x(), 9.0874956666666655);
  EXPECT_DOUBLE_EQ(a[0].accel.z(), -3.6938381666666662);
  EXPECT_EQ(b.back().t_ns, 1403715609407142912LL);
  EXPECT_DOUBLE_EQ(b.back().gyro.z(), 0.080983277292536876);
  EXPECT_DOUBLE_EQ(b.back().accel.z(), -3.2525389166666665);
}

TEST(Euroc, GroundTruth) {
  AVSLAM_REQUIRE_DATA(path, "euroc/V1_02_medium/mav0/state_groundtruth_estimate0/data.csv");
  const auto gt = ReadEurocGroundTruth(path);
  ASSERT_EQ(gt.size(), 16702u);
  EXPECT_NEAR(DtSec(gt.front().nav.t_ns, gt.back().nav.t_ns), 83.5, 0.05);
  const FullState& s = gt.front();
  EXPECT_EQ(s.nav.t_ns, 1403715524907143168LL);
  EXPECT_DOUBLE_EQ(s.nav.p_W.x(), 0.515356);
  // q_RS_wxyz = 0.161996, 0.789985, -0.205376, 0.554528
  const Eigen::Quaterniond q(s.nav.R_W_B);
  const Eigen::Quaterniond ref = Eigen::Quaterniond(0.161996, 0.789985, -0.205376, 0.554528).normalized();
  EXPECT_LT(std::fabs(std::fabs(q.dot(ref)) - 1.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.nav.v_W.x(), -0.002276);
  EXPECT_DOUBLE_EQ(s.bias.gyro.z(), 0.075806);
  EXPECT_DOUBLE_EQ(s.bias.accel.x(), -0.013337);
}

TEST(Euroc, AllSequencesCounts) {
  AVSLAM_REQUIRE_DATA(dir, "euroc");
  const std::vector<std::tuple<std::string, size_t, size_t>> expected = {
      {"V1_03_difficult", 21500, 20932}, {"V2_01_easy", 22800, 22401},
      {"V2_03_difficult", 23370, 22970}, {"MH_04_difficult", 20320, 19753}};
  for (const auto& [seq, n_imu, n_gt] : expected) {
    EXPECT_EQ(ReadEurocImu(dir + "/" + seq + "/mav0/imu0/data.csv").size(), n_imu) << seq;
    EXPECT_EQ(ReadEurocGroundTruth(dir + "/" + seq + "/mav0/state_groundtruth_estimate0/data.csv").size(), n_gt) << seq;
  }
}

TEST(Euroc, CameraListAndSensorYaml) {
  AVSLAM_REQUIRE_DATA(cam, "euroc/V1_01_easy/mav0/cam0");
  const FileList list = ReadEurocCameraList(cam);
  EXPECT_EQ(list.t_ns.size(), 95u);
  EXPECT_EQ(list.existing, 95u);
  EXPECT_EQ(list.t_ns[0], 1403715273262142976LL);
  const EurocCameraSensor s = ReadEurocCameraSensor(cam + "/sensor.yaml");
  EXPECT_DOUBLE_EQ(s.camera.fx, 458.654);
  EXPECT_DOUBLE_EQ(s.camera.fy, 457.296);
  EXPECT_DOUBLE_EQ(s.camera.cx, 367.215);
  EXPECT_DOUBLE_EQ(s.camera.cy, 248.375);
  EXPECT_DOUBLE_EQ(s.camera.k1, -0.28340811);
  EXPECT_DOUBLE_EQ(s.camera.p2, 1.76187114e-05);
  EXPECT_EQ(s.camera.width, 752);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_DOUBLE_EQ(s.rate_hz, 20.0);
  EXPECT_NEAR(s.T_B_C.translation().x(), -0.0216401454975, 1e-12);
  EXPECT_NEAR(s.T_B_C.linear()(0, 1), -0.999880929698, 1e-9);
  // The first image decodes to the resolution in the yaml.
  const GrayImage img = ReadGrayImage(list.files[0]);
  EXPECT_EQ(img.width, 752);
  EXPECT_EQ(img.height, 480);
}

TEST(Euroc, RecordingLoader) {
  AVSLAM_REQUIRE_DATA(dir, "euroc/V1_02_medium");
  const Recording rec = LoadRecording(dir);
  EXPECT_EQ(rec.imu.size(), 17100u);
  EXPECT_TRUE(rec.imu_sample_model.empty());  // the format does not say
  EXPECT_EQ(rec.gt_states.size(), 16702u);
  EXPECT_TRUE(rec.gt_from_states_csv);
}

}  // namespace
}  // namespace avslam
