// `imu` mode against ground truth: a 10 Hz IMU (KITTI's synced OXTS rate)
// keeps the mode from the first sample on, and a nearly noise-free IMU with
// the non-holonomic factors (mounting estimated) reproduces the trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "avslam/core/lie.h"
#include "avslam/estimator/estimator.h"
#include "estimator/estimator_sim.h"

namespace avslam {
namespace {

using test::SimDrive;
using test::SimDriveOptions;

Config ImuConfig() {
  Config c;
  c.mode = "imu";
  c.solver.max_time_s = 10.0;  // iteration-limited: deterministic on a loaded machine
  // The test trajectory climbs while pitching independently (body-frame
  // vertical velocity up to ~0.5 m/s, which a car's would not have): the
  // vertical term is effectively off, the lateral one on.
  c.noise.nonholonomic_vertical_sigma = 10.0;
  return c;
}

// Densities and random walks at 1e-3 of the defaults.
void NearlyNoiseFree(ImuNoise* n) {
  n->gyro_noise_density *= 1e-3;
  n->accel_noise_density *= 1e-3;
  n->gyro_random_walk *= 1e-3;
  n->accel_random_walk *= 1e-3;
}
void NearlyNoiseFree(SimDriveOptions* o) { NearlyNoiseFree(&o->imu_noise); }

// The first interval of a 10 Hz stream (0.1 s) used to exceed the IMU
// timeout before the period was known: imu -> none -> imu in the first
// second, restarting from a stale state.
TEST(ImuMode, TenHertzImuKeepsTheModeFromTheStart) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  o.imu_rate_hz = 1.0 / 0.1036;  // KITTI synced OXTS: one packet per 0.1036 s camera trigger
  SimDrive sim(o);
  Config c = ImuConfig();
  Estimator est(c, sim.calib);
  est.SetInitialState(sim.TrueState(0.0), true);
  sim.Run(&est);
  ASSERT_EQ(est.ModeSwitches().size(), 1u);
  EXPECT_EQ(est.ModeSwitches().front().to, EstimatorMode::kImu);
  double final_err = 0.0;
  const double rmse = sim.RelativePositionRmse(est.Trajectory(), &final_err);
  std::cout << "imu 10 Hz: rmse " << rmse << " m, final " << final_err << " m over 10 s\n";
  // Measured 0.21 m (0.49 m while frames between samples kept the
  // keyframe's pose: held 10 Hz samples off the frame times); a stale
  // restart after a second at ~10 m/s costs metres.
  EXPECT_LT(rmse, 1.0);
}

// Nearly noise-free IMU (densities 1e-3 of the defaults, true bias known,
// the estimator told that noise): the non-holonomic factors (mounting
// estimated) must not pull the window off what plain IMU links give. (The
// fixed factors of the previous round drifted 80x more than integration on
// KITTI 04 with an ideal IMU.) Told the config's MEMS-grade noise instead,
// a converged window lets the biases absorb the integration's model error
// (0.27 m rms over 10 s); the earlier 0.1 m came from a trust region too
// small for the biases to move (solver.initial_trust_region_radius 1e4).
double NoiseFreeRmse(bool nonholonomic, double* final_err) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  NearlyNoiseFree(&o);
  SimDrive sim(o);
  Config c = ImuConfig();
  c.noise.imu = o.imu_noise;  // told the IMU's noise
  if (!nonholonomic) c.noise.nonholonomic_lateral_sigma = 1e4;  // weightless
  Estimator est(c, sim.calib);
  est.SetInitialState(sim.TrueState(0.0), true);
  sim.Run(&est);
  EXPECT_EQ(est.mode(), EstimatorMode::kImu);
  return sim.RelativePositionRmse(est.Trajectory(), final_err);
}

TEST(ImuMode, NoiseFreeImuWithNonHolonomicStaysOnIntegration) {
  double final_nh = 0.0, final_plain = 0.0;
  const double nh = NoiseFreeRmse(true, &final_nh), plain = NoiseFreeRmse(false, &final_plain);
  std::cout << "imu noise-free: rmse " << nh << " m (final " << final_nh << ") with non-holonomic, " << plain
            << " m (final " << final_plain << ") without\n";
  // Measured 4.1e-4 m both, over ~100 m.
  EXPECT_LT(plain, 0.01);
  EXPECT_LT(nh, 1.5 * plain);
  EXPECT_LT(final_nh, 1.5 * final_plain);
}

