// Evaluation: hand-computed devkit cases, Umeyama, ATE/RPE, real poses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avslam/core/lie.h"
#include "avslam/tools/dataset.h"
#include "avslam/tools/eval.h"
#include "support/data.h"

namespace avslam {
namespace {

// Straight drive along the camera's z axis, `step` metres per frame.
std::vector<Eigen::Isometry3d> StraightLine(int frames, double step) {
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < frames; ++i)
    out.push_back(MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, step * i)));
  return out;
}

// A wiggly 3-D trajectory with turns.
std::vector<Eigen::Isometry3d> Wiggle(int frames) {
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < frames; ++i) {
    const double s = 0.02 * i;
    out.push_back(MakePose(RotationFromRpy(0.05 * std::sin(s), 0.03 * std::cos(2 * s), 0.8 * std::sin(0.5 * s)),
                           Eigen::Vector3d(60 * std::sin(0.5 * s), 10 * std::sin(s), 1.1 * i)));
  }
  return out;
}

TEST(Eval, IdentityGivesZero) {
  const auto gt = Wiggle(2000);
  const auto k = KittiDevkitErrors(gt, gt);
  EXPECT_GT(k.count, 100u);
  EXPECT_LT(k.t_err_pct, 1e-9);
  EXPECT_LT(k.r_err_deg_per_100m, 1e-4);  // acos near 1 limits this to ~sqrt(eps)
  const auto ate = ComputeAte(gt, gt, Alignment::kSE3);
  EXPECT_LT(ate.translation_m.rmse, 1e-9);
  const auto rpe = ComputeRpe(gt, gt, 1);
  EXPECT_LT(rpe.translation_m.max, 1e-9);
}

TEST(Eval, OnePercentScaleOnStraightLine) {
  const auto gt = StraightLine(10001, 0.1);  // 1000 m
  std::vector<Eigen::Isometry3d> est;
  for (const auto& T : gt) est.push_back(MakePose(T.linear(), 1.01 * T.translation()));
  const auto k = KittiDevkitErrors(gt, est);
  // A segment of nominal length L ends at the first frame beyond L, so it spans
  // L + 0.1 m (L + 0.2 m where float path distances drift, as in the devkit):
  // t_err = 1 % * span / L,
  // 1.00 % to two decimals.
  EXPECT_NEAR(k.t_err_pct, 1.00, 0.001);
  EXPECT_EQ(std::round(k.t_err_pct * 100) / 100, 1.00);
  EXPECT_NEAR(k.r_err_deg_per_100m, 0.0, 1e-4);
  ASSERT_EQ(k.per_length.size(), 8u);
  for (const auto& l : k.per_length) {
    EXPECT_GE(l.t_err_pct, 1.0 - 1e-9) << l.length_m;
    EXPECT_LE(l.t_err_pct, 1.0 * (l.length_m + 0.2) / l.length_m) << l.length_m;  // float drift: one extra frame at most
    // Starts every 10th frame whose segment fits in the 1000 m path.
    EXPECT_EQ(l.segments, static_cast<size_t>(std::ceil((10001 - (l.length_m * 10 + 1)) / 10.0))) << l.length_m;
  }
  // Sim(3) ATE removes the scale exactly; SE(3) ATE does not.
  EXPECT_LT(ComputeAte(gt, est, Alignment::kSim3).translation_m.max, 1e-9);
  EXPECT_NEAR(ComputeAte(gt, est, Alignment::kSim3).transform.scale, 1 / 1.01, 1e-12);
  EXPECT_GT(ComputeAte(gt, est, Alignment::kSE3).translation_m.rmse, 2.0);
}

TEST(Eval, HeadingDriftGivesHandComputedRotationError) {
  // Positions exact, frame k yawed by k * delta about the camera's y axis:
  // the segment from f to l has a rotation error (l - f) * delta exactly.
  const double delta = 1e-4;
  const auto gt = StraightLine(2001, 1.0);
  std::vector<Eigen::Isometry3d> est;
  for (int i = 0; i < 2001; ++i) est.push_back(MakePose(ExpSO3(Eigen::Vector3d(0, delta * i, 0)), gt[i].translation()));
  const auto k = KittiDevkitErrors(gt, est);
  // Segment of length L ends at l = f + L + 1 (first distance strictly beyond L).
  for (const auto& l : k.per_length) {
    const double expected = (l.length_m + 1) * delta / l.length_m * 180.0 / M_PI * 100.0;
    EXPECT_NEAR(l.r_err_deg_per_100m, expected, 1e-6) << l.length_m;
  }
}

