// RunOnInput gives the estimator the IMU that a simulated recording declares
// (RunInput::imu_spec): the grade's densities, turn-on bias spread and
// instantaneous samples, when RunOptions::imu_noise_from_recording is set.
#include <gtest/gtest.h>

#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/estimator/config.h"
#include "avslam/estimator/estimator.h"
#include "avslam/tools/dataset.h"
#include "avslam/tools/run_pipeline.h"
#include "avslam/tools/sim/simulator.h"
#include "avslam_build_paths.h"
#include "support/data.h"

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
  EXPECT_EQ(in.imu_sample_model, "instant");
  EXPECT_EQ(in.imu_spec->source, "simulated oxts grade");
  Config c;
  ApplyRecordingImuSpec(*in.imu_spec, &c);
  EXPECT_EQ(c.noise.imu.accel_noise_density, g.noise.accel_noise_density);
  EXPECT_EQ(c.noise.initial_accel_bias_sigma, g.accel_bias_sigma);
  EXPECT_EQ(c.noise.imu_sample_model, "held");  // the spec is noise only
  // A spec the config cannot hold is refused with the field's name.
  RecordingImuSpec bad = *in.imu_spec;
  bad.noise.gyro_random_walk = 0.0;
  EXPECT_THROW(ApplyRecordingImuSpec(bad, &c), ConfigError);
}

// A camera usable only from 8 s (the car moves from 3 s): vi mode has no
// estimate before, those frames hold placeholders, and the errors start at
// the first estimate (the devkit over the placeholders as well is far worse;
// with the camera from the start nothing is left out).
TEST(RunPipeline, ErrorsStartAtTheFirstEstimate) {
  RunOptions ro;
  ro.config.mode = "vi";
  const RunResult late = RunOnInput(InputFromSimulation(Drive(), DepthSource::kTruth, 0.0, 8.0), ro);
  ASSERT_TRUE(late.has_gt);
  const size_t f0 = late.first_estimated_frame;
  ASSERT_LT(f0, late.t_ns.size());
  EXPECT_GE(DtSec(late.t_ns.front(), late.t_ns[f0]), 8.0 - 1e-6);
  EXPECT_LE(DtSec(late.t_ns.front(), late.t_ns[f0]), 8.0 + 0.11);
  auto from = [f0](const std::vector<Eigen::Isometry3d>& v) {
    return std::vector<Eigen::Isometry3d>(v.begin() + static_cast<std::ptrdiff_t>(f0), v.end());
  };
  const KittiOdometryErrors sub = KittiDevkitErrors(from(late.gt_camera_poses), from(late.est_camera_poses));
  const KittiOdometryErrors all = KittiDevkitErrors(late.gt_camera_poses, late.est_camera_poses);
  ASSERT_GT(sub.count, 0u);
  EXPECT_EQ(late.kitti.count, sub.count);
  EXPECT_DOUBLE_EQ(late.kitti.t_err_pct, sub.t_err_pct);
  EXPECT_LT(all.count - sub.count, sub.count);
  std::cerr << "from frame " << f0 << ": t_err " << sub.t_err_pct << " % (" << sub.count << " segments); every frame "
            << all.t_err_pct << " % (" << all.count << ")\n";
  EXPECT_GT(all.t_err_pct, 2.0 * sub.t_err_pct);
  EXPECT_LT(late.kitti.t_err_pct, 2.0);
  const nlohmann::json j = RunResultToJson(late);
  EXPECT_EQ(j.at("first_estimated_frame").get<size_t>(), f0);
  const RunResult early = RunOnInput(InputFromSimulation(Drive(), DepthSource::kTruth), ro);
  EXPECT_EQ(early.first_estimated_frame, 0u);
  std::cerr << "camera from the start: t_err " << early.kitti.t_err_pct << " %\n";
}

