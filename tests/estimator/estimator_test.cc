// The Estimator facade against ground truth on short simulated drives, the
// mode switches in each direction, and the API.
#include "avslam/estimator/estimator.h"

#include <gtest/gtest.h>

#include "avslam/core/error.h"
#include <Eigen/Eigenvalues>
#include "estimator/estimator_sim.h"

namespace avslam {
namespace {

using test::SimDrive;
using test::SimDriveOptions;

Config TestConfig(const std::string& mode) { return test::SimDriveConfig(mode); }

TEST(Estimator, ViModeTracksGroundTruth) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  SimDrive sim(o);
  Estimator est(TestConfig("vi"), sim.calib);
  sim.Run(&est);
  double final_err = 0.0;
  const double rmse = sim.RelativePositionRmse(est.Trajectory(), &final_err);
  std::cout << "vi: rmse " << rmse << " m, final " << final_err << " m, keyframes " << est.Stats().keyframes
            << ", switches " << est.ModeSwitches().size() << ", gravity " << est.GravityInitialized() << "\n";
  for (const auto& s : est.ModeSwitches())
    std::cout << "  " << NsToSec(s.t_ns) << " " << EstimatorModeName(s.from) << " -> " << EstimatorModeName(s.to)
              << ": " << s.reason << "\n";
  EXPECT_TRUE(est.GravityInitialized());
  EXPECT_EQ(est.mode(), EstimatorMode::kVi);
  EXPECT_LT(rmse, 0.5);
}

TEST(Estimator, RgbdModeTracksGroundTruth) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  SimDrive sim(o);
  Estimator est(TestConfig("rgbd"), sim.calib);
  sim.Run(&est);
  double final_err = 0.0;
  const double rmse = sim.RelativePositionRmse(est.Trajectory(), &final_err);
  std::cout << "rgbd: rmse " << rmse << " m, final " << final_err << " m, keyframes " << est.Stats().keyframes << "\n";
  EXPECT_EQ(est.mode(), EstimatorMode::kRgbd);
  EXPECT_LT(rmse, 1.0);
}

TEST(Estimator, ImuModeFromKnownStateStaysBounded) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  SimDrive sim(o);
  Estimator est(TestConfig("imu"), sim.calib);
  FullState s0 = sim.TrueState(0.0);
  est.SetInitialState(s0, true);
  sim.Run(&est);
  double final_err = 0.0;
  const double rmse = sim.RelativePositionRmse(est.Trajectory(), &final_err);
  std::cout << "imu: rmse " << rmse << " m, final " << final_err << " m, keyframes " << est.Stats().keyframes << "\n";
  EXPECT_EQ(est.mode(), EstimatorMode::kImu);
  EXPECT_LT(rmse, 2.0);
}

// Largest jump between consecutive trajectory points beyond what the true
// motion explains (the continuity requirement across switches).
double MaxJump(const SimDrive& sim, const std::vector<TrajectoryPoint>& traj) {
  double worst = 0.0;
  for (size_t i = 1; i < traj.size(); ++i) {
    const Eigen::Vector3d de = traj[i].T_W_B.translation() - traj[i - 1].T_W_B.translation();
    const Eigen::Vector3d dg = sim.traj.State(NsToSec(traj[i].t_ns)).p_W - sim.traj.State(NsToSec(traj[i - 1].t_ns)).p_W;
    worst = std::max(worst, std::abs(de.norm() - dg.norm()));
  }
  return worst;
}

bool HasSwitch(const Estimator& est, EstimatorMode from, EstimatorMode to, const std::string& reason_part) {
  for (const auto& s : est.ModeSwitches())
    if (s.from == from && s.to == to && s.reason.find(reason_part) != std::string::npos) return true;
  return false;
}

TEST(Estimator, CameraOutageSwitchesViToImuAndBack) {
  SimDriveOptions o;
  o.duration_s = 16.0;
  o.camera_off_s = 7.0;
  o.camera_on_s = 10.0;
  SimDrive sim(o);
  Estimator est(TestConfig("auto"), sim.calib);
  std::vector<ModeSwitch> seen;
  est.SetModeCallback([&](const ModeSwitch& s) { seen.push_back(s); });
  sim.Run(&est);
  for (const auto& s : est.ModeSwitches())
    std::cout << "  " << NsToSec(s.t_ns) << " " << EstimatorModeName(s.from) << " -> " << EstimatorModeName(s.to)
              << ": " << s.reason << "\n";
  EXPECT_EQ(seen.size(), est.ModeSwitches().size());
  EXPECT_TRUE(HasSwitch(est, EstimatorMode::kVi, EstimatorMode::kImu, "camera"));
  EXPECT_TRUE(HasSwitch(est, EstimatorMode::kImu, EstimatorMode::kVi, "camera"));
  // The switch to imu happens within the camera timeout of the outage (+ one frame).
  for (const auto& s : est.ModeSwitches()) {
    if (s.from == EstimatorMode::kVi && s.to == EstimatorMode::kImu) {
      EXPECT_GE(NsToSec(s.t_ns), 7.0);
      EXPECT_LE(NsToSec(s.t_ns), 7.0 + 0.5 + 0.11);
    }
  }
  EXPECT_EQ(est.mode(), EstimatorMode::kVi);
  const auto traj = est.Trajectory();
  const double jump = MaxJump(sim, traj);
  const double rmse = sim.RelativePositionRmse(traj);
  std::cout << "camera outage: rmse " << rmse << " m, max jump " << jump << " m\n";
  EXPECT_LT(jump, 0.3);
  EXPECT_LT(rmse, 1.0);
}