TEST(Eval, UmeyamaRecoversKnownSim3) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  Similarity3 truth;
  truth.scale = 2.5;
  truth.R = ExpSO3(Eigen::Vector3d(0.3, -1.2, 2.0));
  truth.t = Eigen::Vector3d(10, -4, 7);
  std::vector<Eigen::Vector3d> src, dst, noisy;
  for (int i = 0; i < 200; ++i) {
    src.emplace_back(10 * g(rng), 10 * g(rng), 3 * g(rng));
    dst.push_back(truth.Apply(src.back()));
    noisy.push_back(dst.back() + 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  const Similarity3 est = UmeyamaAlignment(src, dst, true);
  EXPECT_NEAR(est.scale, truth.scale, 1e-12);
  EXPECT_LT(RotationAngle(est.R, truth.R), 1e-12);
  EXPECT_LT((est.t - truth.t).norm(), 1e-10);
  const Similarity3 est_noisy = UmeyamaAlignment(src, noisy, true);
  EXPECT_NEAR(est_noisy.scale, truth.scale, 1e-3);
  EXPECT_LT(RotationAngle(est_noisy.R, truth.R), 1e-3);
  // SE(3) on rigidly moved points recovers the rigid part with scale 1.
  std::vector<Eigen::Vector3d> rigid;
  for (const auto& p : src) rigid.push_back(truth.R * p + truth.t);
  const Similarity3 se3 = UmeyamaAlignment(src, rigid, false);
  EXPECT_EQ(se3.scale, 1.0);
  EXPECT_LT(RotationAngle(se3.R, truth.R), 1e-12);
  // Degenerate input.
  EXPECT_THROW(UmeyamaAlignment({src[0], src[0], src[0]}, {dst[0], dst[0], dst[0]}, true), NumericalError);
  EXPECT_THROW(UmeyamaAlignment({src[0], src[1]}, {dst[0], dst[1]}, false), NumericalError);
  // Collinear points: positions still align exactly.
  std::vector<Eigen::Vector3d> line, line_dst;
  for (int i = 0; i < 10; ++i) {
    line.emplace_back(0, 0, i);
    line_dst.push_back(truth.Apply(line.back()));
  }
  const Similarity3 on_line = UmeyamaAlignment(line, line_dst, true);
  EXPECT_NEAR(on_line.scale, truth.scale, 1e-12);
  for (size_t i = 0; i < line.size(); ++i) EXPECT_LT((on_line.Apply(line[i]) - line_dst[i]).norm(), 1e-9);
  EXPECT_THROW(UmeyamaAlignment({src[0], src[1], src[2]}, {dst[0]}, false), InputError);
}

TEST(Eval, AteUnderKnownSim3IsZeroAndStatsAreRight) {
  const auto gt = Wiggle(500);
  Similarity3 S;
  S.scale = 0.5;
  S.R = ExpSO3(Eigen::Vector3d(0.1, 0.2, -0.7));
  S.t = Eigen::Vector3d(3, 2, 1);
  std::vector<Eigen::Isometry3d> est;
  for (const auto& T : gt) est.push_back(MakePose(S.R * T.linear(), S.Apply(T.translation())));
  const auto ate = ComputeAte(gt, est, Alignment::kSim3);
  EXPECT_LT(ate.translation_m.max, 1e-8);
  EXPECT_LT(ate.rotation_deg.max, 1e-6);
  EXPECT_NEAR(ate.transform.scale, 2.0, 1e-10);
  // Stats of a known set.
  const ErrorStats s = ComputeErrorStats({3, 4, 0, 5});
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(50.0 / 4));
  EXPECT_DOUBLE_EQ(s.median, 3.5);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
}

TEST(Eval, RpeOfConstantStepError) {
  const auto gt = StraightLine(101, 1.0);
  std::vector<Eigen::Isometry3d> est;
  for (int i = 0; i < 101; ++i) est.push_back(MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.02 * i, 0, i)));
  const auto rpe = ComputeRpe(gt, est, 1);
  EXPECT_EQ(rpe.translation_m.count, 100u);
  EXPECT_NEAR(rpe.translation_m.rmse, 0.02, 1e-12);
  EXPECT_NEAR(ComputeRpe(gt, est, 5).translation_m.mean, 0.10, 1e-12);
}