// imu mode from the true start on a 90 s mixed route: told the true
// (oxts-grade) IMU, the window drifts less than with the config's
// MEMS-grade IMU noise on the same data (measured: t_err 4.2 % against
// 5.7 %; ATE 10.2 m against 7.8 m. With the old trust region of 1e4, which
// stalled the biases: 3.3 % against 19.4 %).
TEST(RunPipeline, ImuModeUsesTheRecordingsImuNoise) {
  const RunInput in = InputFromSimulation(Drive(), DepthSource::kTruth);
  RunOptions ro;
  ro.config.mode = "imu";
  ro.imu_noise_from_recording = false;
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
  EXPECT_LT(told.kitti.t_err_pct, 0.85 * config.kitti.t_err_pct);
}

// A recording that declares only what its samples are (KITTI's OXTS
// packets: instantaneous) keeps the config's noise and takes that sample
// model: on 10 Hz instantaneous samples of a curving drive, holding each
// sample for the next interval delays it by half a sample.
TEST(RunPipeline, RecordingsSampleModelWithTheConfigsNoise) {
  RunInput in = InputFromSimulation(Drive(), DepthSource::kTruth);
  EXPECT_EQ(in.imu_sample_model, "instant");
  in.imu_spec.reset();  // as a real recording: no declared noise
  std::vector<ImuSample> ten_hz;
  for (size_t i = 0; i < in.imu.size(); i += 10) ten_hz.push_back(in.imu[i]);
  in.imu = ten_hz;
  RunOptions ro;
  ro.config.mode = "imu";
  ro.config.solver.max_time_s = 10.0;  // iteration-limited
  const RunResult told = RunOnInput(in, ro);
  ro.imu_noise_from_recording = false;
  const RunResult config = RunOnInput(in, ro);
  EXPECT_EQ(told.imu_noise_source, "config, instant samples (the recording's)");
  EXPECT_EQ(config.imu_noise_source, "config");
  ASSERT_GT(told.kitti.count, 0u);
  std::cerr << "10 Hz: t_err instant " << told.kitti.t_err_pct << " %, held " << config.kitti.t_err_pct << " %\n";
  EXPECT_LT(told.kitti.t_err_pct, 0.5 * config.kitti.t_err_pct);  // measured 1.9 % against 31 %
  in.imu_sample_model = "sideways";
  ro.imu_noise_from_recording = true;
  EXPECT_THROW(RunOnInput(in, ro), Error);  // validated like a config
}

// A simulated recording along KITTI sequence `seq` as the bench makes it
// (oxts IMU, 1 px noise, 2 % outliers; duration 0 = whole); `poses` is the
// path of its poses file (the data folder is taken from it).
sim::SimOptions SimulatedSequence(const std::string& seq, const std::string& poses, double duration_s = 0.0) {
  sim::SimOptions so;
  so.source = sim::SimOptions::Source::kSequence;
  so.sequence = seq;
  so.duration_s = duration_s;
  so.pixel_noise_px = 1.0;
  so.outlier_fraction = 0.02;
  so.data_dir = poses.substr(0, poses.size() - std::string("/kitti_odometry/poses/" + seq + ".txt").size());
  return so;
}

// A semi-real recording of KITTI sequence `seq` (its real OXTS IMU, camera
// and Lidar simulated, 1 px noise, 2 % outliers); `poses` is the path of its
// poses file (the data folder is taken from it).
sim::SimOptions RealImuSequence(const std::string& seq, const std::string& poses, double duration_s) {
  sim::SimOptions so = SimulatedSequence(seq, poses, duration_s);
  so.imu = sim::ImuGrade::kReal;
  return so;
}