// Three frames with 10 features (health.min_tracked_features is 15): with an
// IMU the estimator leans on it (vi -> imu and back); with the camera alone,
// rgbd goes on with those frames instead of stopping for the recovery hold.
TEST(Estimator, RgbdKeepsTheOnlySensorThroughAShortFeatureDip) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  o.dip_from_s = 5.0;
  o.dip_to_s = 5.3;
  o.dip_features = 10;
  SimDrive sim(o);
  auto run = [&](const std::string& mode, int min_alone, double* rmse) {
    Config c = TestConfig(mode);
    c.health.min_features_alone = min_alone;
    auto est = std::make_unique<Estimator>(c, sim.calib);
    sim.Run(est.get());
    *rmse = sim.RelativePositionRmse(est->Trajectory());
    for (const auto& s : est->ModeSwitches())
      std::cout << "  " << mode << " min_alone " << min_alone << ": " << NsToSec(s.t_ns) << " "
                << EstimatorModeName(s.from) << " -> " << EstimatorModeName(s.to) << ": " << s.reason << "\n";
    std::cout << mode << " min_alone " << min_alone << ": rmse " << *rmse << " m\n";
    return est;
  };
  double rmse = 0.0, rmse_old = 0.0, rmse_vi = 0.0;
  auto est = run("rgbd", 8, &rmse);
  ASSERT_EQ(est->ModeSwitches().size(), 1u);  // the start only
  EXPECT_EQ(est->mode(), EstimatorMode::kRgbd);
  EXPECT_LT(rmse, 1.0);
  // Control: requiring 15 features when alone stops rgbd at the dip.
  auto old = run("rgbd", 15, &rmse_old);
  EXPECT_TRUE(HasSwitch(*old, EstimatorMode::kRgbd, EstimatorMode::kNone, "features"));
  EXPECT_TRUE(HasSwitch(*old, EstimatorMode::kNone, EstimatorMode::kRgbd, "features are back"));
  // With the IMU, the dip still hands over to it.
  auto vi = run("auto", 8, &rmse_vi);
  EXPECT_TRUE(HasSwitch(*vi, EstimatorMode::kVi, EstimatorMode::kImu, "features"));
  EXPECT_EQ(vi->mode(), EstimatorMode::kVi);
}

TEST(Estimator, ImuOutageSwitchesViToRgbdAndBack) {
  SimDriveOptions o;
  o.duration_s = 16.0;
  o.imu_off_s = 7.0;
  o.imu_on_s = 10.0;
  SimDrive sim(o);
  Estimator est(TestConfig("auto"), sim.calib);
  sim.Run(&est);
  for (const auto& s : est.ModeSwitches())
    std::cout << "  " << NsToSec(s.t_ns) << " " << EstimatorModeName(s.from) << " -> " << EstimatorModeName(s.to)
              << ": " << s.reason << "\n";
  EXPECT_TRUE(HasSwitch(est, EstimatorMode::kVi, EstimatorMode::kRgbd, "imu"));
  EXPECT_TRUE(HasSwitch(est, EstimatorMode::kRgbd, EstimatorMode::kVi, "imu"));
  EXPECT_EQ(est.mode(), EstimatorMode::kVi);
  const auto traj = est.Trajectory();
  const double jump = MaxJump(sim, traj);
  const double rmse = sim.RelativePositionRmse(traj);
  std::cout << "imu outage: rmse " << rmse << " m, max jump " << jump << " m\n";
  EXPECT_LT(jump, 0.3);
  EXPECT_LT(rmse, 1.0);
}

TEST(Estimator, FacadeApi) {
  EXPECT_THROW(
      {
        Config bad;
        bad.window.size = 1;
        Estimator e(bad, Calibration());
      },
      ConfigError);
  SimDriveOptions o;
  o.duration_s = 4.0;
  SimDrive sim(o);
  Estimator est(TestConfig("vi"), sim.calib);
  EXPECT_FALSE(est.Latest().valid);
  int keyframes = 0;
  long last_id = -1;
  est.SetKeyframeCallback([&](const KeyframeInfo& k) {
    ++keyframes;
    EXPECT_GT(k.id, last_id);
    last_id = k.id;
  });
  sim.Run(&est);
  EXPECT_EQ(keyframes, est.Stats().keyframes);
  EXPECT_GT(keyframes, 10);
  const EstimatorState latest = est.Latest();
  ASSERT_TRUE(latest.valid);
  EXPECT_EQ(latest.mode, est.mode());
  EXPECT_LT((latest.state.nav.p_W - est.Trajectory().back().T_W_B.translation()).norm(), 1e-9);
  const WindowSnapshot w = est.Window();
  EXPECT_EQ(static_cast<int>(w.keyframes.size()), Config().window.size);
  EXPECT_TRUE(w.has_marginalization_prior);
  EXPECT_GT(w.num_reprojection_residuals, 100);
  EXPECT_LE(w.num_landmarks, Config().window.max_landmarks);
  Eigen::Matrix<double, 15, 15> cov;
  ASSERT_TRUE(est.LatestCovariance(&cov));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 15, 15>> es(cov);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  // Position sigma of the newest keyframe: centimetres to decimetres.
  EXPECT_LT(std::sqrt(cov(3, 3)), 1.0);
  // window.keep_history is off by default: the window and the newest
  // marginalised keyframe are held (tests/reliability/bounded_history_test.cc).
  EXPECT_EQ(est.KeyframeHistory().size(), static_cast<size_t>(Config().window.size) + 1);
  // Out-of-order IMU is bad input.
  ImuSample late;
  late.t_ns = 0;
  EXPECT_THROW(est.AddImu(late), InputError);
}

}  // namespace
}  // namespace avslam