TEST(Eval, AssociateByTime) {
  std::vector<StampedPose> gt, est;
  for (int i = 0; i < 100; ++i) {
    StampedPose p;
    p.t_ns = 1000000000LL + i * 5000000LL;  // 200 Hz
    gt.push_back(p);
  }
  for (int i = 0; i < 20; ++i) {
    StampedPose p;
    p.t_ns = 1000000000LL + i * 25000000LL + 1000000LL;  // 40 Hz, 1 ms late
    est.push_back(p);
  }
  StampedPose late;
  late.t_ns = 9000000000LL;
  est.push_back(late);
  const auto m = AssociateByTime(gt, est, 2000000);
  EXPECT_EQ(m.gt.size(), 20u);
  EXPECT_EQ(m.unmatched_est, 1u);
  EXPECT_EQ(m.t_ns[3], 1000000000LL + 3 * 25000000LL);
}

TEST(Eval, MismatchedCountsRejected) {
  const auto gt = StraightLine(10, 1.0);
  EXPECT_THROW(KittiDevkitErrors(gt, StraightLine(9, 1.0)), InputError);
}

TEST(Eval, OxtsPosesAgainstKittiGroundTruth) {
  AVSLAM_REQUIRE_DATA(data, "");
  AVSLAM_REQUIRE_DATA(poses, "kitti_odometry/poses/07.txt");
  const Recording rec = LoadKittiSequence(data, "07");
  EXPECT_EQ(rec.imu_sample_model, "instant");
  std::vector<NavState> nav;
  for (const auto& s : rec.gt_states) nav.push_back(s.nav);
  MatchedTrajectories m;
  m.gt = ReadKittiPoses(poses);
  m.est = CameraPosesFromStates(nav, rec.calib.T_B_C);
  const EvalReport r = EvaluateTrajectories(m);
  std::printf("%s", FormatEvalReport(r).c_str());
  EXPECT_NEAR(r.gt_length_m, 694.7, 1.0);  // sequence 07 is about 695 m
  EXPECT_EQ(r.kitti.count, 317u);
  // The two ground truths agree to a fraction of a percent over the whole drive.
  EXPECT_LT(r.kitti.t_err_pct, 0.5);
  EXPECT_LT(r.kitti.r_err_deg_per_100m, 0.1);
  EXPECT_LT(r.ate.translation_m.rmse, 0.5);
  // A 1 % scaled copy of the real ground truth: each segment's error is 1 % of
  // its chord |p_l - p_f| over its nominal length, and segment ends follow the
  // devkit's rule (first frame whose path distance exceeds the length).
  std::vector<Eigen::Isometry3d> scaled;
  for (const auto& T : m.gt) scaled.push_back(MakePose(T.linear(), 1.01 * T.translation()));
  const auto k = KittiDevkitErrors(m.gt, scaled);
  ASSERT_EQ(k.count, 317u);
  std::vector<double> dist(m.gt.size(), 0.0);
  for (size_t i = 1; i < m.gt.size(); ++i) dist[i] = dist[i - 1] + (m.gt[i].translation() - m.gt[i - 1].translation()).norm();
  for (const auto& s : k.segments) {
    const auto f = static_cast<size_t>(s.first_frame), l = static_cast<size_t>(s.last_frame);
    EXPECT_EQ(f % 10, 0u);
    EXPECT_GT(dist[l] - dist[f], s.length_m - 1e-3);
    EXPECT_LE(dist[l - 1] - dist[f], s.length_m + 1e-3);
    const double chord = (m.gt[l].translation() - m.gt[f].translation()).norm();
    EXPECT_NEAR(s.t_err_per_m, 0.01 * chord / s.length_m, 1e-9);
  }
  EXPECT_GT(k.t_err_pct, 0.5);   // chords of a curvy drive are shorter than the path
  EXPECT_LT(k.t_err_pct, 1.01);
  const auto j = EvalReportToJson(r);
  EXPECT_EQ(j["kitti"]["segments"].get<size_t>(), r.kitti.count);
  EXPECT_EQ(j["ate"]["alignment"].get<std::string>(), "SE(3)");
}

}  // namespace
}  // namespace avslam