// vi on the real OXTS IMU of KITTI 00 (semi-real: camera and Lidar
// simulated), first 50 s, with docs/kitti_oxts_10hz.json. At 36 s the stream
// has a 1.6 s gap (packets KITTI filled in, left out): vi -> rgbd -> vi. The
// first IMU link after it gets a bias prior at the last estimate; without it
// the accel bias ran past health.max_accel_bias at every keyframe after the
// re-entry (592 re-initialisations in 120 s, t_err 44 %); measured t_err
// 0.41 % now, no re-initialisation.
TEST(RunPipeline, ViReentersAfterTheRealImusGap) {
  AVSLAM_REQUIRE_DATA(poses, "kitti_odometry/poses/00.txt");
  AVSLAM_REQUIRE_DATA(oxts, "kitti_raw/2011_10_03_drive_0027_sync/oxts");
  const sim::SimRecording rec = sim::SimulateRecording(RealImuSequence("00", poses, 50.0));  // the input's depths refer to it
  const RunInput in = InputFromSimulation(rec, DepthSource::kTruth);
  RunOptions ro;
  ro.config = LoadConfig(std::string(AVSLAM_SOURCE_DIR) + "/docs/kitti_oxts_10hz.json");
  ro.config.mode = "vi";
  ro.config.solver.max_time_s = 10.0;  // iteration-limited
  const RunResult r = RunOnInput(in, ro);
  auto has = [&r](EstimatorMode from, EstimatorMode to, const std::string& why) {
    for (const ModeSwitch& s : r.switches)
      if (s.from == from && s.to == to && s.reason.find(why) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has(EstimatorMode::kVi, EstimatorMode::kRgbd, "imu: no sample"));
  EXPECT_TRUE(has(EstimatorMode::kRgbd, EstimatorMode::kVi, "imu"));
  EXPECT_TRUE(r.divergences.empty()) << r.divergences.size() << " divergences, first: " << r.divergences.front().reason;
  ASSERT_GT(r.kitti.count, 0u);
  std::cerr << "00, 50 s, real IMU: t_err " << r.kitti.t_err_pct << " %, " << r.switches.size() << " switches\n";
  EXPECT_LT(r.kitti.t_err_pct, 1.5);
}

// Batch smoothing of a real-OXTS imu run (semi-real 04, whole drive): the
// non-holonomic factors of the batch take the mounting the window estimated.
// With T_B_V as given, the OXTS's pitch against the direction of travel
// held the speed down wherever the vertical row applied: t_err 4.92 %;
// measured 1.42 % with the mounting (the window alone 1.12 %).
TEST(RunPipeline, ImuBatchOnTheRealOxtsUsesTheWindowsMounting) {
  AVSLAM_REQUIRE_DATA(poses, "kitti_odometry/poses/04.txt");
  AVSLAM_REQUIRE_DATA(oxts, "kitti_raw/2011_09_30_drive_0016_sync/oxts");
  const sim::SimRecording rec = sim::SimulateRecording(RealImuSequence("04", poses, 0.0));
  RunInput in = InputFromSimulation(rec, DepthSource::kTruth);
  in.depths = nullptr;  // imu mode
  RunOptions ro;
  ro.config.mode = "imu";
  ro.config.solver.max_time_s = 10.0;  // iteration-limited
  ro.batch = true;
  const RunResult r = RunOnInput(in, ro);
  ASSERT_TRUE(r.batch);
  ASSERT_GT(r.kitti.count, 0u);
  std::cerr << "04, real IMU, imu mode, batch: t_err " << r.kitti.t_err_pct << " %\n";
  EXPECT_LT(r.kitti.t_err_pct, 2.5);
}

// KITTI 00's OXTS (raw drive 2011_10_03_0027) has a 1.66 s stretch of
// packets KITTI filled in at 278.4-280.0 s, in a right turn whose yaw rate
// peaks between the packets around it. imu mode from the OXTS state 2 s
// before to 2 s after it: the heading change against the OXTS attitude. The
// line between the two packets misses 12.6 deg of the turn (47.5 deg
// integrated against 59.9); with the bridge's cubic yaw rate the heading is
// off by 0.8 deg after the 5.8 s (a 91 deg turn).
TEST(RunPipeline, ImuModeBridgesKittis00GapInATurn) {
  AVSLAM_REQUIRE_DATA(dir, "kitti_raw/2011_10_03_drive_0027_sync");
  const Recording rec = LoadRecording(dir);
  const std::vector<bool> filled = FilledOxtsPackets(rec.oxts);
  ASSERT_GT(rec.oxts.size(), 2730u);
  const size_t k0 = 2686, k1 = 2702;  // the real packets around the fill
  for (size_t k = k0 + 1; k < k1; ++k) ASSERT_TRUE(filled[k]) << k;
  ASSERT_FALSE(filled[k0] || filled[k1]);
  const std::vector<NavState> gt = OxtsToNavStates(rec.oxts);
  const size_t a = k0 - 20, b = k1 + 20;
  Config c;
  c.mode = "imu";
  c.noise.imu_sample_model = rec.imu_sample_model;
  c.solver.max_time_s = 10.0;  // iteration-limited
  Estimator est(c, rec.calib);
  FullState s0;
  s0.nav = gt[a];
  est.SetInitialState(s0, true);
  for (const ImuSample& s : rec.imu) {
    if (s.t_ns < gt[a].t_ns) continue;
    if (s.t_ns > gt[b].t_ns) break;
    est.AddImu(s);
    est.MarkFrameTime(s.t_ns + SecToNs(0.03));
  }
  EXPECT_EQ(est.Stats().imu_gaps_bridged, 1);
  ASSERT_TRUE(est.Latest().valid);
  const Eigen::Matrix3d truth = gt[a].R_W_B.transpose() * gt[b].R_W_B;
  const Eigen::Matrix3d estimated = gt[a].R_W_B.transpose() * est.Latest().state.nav.R_W_B;
  const double turn = RpyFromRotation(truth).z() * 180.0 / M_PI;
  const double heading = WrapAngle(RpyFromRotation(estimated).z() - RpyFromRotation(truth).z()) * 180.0 / M_PI;
  std::cerr << "00 at 278 s: turn " << turn << " deg over " << DtSec(gt[a].t_ns, gt[b].t_ns)
            << " s, heading error " << heading << " deg at " << NsToSec(est.Latest().t_ns - gt[b].t_ns) << " s\n";
  EXPECT_LT(std::abs(turn), 100.0);
  EXPECT_GT(std::abs(turn), 50.0);
  EXPECT_LT(std::abs(heading), 4.0);
}

// imu mode, 1.5 s without IMU samples while the frames go on (RunOnInput
// marks every frame's time): the gap is bridged once, from the last sample
// (frames predict on a copy of the open interval, so nothing of the gap is
// integrated a second time), and the error stays near the run without the
// gap.
TEST(RunPipeline, ImuModeBridgesAGapWhileFramesArrive) {
  RunInput in = InputFromSimulation(Drive(), DepthSource::kTruth);
  RunOptions ro;
  ro.config.mode = "imu";
  ro.config.solver.max_time_s = 10.0;  // iteration-limited
  const RunResult full = RunOnInput(in, ro);
  const TimeNs t0 = in.frames.front().t_ns;
  std::vector<ImuSample> gapped;
  for (const ImuSample& s : in.imu) {
    const double t = DtSec(t0, s.t_ns);
    if (t < 40.0 || t >= 41.5) gapped.push_back(s);
  }
  in.imu = gapped;
  const RunResult gap = RunOnInput(in, ro);
  EXPECT_EQ(full.stats.imu_gaps_bridged, 0);
  EXPECT_EQ(gap.stats.imu_gaps_bridged, 1);
  EXPECT_TRUE(gap.divergences.empty());
  for (const ModeSwitch& s : gap.switches) EXPECT_NE(s.to, EstimatorMode::kNone) << s.reason;
  std::cerr << "ATE RMSE: no gap " << full.ate.translation_m.rmse << " m, 1.5 s gap " << gap.ate.translation_m.rmse
            << " m\n";
  EXPECT_LT(gap.ate.translation_m.rmse, full.ate.translation_m.rmse + 2.0);
}

// auto mode on the first 30 s of simulated KITTI 08: the camera is usable
// only from 2 s, so the run starts in imu mode from a levelled attitude while
// the car accelerates. The visual window that follows starts afresh rather
// than inherit those keyframes (estimator.cc, FinishKeyframe); before, the
// gravity initialiser got a corrupted visual trajectory (pitch -6.9 deg
// against 1.6 deg in vi mode) and the divergence monitor fired 170 times.
TEST(RunPipeline, AutoModeStartingInImuModeMatchesVi) {
  AVSLAM_REQUIRE_DATA(poses, "kitti_odometry/poses/08.txt");
  const sim::SimRecording rec = sim::SimulateRecording(SimulatedSequence("08", poses, 30.0));
  const RunInput in = InputFromSimulation(rec, DepthSource::kLidar);
  RunOptions ro;
  ro.config.mode = "vi";
  const RunResult vi = RunOnInput(in, ro);
  ro.config.mode = "auto";
  const RunResult au = RunOnInput(in, ro);
  ASSERT_GT(au.kitti.count, 0u);
  ASSERT_FALSE(au.switches.empty());
  EXPECT_EQ(au.switches.front().to, EstimatorMode::kImu);
  std::cerr << "auto: t_err " << au.kitti.t_err_pct << " %, ATE " << au.ate.translation_m.rmse << " m, "
            << au.divergences.size() << " divergences; vi: " << vi.kitti.t_err_pct << " %, "
            << vi.ate.translation_m.rmse << " m\n";
  EXPECT_TRUE(au.divergences.empty());
  // The gravity initialiser saw the same visual trajectory: the same roll
  // and pitch (and sigmas) in the switch to vi.
  auto seed_reason = [](const RunResult& r) {
    for (const auto& sw : r.switches)
      if (sw.to == EstimatorMode::kVi && sw.reason.rfind("gravity initialised", 0) == 0) return sw.reason;
    return std::string();
  };
  EXPECT_FALSE(seed_reason(vi).empty());
  EXPECT_EQ(seed_reason(au), seed_reason(vi));
  // Measured 0.36 % / 0.50 m against vi's 0.14 % / 0.06 m: auto's frames
  // from 1 s, in imu mode on a levelled guess while the car accelerates,
  // count too (vi's estimate starts at 2.1 s), and they make most of auto's
  // error whatever vi's. The corrupted seed gave metres.
  EXPECT_LT(au.kitti.t_err_pct, vi.kitti.t_err_pct + 0.4);
  EXPECT_LT(au.ate.translation_m.rmse, vi.ate.translation_m.rmse + 0.7);
}

// The Lidar depth of a track in every keyframe that sees it
// (LidarTargetDepthFactor), not only in the landmark's host: vi on
// simulated 04 (oxts IMU, Lidar depths from simulated scans, the bench's
// seed). Each target keyframe's position is tied to the Lidar directly; the
// window's tilt, and so its forward acceleration, is then right to ~0.01 deg
// after 2.5 s of vi. Measured 0.05 % with, 0.19 % without.
TEST(RunPipeline, LidarDepthInEveryKeyframeSharpensVi) {
  AVSLAM_REQUIRE_DATA(poses, "kitti_odometry/poses/04.txt");
  const sim::SimRecording rec = sim::SimulateRecording(SimulatedSequence("04", poses));
  const RunInput in = InputFromSimulation(rec, DepthSource::kLidar);
  RunOptions ro;
  ro.config.mode = "vi";
  ASSERT_TRUE(ro.config.window.lidar_depth_every_keyframe);  // the default
  const RunResult every = RunOnInput(in, ro);
  ro.config.window.lidar_depth_every_keyframe = false;
  const RunResult host = RunOnInput(in, ro);
  ASSERT_GT(every.kitti.count, 0u);
  ASSERT_GT(host.kitti.count, 0u);
  std::cerr << "every keyframe: t_err " << every.kitti.t_err_pct << " %, ATE " << every.ate.translation_m.rmse
            << " m; host only: " << host.kitti.t_err_pct << " %, " << host.ate.translation_m.rmse << " m\n";
  EXPECT_LT(every.kitti.t_err_pct, 0.12);
  EXPECT_LT(every.kitti.t_err_pct, 0.5 * host.kitti.t_err_pct);
  EXPECT_TRUE(every.divergences.empty());
}

}  // namespace
}  // namespace avslam