// The test trajectory's body-frame vertical velocity reaches ~0.5 m/s (it
// climbs while pitching independently), where a car's is ~0: a tight
// vertical non-holonomic row then pulls the estimate off the IMU. The gate
// (noise.nonholonomic_vertical_gate) leaves the row out at the keyframes
// whose predicted vertical speed exceeds it.
TEST(ImuMode, VerticalGateDropsTheRowWhereTheMotionViolatesIt) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  NearlyNoiseFree(&o);
  SimDrive sim(o);
  auto run = [&](double gate, long* gated, double* final_err) {
    Config c = ImuConfig();
    c.noise.nonholonomic_vertical_sigma = 0.05;
    c.noise.nonholonomic_vertical_gate = gate;
    Estimator est(c, sim.calib);
    est.SetInitialState(sim.TrueState(0.0), true);
    sim.Run(&est);
    EXPECT_EQ(est.mode(), EstimatorMode::kImu);
    *gated = est.Stats().nonholonomic_vertical_gated;
    return sim.RelativePositionRmse(est.Trajectory(), final_err);
  };
  long gated_off = 0, gated_on = 0;
  double final_off = 0.0, final_on = 0.0;
  const double off = run(0.0, &gated_off, &final_off), on = run(0.1, &gated_on, &final_on);
  std::cout << "vertical row sigma 0.05 m/s: rmse " << off << " m (final " << final_off << ") ungated, " << on
            << " m (final " << final_on << ") gated at 0.1 m/s, " << gated_on << " keyframes gated\n";
  EXPECT_EQ(gated_off, 0);
  EXPECT_GT(gated_on, 0);
  EXPECT_LT(on, 0.5 * off);
}

// A 10 Hz IMU at rest, started with a forward velocity 0.15 m/s off (below zero_velocity_max_speed): only
// zero velocity can remove the error (the non-holonomic factors leave the
// forward axis free). The stationarity test looks at the last second of
// samples; a 0.1 s keyframe interval holds one sample at 10 Hz, and the test
// on the interval alone never fired.
TEST(ImuMode, TenHertzImuAtRestGetsZeroVelocity) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  o.imu_rate_hz = 10.0;
  SimDrive sim(o);
  sim.traj = test::TrajectorySim(test::TrajectorySim::Kind::kStatic);
  std::mt19937 rng(5);
  sim.imu = sim.traj.ImuSamples(0.0, o.duration_s + 0.05, o.imu_rate_hz, o.bias, &sim.opt.imu_noise, &rng);
  for (const bool zupt : {true, false}) {
    Config c = ImuConfig();
    if (!zupt) c.noise.stationary_gyro_threshold = 1e-9;  // never still
    Estimator est(c, sim.calib);
    FullState x0 = sim.TrueState(0.0);
    x0.nav.v_W += x0.nav.R_W_B * Eigen::Vector3d(0.15, 0.0, 0.0);
    est.SetInitialState(x0, true);
    sim.Run(&est);
    const EstimatorState s = est.Latest();
    ASSERT_TRUE(s.valid);
    const double drift = (s.state.nav.p_W - sim.TrueState(NsToSec(s.t_ns)).nav.p_W).norm();
    std::cout << "10 Hz at rest, zero velocity " << (zupt ? "on" : "off") << ": |v| " << s.state.nav.v_W.norm()
              << " m/s, drift " << drift << " m after 10 s\n";
    if (zupt) {
      // Measured 0.0016 m/s and 2 mm; off: 0.19 m/s and 1.6 m.
      EXPECT_LT(s.state.nav.v_W.norm(), 0.02);
      EXPECT_LT(drift, 0.5);
    } else {
      EXPECT_GT(drift, 1.0);  // the check above can fail
    }
  }
}

