// KITTI raw readers on the bundled files in ../shared/data.
#include <gtest/gtest.h>

#include <cmath>

#include "avslam/core/lie.h"
#include "avslam/tools/dataset.h"
#include "support/data.h"

namespace avslam {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(KittiDateTime, ParsesNanosecondsUtc) {
  // Reference values from Python's calendar.timegm on the same strings.
  EXPECT_EQ(ParseKittiDateTime("2011-09-30 12:40:25.563828560"), 1317386425563828560LL);
  EXPECT_EQ(ParseKittiDateTime("2011-09-30 12:42:20.411680187"), 1317386540411680187LL);
  EXPECT_EQ(ParseKittiDateTime("1970-01-01 00:00:00"), 0);
  EXPECT_EQ(ParseKittiDateTime("1970-01-01 00:00:01.5"), 1500000000LL);
  EXPECT_EQ(ParseKittiDateTime("2000-03-01 00:00:00") - ParseKittiDateTime("2000-02-28 00:00:00"),
            2LL * 86400 * 1000000000LL);  // 2000 is a leap year
  EXPECT_THROW(ParseKittiDateTime("2011-13-30 12:40:25.5"), InputError);
  EXPECT_THROW(ParseKittiDateTime("2011-09-30 12:40:25.1234567890"), InputError);
  EXPECT_THROW(ParseKittiDateTime("2011/09/30 12:40:25"), InputError);
  EXPECT_THROW(ParseKittiDateTime("garbage"), InputError);
  // Found by fuzz_oxts: a far-future year overflowed int64 nanoseconds.
  EXPECT_THROW(ParseKittiDateTime("9999-12-31 23:59:59.999999999"), InputError);
  EXPECT_THROW(ParseKittiDateTime("1000-01-01 00:00:00"), InputError);
  EXPECT_EQ(ParseKittiDateTime("2261-12-31 23:59:59.999999999"), 9214646399999999999LL);
}

TEST(KittiRaw, Drive0027Oxts) {
  AVSLAM_REQUIRE_DATA(dir, "kitti_raw/2011_09_30_drive_0027_sync");
  ReadReport report;
  const auto oxts = ReadKittiOxts(dir + "/oxts", {}, &report);
  ASSERT_EQ(oxts.size(), 1106u);
  EXPECT_EQ(report.records, 1106u);
  EXPECT_EQ(report.skipped, 0u);
  EXPECT_EQ(oxts.front().t_ns, 1317386425563828560LL);
  EXPECT_EQ(oxts.back().t_ns, 1317386540411680187LL);
  EXPECT_NEAR(DtSec(oxts.front().t_ns, oxts.back().t_ns), 114.8, 0.05);
  // Spot values of data/0000000000.txt.
  const OxtsPacket& p = oxts.front();
  EXPECT_DOUBLE_EQ(p.lat, 48.98523696217);
  EXPECT_DOUBLE_EQ(p.lon, 8.3936414564418);
  EXPECT_DOUBLE_EQ(p.alt, 116.37242889404);
  EXPECT_DOUBLE_EQ(p.yaw, -0.5572466732051);
  EXPECT_DOUBLE_EQ(p.vn, -0.45609813628994);
  EXPECT_DOUBLE_EQ(p.ve, 0.71242591484512);
  EXPECT_DOUBLE_EQ(p.ax, 0.12150972368532);
  EXPECT_DOUBLE_EQ(p.az, 9.8417666353834);
  EXPECT_DOUBLE_EQ(p.wx, -0.0066745766194328);
  EXPECT_DOUBLE_EQ(p.wz, 0.052728450971027);
  EXPECT_DOUBLE_EQ(p.vel_accuracy, 0.012041594578792);
  EXPECT_EQ(p.navstat, 4);
  EXPECT_EQ(p.numsats, 10);
  EXPECT_EQ(p.orimode, 6);

  const auto imu = OxtsToImu(oxts);
  ASSERT_EQ(imu.size(), oxts.size());
  EXPECT_EQ(imu[0].t_ns, p.t_ns);
  EXPECT_EQ(imu[0].accel, Eigen::Vector3d(p.ax, p.ay, p.az));
  EXPECT_EQ(imu[0].gyro, Eigen::Vector3d(p.wx, p.wy, p.wz));
  // A car at rest-ish: specific force magnitude about g.
  EXPECT_NEAR(imu[0].accel.norm(), 9.81, 0.1);

  const auto stats = AnalyzeTimestamps([&] {
    std::vector<TimeNs> t;
    for (const auto& q : oxts) t.push_back(q.t_ns);
    return t;
  }());
  EXPECT_NEAR(stats.rate_hz, 10.0, 0.1);
  EXPECT_EQ(stats.long_gaps, 0u);
}

// A recorded-looking stream (vibration on every field) with a stretch filled
// in on the line between two packets, and two extrapolated ones in front.
TEST(KittiRaw, FilledOxtsPacketsAreFound) {
  std::vector<OxtsPacket> p(40);
  for (size_t k = 0; k < p.size(); ++k) {
    const double t = 0.1 * static_cast<double>(k);
    OxtsPacket& q = p[k];
    q.t_ns = SecToNs(t);
    q.ax = 0.3 * std::sin(7.1 * t) + 0.01 * std::cos(91.0 * t);
    q.ay = 0.2 * std::cos(5.3 * t);
    q.az = 9.81 + 0.05 * std::sin(41.0 * t);
    q.wx = 0.01 * std::sin(13.0 * t);
    q.wy = 0.02 * std::cos(17.0 * t);
    q.wz = 0.1 * std::sin(0.7 * t) + 0.003 * std::sin(29.0 * t);
    q.roll = 0.01 * std::sin(t);
    q.pitch = 0.02 * std::cos(t);
    q.vf = 10.0 + std::sin(0.3 * t);
    q.vl = 0.01 * std::sin(3.0 * t);
    q.vu = 0.02 * std::cos(2.0 * t);
  }
  const std::vector<OxtsPacket> recorded = p;
  EXPECT_EQ(CountFilledStretches(FilledOxtsPackets(recorded)).packets, 0);
  // Packets from..to of `out` on the line between recorded packets a and b.
  auto fill_in = [&](std::vector<OxtsPacket>* out, size_t from, size_t to, size_t a, size_t b) {
    for (size_t k = from; k <= to; ++k) {
      const double u = (static_cast<double>(k) - a) / (static_cast<double>(b) - a);
      auto lerp = [u](double x, double y) { return x + u * (y - x); };
      OxtsPacket& q = (*out)[k];
      const OxtsPacket &pa = recorded[a], &pb = recorded[b];
      q.ax = lerp(pa.ax, pb.ax), q.ay = lerp(pa.ay, pb.ay), q.az = lerp(pa.az, pb.az);
      q.wx = lerp(pa.wx, pb.wx), q.wy = lerp(pa.wy, pb.wy), q.wz = lerp(pa.wz, pb.wz);
      q.roll = lerp(pa.roll, pb.roll), q.pitch = lerp(pa.pitch, pb.pitch);
      q.vf = lerp(pa.vf, pb.vf), q.vl = lerp(pa.vl, pb.vl), q.vu = lerp(pa.vu, pb.vu);
    }
  };
  auto fill = [&](size_t from, size_t to, size_t a, size_t b) { fill_in(&p, from, to, a, b); };
  fill(11, 24, 10, 25);  // a gap: 11..24 made up, 10 and 25 recorded
  fill(0, 2, 3, 6);      // extrapolated before the first recorded packet (3)
  const std::vector<bool> filled = FilledOxtsPackets(p);
  for (size_t k = 0; k < p.size(); ++k) EXPECT_EQ(filled[k], k <= 2 || (k >= 11 && k <= 24)) << "packet " << k;
  const FilledStretches c = CountFilledStretches(filled);
  EXPECT_EQ(c.stretches, 2);
  EXPECT_EQ(c.packets, 17);
  const std::vector<ImuSample> imu = OxtsToImu(p, filled);
  ASSERT_EQ(imu.size(), p.size() - 17);
  EXPECT_EQ(imu.front().t_ns, p[3].t_ns);
  EXPECT_EQ(imu[7].t_ns, p[10].t_ns);
  EXPECT_EQ(imu[8].t_ns, p[25].t_ns);
  EXPECT_EQ(OxtsToImu(p).size(), p.size());
  // One field off the line (a recorded packet that happens to be close on
  // the others) is not filled.
  p[15].wz += 1e-6;
  EXPECT_FALSE(FilledOxtsPackets(p)[15]);
  // One filled packet next to the first recorded one does not take it along.
  std::vector<OxtsPacket> q = recorded;
  fill_in(&q, 1, 1, 0, 2);
  const std::vector<bool> fq = FilledOxtsPackets(q);
  EXPECT_TRUE(fq[1]);
  EXPECT_FALSE(fq[0]);
}

// The filled stretches of the real drives (FilledOxtsPackets): 06's drive
// starts with 12, 00's has nine (its first 14 packets, then eight of 14-16
// packets), and 04's has none.
TEST(KittiRaw, FilledOxtsPacketsOfTheOdometryDrives) {
  AVSLAM_REQUIRE_DATA(d06, "kitti_raw/2011_09_30_drive_0020_sync");
  AVSLAM_REQUIRE_DATA(d00, "kitti_raw/2011_10_03_drive_0027_sync");
  AVSLAM_REQUIRE_DATA(d04, "kitti_raw/2011_09_30_drive_0016_sync");
  const std::vector<bool> f06 = FilledOxtsPackets(ReadKittiOxts(d06 + "/oxts"));
  for (size_t k = 0; k < 20; ++k) EXPECT_EQ(f06[k], k < 12) << "packet " << k;
  EXPECT_EQ(CountFilledStretches(f06).packets, 12);
  const FilledStretches c00 = CountFilledStretches(FilledOxtsPackets(ReadKittiOxts(d00 + "/oxts")));
  EXPECT_EQ(c00.stretches, 9);
  EXPECT_EQ(c00.packets, 134);
  EXPECT_EQ(CountFilledStretches(FilledOxtsPackets(ReadKittiOxts(d04 + "/oxts"))).packets, 0);
}

TEST(KittiRaw, NavStatesFollowOxts) {
  AVSLAM_REQUIRE_DATA(dir, "kitti_raw/2011_09_30_drive_0027_sync");
  const auto oxts = ReadKittiOxts(dir + "/oxts");
  const auto states = OxtsToNavStates(oxts);
  ASSERT_EQ(states.size(), oxts.size());
  EXPECT_LT(states[0].p_W.norm(), 1e-9);
  for (size_t i : {size_t{0}, size_t{500}, size_t{1105}}) {
    const Eigen::Vector3d rpy = RpyFromRotation(states[i].R_W_B);
    EXPECT_NEAR(rpy.x(), oxts[i].roll, 1e-9);
    EXPECT_NEAR(rpy.y(), oxts[i].pitch, 1e-9);
    EXPECT_NEAR(WrapAngle(rpy.z() - oxts[i].yaw), 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(states[i].v_W.x(), oxts[i].ve);
    EXPECT_DOUBLE_EQ(states[i].v_W.y(), oxts[i].vn);
    EXPECT_DOUBLE_EQ(states[i].v_W.z(), oxts[i].vu);
    EXPECT_DOUBLE_EQ(states[i].p_W.z(), oxts[i].alt - oxts[0].alt);
  }
  // Velocities integrate to the Mercator positions (central differences);
  // the devkit's scale makes the local frame metric.
  double worst = 0.0;
  for (size_t i = 1; i + 1 < states.size(); ++i) {
    const double dt = DtSec(states[i - 1].t_ns, states[i + 1].t_ns);
    const Eigen::Vector3d v_fd = (states[i + 1].p_W - states[i - 1].p_W) / dt;
    worst = std::max(worst, (v_fd - states[i].v_W).head<2>().norm());
  }
  EXPECT_LT(worst, 0.5);  // m/s, with 10 Hz timing jitter
  // Forward speed from vf, vl equals the horizontal speed of v_W.
  for (size_t i = 0; i < oxts.size(); i += 100) {
    EXPECT_NEAR(std::hypot(oxts[i].vf, oxts[i].vl), states[i].v_W.head<2>().norm(), 0.05);
  }
}

TEST(KittiRaw, Mercator) {
  // At the equator with scale 1, one degree of longitude is er * pi / 180.
  const Eigen::Vector2d m = LatLonToMercator(0.0, 1.0, 1.0);
  EXPECT_NEAR(m.x(), 6378137.0 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(m.y(), 0.0, 1e-6);
  // Small latitude steps near lat0 are metric: 1e-5 deg of latitude ~ 1.113 m.
  const double s = std::cos(49.0 * kDeg);
  const double dy = LatLonToMercator(49.00001, 8.0, s).y() - LatLonToMercator(49.0, 8.0, s).y();
  EXPECT_NEAR(dy, 6378137.0 * 1e-5 * kDeg, 1e-3);
}

TEST(KittiRaw, Drive0001Streams) {
  AVSLAM_REQUIRE_DATA(dir, "kitti_raw/2011_09_26_drive_0001_sync");
  ReadReport report;
  const auto cam = ReadKittiFileList(dir + "/image_00", ".png", {}, &report);
  EXPECT_EQ(cam.t_ns.size(), 108u);
  EXPECT_EQ(cam.existing, 0u);  // images are not bundled
  EXPECT_EQ(cam.files[3].substr(cam.files[3].size() - 28), "image_00/data/0000000003.png");
  const auto velo = ReadKittiFileList(dir + "/velodyne_points", ".bin", {}, &report);
  EXPECT_EQ(velo.t_ns.size(), 108u);
  EXPECT_EQ(velo.t_ns[0], ParseKittiDateTime("2011-09-26 13:02:25.951199337"));
}

TEST(KittiRaw, Calibration2011_09_26) {
  AVSLAM_REQUIRE_DATA(dir, "kitti_raw/2011_09_26_calib");
  const Eigen::Isometry3d T_velo_imu = ReadKittiImuToVelo(dir + "/calib_imu_to_velo.txt");
  EXPECT_NEAR(T_velo_imu.linear()(0, 0), 9.999976e-01, 1e-6);
  EXPECT_NEAR(T_velo_imu.translation().x(), -8.086759e-01, 1e-12);
  EXPECT_NEAR(T_velo_imu.translation().z(), -7.997231e-01, 1e-12);
  EXPECT_TRUE(IsRotation(T_velo_imu.linear(), 1e-12));
  const Eigen::Isometry3d T_cam_velo = ReadKittiVeloToCam(dir + "/calib_velo_to_cam.txt");
  EXPECT_NEAR(T_cam_velo.linear()(0, 1), -9.999714e-01, 1e-6);
  EXPECT_NEAR(T_cam_velo.translation().y(), -7.631618e-02, 1e-12);
  const KittiCamToCam cc = ReadKittiCamToCam(dir + "/calib_cam_to_cam.txt");
  ASSERT_EQ(cc.cameras.size(), 4u);
  EXPECT_EQ(cc.cameras.at(0).S_rect, Eigen::Vector2i(1242, 375));
  EXPECT_DOUBLE_EQ(cc.cameras.at(0).P_rect(0, 0), 7.215377e+02);
  EXPECT_DOUBLE_EQ(cc.cameras.at(1).P_rect(0, 3), -3.875744e+02);
  EXPECT_DOUBLE_EQ(cc.cameras.at(2).D(0), -3.691481e-01);
  EXPECT_DOUBLE_EQ(cc.cameras.at(3).T(0), -4.731050e-01);
}

TEST(KittiRaw, RecordingFromDriveUsesDateCalib) {
  AVSLAM_REQUIRE_DATA(dir, "kitti_raw/2011_09_26_drive_0001_sync");
  const Recording rec = LoadRecording(dir);
  EXPECT_EQ(rec.oxts.size(), 108u);
  EXPECT_EQ(rec.imu.size(), 108u);
  EXPECT_EQ(rec.gt_states.size(), 108u);
  EXPECT_FALSE(rec.gt_from_states_csv);
  EXPECT_EQ(rec.camera.t_ns.size(), 108u);
  EXPECT_EQ(rec.camera_right.t_ns.size(), 108u);
  EXPECT_EQ(rec.lidar.t_ns.size(), 108u);
  ASSERT_TRUE(rec.has_imu_to_velo);
  ASSERT_TRUE(rec.has_camera_calib);
  EXPECT_DOUBLE_EQ(rec.calib.camera.fx, 7.215377e+02);
  EXPECT_EQ(rec.calib.camera.width, 1242);
  EXPECT_NEAR(rec.calib.stereo_baseline_m, 3.875744e+02 / 7.215377e+02, 1e-12);
  // Camera (rectified cam0) axes in the IMU frame: z forward ~ IMU x, x right ~ IMU -y.
  const Eigen::Matrix3d R_B_C = rec.calib.T_B_C.linear();
  EXPECT_GT(R_B_C.col(2).dot(Eigen::Vector3d::UnitX()), 0.99);
  EXPECT_GT(R_B_C.col(0).dot(-Eigen::Vector3d::UnitY()), 0.99);
  EXPECT_GT(R_B_C.col(1).dot(-Eigen::Vector3d::UnitZ()), 0.99);
  // KITTI rig: the OXTS unit sits behind the Velodyne (0.81 m) and the camera (1.08 m).
  EXPECT_NEAR(rec.calib.T_B_C.translation().x(), 1.08, 0.02);
  EXPECT_EQ(rec.report.skipped, 0u);
}

}  // namespace
}  // namespace avslam