// A 10 Hz IMU whose stamps jitter against the camera's (KITTI's OXTS against
// the camera trigger): samples 4 ms before each trigger, every fifth 4 ms
// after it, so that the frame before it follows a keyframe (at the sample)
// and the next frame comes before any new sample. Each frame's pose is the
// open interval carried to the frame time, so every frame moves with the
// vehicle; such a frame used to keep the keyframe's pose (as the frame
// before it did), and the one after jumped twice as far.
TEST(ImuMode, FramesBetweenJitteredTenHertzSamplesMove) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  o.imu_rate_hz = 100.0;
  NearlyNoiseFree(&o);
  SimDrive sim(o);
  std::vector<ImuSample> jittered;
  int empty_intervals = 0;
  for (int k = 0; k < 100; ++k) {
    const TimeNs t = SecToNs(0.1 * k + (k % 5 == 0 ? 0.004 : -0.004));
    if (t < 0) continue;
    jittered.push_back(sim.traj.IdealImu(NsToSec(t), o.bias));
    jittered.back().t_ns = t;
    if (k % 5 == 0) ++empty_intervals;  // (0.1 (k - 1), 0.1 k] holds none
  }
  sim.imu = jittered;
  Config c = ImuConfig();
  c.noise.imu = o.imu_noise;
  Estimator est(c, sim.calib);
  est.SetInitialState(sim.TrueState(0.0), true);
  sim.Run(&est);
  const std::vector<TrajectoryPoint> traj = est.Trajectory();
  ASSERT_GT(traj.size(), 90u);
  double worst = 0.0;
  int checked = 0;
  for (size_t i = 1; i < traj.size(); ++i) {
    if (traj[i - 1].t_ns <= jittered.front().t_ns) continue;  // before the first sample
    const double step = (traj[i].T_W_B.translation() - traj[i - 1].T_W_B.translation()).norm();
    const double truth = (sim.traj.State(NsToSec(traj[i].t_ns)).p_W - sim.traj.State(NsToSec(traj[i - 1].t_ns)).p_W).norm();
    if (truth < 0.2) continue;
    worst = std::max(worst, std::abs(step - truth) / truth);
    ++checked;
  }
  std::cout << "jittered 10 Hz IMU: " << empty_intervals << " frames after a keyframe with no sample yet, worst frame step error "
            << 100.0 * worst << " % over " << checked << " steps\n";
  ASSERT_GT(checked, 80);
  // Measured 1.0 % (100 % before: a frame at the keyframe's pose).
  EXPECT_LT(worst, 0.2);
}

// Instantaneous samples (KITTI's OXTS, the simulator) at 10 Hz on a curving
// drive: integrating the linear interpolation between samples
// (noise.imu_sample_model = "instant") instead of holding each over the next
// interval removes the half-sample delay.
double InstantSamplesRmse(const std::string& model) {
  SimDriveOptions o;
  o.duration_s = 10.0;
  o.imu_rate_hz = 10.0;
  NearlyNoiseFree(&o);
  SimDrive sim(o);
  for (ImuSample& s : sim.imu) s = sim.traj.IdealImu(NsToSec(s.t_ns), o.bias);  // the value at t_k
  Config c = ImuConfig();
  c.noise.imu = o.imu_noise;  // told the IMU's noise
  c.noise.imu_sample_model = model;
  c.noise.nonholonomic_lateral_sigma = 1e4;  // plain IMU links
  Estimator est(c, sim.calib);
  est.SetInitialState(sim.TrueState(0.0), true);
  sim.Run(&est);
  return sim.RelativePositionRmse(est.Trajectory());
}

TEST(ImuMode, InstantSampleModelRemovesTheHalfSampleDelay) {
  const double held = InstantSamplesRmse("held"), instant = InstantSamplesRmse("instant");
  std::cout << "10 Hz instantaneous samples: rmse held " << held << " m, instant " << instant << " m over 10 s\n";
  // Measured 0.255 m held, 0.0014 m instant, the estimator told the
  // IMU's noise (with the config's MEMS noise and the old 1e4 trust
  // region: 0.173 and 0.093 m).
  EXPECT_LT(instant, 0.1 * held);
}

// A 1.6 s IMU gap in `imu` mode (KITTI filled 12 such gaps in the raw drives
// of odometry 00-10, most in turns) in the middle of a turn at 8 m/s on level
// ground, 10 Hz instantaneous samples without noise: the yaw rate rises as
// sin^2 to 0.5 rad/s and falls back over 3.5 s (a 50 deg corner), and the
// gap covers its peak. The
// bridge's yaw rate follows the cubic through the samples around the gap with
// the slopes on either side, and the frames that came during the gap are
// predicted again on it (before: held at the last sample, then standing).
struct LevelTurn {
  double v = 8.0, A = 0.5, t1 = 3.0, D = 3.5;
  double Omega(double t) const {
    if (t < t1 || t > t1 + D) return 0.0;
    const double s = std::sin(M_PI * (t - t1) / D);
    return A * s * s;
  }
  double Yaw(double t) const {
    const double u = std::clamp(t, t1, t1 + D) - t1;
    return A * (0.5 * u - D * std::sin(2.0 * M_PI * u / D) / (4.0 * M_PI));
  }
  Eigen::Vector3d Position(double t) const {  // midpoint rule, 1 ms steps
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    const int n = static_cast<int>(std::ceil(t / 1e-3));
    for (int i = 0; i < n; ++i) {
      const double yaw = Yaw((i + 0.5) * t / n);
      p += v * (t / n) * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    }
    return p;
  }
  Eigen::Isometry3d Pose(double t) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(Yaw(t), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Position(t);
    return T;
  }
  ImuSample Sample(double t, double gravity) const {
    ImuSample s;
    s.t_ns = SecToNs(t);
    s.gyro = Eigen::Vector3d(0.0, 0.0, Omega(t));
    s.accel = Eigen::Vector3d(0.0, v * Omega(t), gravity);  // centripetal, and the ground's push
    return s;
  }
  // The gap: samples at t_a and t_b, none between.
  static constexpr double t_a = 3.9, t_b = 5.5;
  static bool InGap(double t) { return t > t_a + 1e-6 && t < t_b - 1e-6; }
  // The line's heading error over the gap.
  double LineError() const { return 0.5 * (Omega(t_a) + Omega(t_b)) * (t_b - t_a) - (Yaw(t_b) - Yaw(t_a)); }
  // imu mode, instantaneous samples, told they are (nearly) exact.
  static Config EstimatorConfig() {
    Config c = ImuConfig();
    c.noise.imu_sample_model = "instant";
    NearlyNoiseFree(&c.noise.imu);
    return c;
  }
  FullState Start() const {
    FullState s0;
    s0.nav.v_W = Eigen::Vector3d(v, 0.0, 0.0);
    return s0;
  }
  // The last trajectory point at or before the gap and the first at or after it.
  static std::pair<const TrajectoryPoint*, const TrajectoryPoint*> AroundGap(const std::vector<TrajectoryPoint>& traj) {
    const TrajectoryPoint* before = nullptr;
    const TrajectoryPoint* after = nullptr;
    for (const TrajectoryPoint& p : traj) {
      const double t = NsToSec(p.t_ns);
      if (t <= t_a) before = &p;
      if (t >= t_b && !after) after = &p;
    }
    return {before, after};
  }
};

TEST(ImuMode, BridgedGapFollowsTheYawRatesCurve) {
  const LevelTurn turn;
  const double t_a = LevelTurn::t_a, t_b = LevelTurn::t_b;
  const Config c = LevelTurn::EstimatorConfig();
  Estimator est(c, Calibration());
  est.SetInitialState(turn.Start(), true);
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    if (!LevelTurn::InGap(t)) est.AddImu(turn.Sample(t, c.noise.gravity));
    est.MarkFrameTime(SecToNs(t + 0.05));
  }
  EXPECT_EQ(est.Stats().imu_gaps_bridged, 1);
  // The line's heading error over the gap, and the trajectory's.
  const double line = turn.LineError();
  const std::vector<TrajectoryPoint> traj = est.Trajectory();
  const auto [before, after] = LevelTurn::AroundGap(traj);
  ASSERT_TRUE(before && after);
  auto truth = [&](const TrajectoryPoint& p) { return turn.Pose(NsToSec(p.t_ns)); };
  const Eigen::Isometry3d G0 = truth(*before), E0 = before->T_W_B;
  const Eigen::Matrix3d dR =
      (G0.inverse() * truth(*after)).linear().transpose() * (E0.inverse() * after->T_W_B).linear();
  const double bridged = LogSO3(dR).norm();
  double worst_frame = 0.0;
  int in_gap = 0;
  for (const TrajectoryPoint& p : traj) {
    const double t = NsToSec(p.t_ns);
    if (t <= t_a || t > t_b + 0.1) continue;  // and the frame that came before the sample after the gap
    ++in_gap;
    const Eigen::Vector3d e = (E0.inverse() * p.T_W_B).translation(), g = (G0.inverse() * truth(p)).translation();
    worst_frame = std::max(worst_frame, (e - g).norm());
  }
  std::cout << "turn gap " << t_a << "-" << t_b << " s: heading error of the line " << line * 180.0 / M_PI
            << " deg, of the bridge " << bridged * 180.0 / M_PI << " deg; worst of " << in_gap
            << " frames in the gap " << worst_frame << " m\n";
  // Measured: the line 12.7 deg off, the bridge 1.7 deg. The frames: 1.5 m
  // (the accelerations follow the line, and no non-holonomic factor corrects
  // a prediction); held at the last sample they would stand ~10 m behind.
  ASSERT_GE(in_gap, 16);
  EXPECT_LT(bridged, 0.25 * std::abs(line));
  EXPECT_LT(worst_frame, 2.0);
}

// The sample after a bridged gap's end is invalid (NaN): the bridge goes in
// with the line's slope at the gap's end (the cubic keeps the slope before
// it), the invalid sample is rejected, and the run goes on in imu mode.
// Same turn and gap as BridgedGapFollowsTheYawRatesCurve.
TEST(ImuMode, InvalidSampleAfterABridgedGap) {
  const LevelTurn turn;
  const double t_b = LevelTurn::t_b;
  const Config c = LevelTurn::EstimatorConfig();
  Estimator est(c, Calibration());
  est.SetInitialState(turn.Start(), true);
  for (int k = 0; k <= 80; ++k) {
    const double t = 0.1 * k;
    if (LevelTurn::InGap(t)) continue;
    est.AddImu(turn.Sample(t, c.noise.gravity));
    if (std::abs(t - t_b) < 1e-6) {
      ImuSample bad = turn.Sample(t + 0.05, c.noise.gravity);
      bad.gyro.z() = std::numeric_limits<double>::quiet_NaN();
      est.AddImu(bad);
    }
    est.MarkFrameTime(SecToNs(t + 0.03));
  }
  EXPECT_EQ(est.Stats().imu_gaps_bridged, 1);
  EXPECT_EQ(est.Stats().imu_rejected, 1);
  EXPECT_EQ(est.mode(), EstimatorMode::kImu);
  ASSERT_TRUE(est.Latest().valid);
  EXPECT_GT(NsToSec(est.Latest().t_ns), 7.9);
  // The heading change over the gap (frame before it to the first after it).
  const double line = turn.LineError();
  const std::vector<TrajectoryPoint> traj = est.Trajectory();
  const auto [before, after] = LevelTurn::AroundGap(traj);
  ASSERT_TRUE(before && after);
  auto yaw = [](const TrajectoryPoint& p) { return RpyFromRotation(p.T_W_B.linear()).z(); };
  const double err = WrapAngle(yaw(*after) - yaw(*before)) -
                     (turn.Yaw(NsToSec(after->t_ns)) - turn.Yaw(NsToSec(before->t_ns)));
  std::cout << "invalid sample after the gap: heading error over the gap " << err * 180.0 / M_PI
            << " deg (the line " << line * 180.0 / M_PI << " deg)\n";
  // The cubic with the slope before the gap and the line's after it:
  // -7.55 deg computed, -7.4 measured (the line -12.7; both slopes -1.8, as
  // in BridgedGapFollowsTheYawRatesCurve, would mean the NaN sample's slope
  // was taken).
  EXPECT_LT(std::abs(err), 0.7 * std::abs(line));
  EXPECT_GT(std::abs(err), 0.3 * std::abs(line));
}

}  // namespace
}  // namespace avslam
