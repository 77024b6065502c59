// The SLAM pipeline on a simulated room: two laps with drifting odometry;
// the optimised trajectory must be close to the truth and far better than
// odometry, with loops found.
#include <gtest/gtest.h>

#include <random>

#include "avslam/core/lie.h"
#include "avslam/core/se2.h"
#include "avslam/estimator/laser_slam2d.h"
#include "avslam/tools/carmen_log.h"
#include "avslam/tools/laser2d_output.h"
#include "laser2d/sim_room.h"
#include "support/data.h"

namespace avslam {
namespace {

TEST(LaserSlam2D, TwoLapsInSimulatedRoom) {
  std::mt19937 rng(8);
  // Truth: a 6 x 3 m rectangle around the room centre, 5 cm steps, twice.
  std::vector<Eigen::Vector3d> truth;
  const std::vector<Eigen::Vector2d> corners = {{-3, -1.8}, {3.5, -1.8}, {3.5, 1.8}, {-3, 1.8}};
  for (int lap = 0; lap < 2; ++lap)
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d a = corners[c], b = corners[(c + 1) % 4];
      const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
      const int steps = static_cast<int>((b - a).norm() / 0.08);
      for (int k = 0; k < steps; ++k) truth.push_back(Eigen::Vector3d(a.x() + (b.x() - a.x()) * k / steps,
                                                                      a.y() + (b.y() - a.y()) * k / steps, heading));
    }
  // Odometry: true increments with a 2 % scale error, a yaw bias and noise.
  std::normal_distribution<double> n(0, 1);
  std::vector<LaserScan2D> scans;
  Eigen::Vector3d odom = truth[0];
  for (size_t k = 0; k < truth.size(); ++k) {
    if (k > 0) {
      Eigen::Vector3d d = BetweenSE2(truth[k - 1], truth[k]);
      d.head<2>() *= 1.02;
      d[2] += 0.004 + 0.002 * n(rng);
      odom = ComposeSE2(odom, d);
    }
    LaserScan2D s;
    s.t_s = 0.2 * static_cast<double>(k);
    s.T_O_R = odom;
    s.points_R = test::SimulateRoomScan(truth[k], &rng, 0.01);
    scans.push_back(s);
  }
  const LaserSlam2DResult r = RunLaserSlam2D(scans, LaserSlam2DOptions());
  ASSERT_EQ(r.T_W_R.size(), truth.size());
  EXPECT_GT(r.loops_accepted, 0);
  EXPECT_GT(r.matches_accepted, static_cast<int>(truth.size()) * 9 / 10);
  // Relations between every 10th pose and the pose 40 steps later, plus
  // lap-to-lap relations (same place, one lap apart).
  std::vector<Relation2D> rel;
  const size_t lap = truth.size() / 2;
  for (size_t k = 0; k + 40 < truth.size(); k += 10)
    rel.push_back({scans[k].t_s, scans[k + 40].t_s, BetweenSE2(truth[k], truth[k + 40])});
  for (size_t k = 0; k + lap < truth.size(); k += 10)
    rel.push_back({scans[k].t_s, scans[k + lap].t_s, BetweenSE2(truth[k], truth[k + lap])});
  const RelationErrors slam = EvaluateRelations(r.t_s, r.T_W_R, rel);
  const RelationErrors odo = EvaluateRelations(r.t_s, r.T_W_R_odometry, rel);
  EXPECT_EQ(slam.missing, 0);
  EXPECT_LT(slam.trans_mean, 0.03);
  EXPECT_LT(slam.rot_mean_deg, 0.5);
  EXPECT_GT(odo.trans_mean, 5 * slam.trans_mean);
}

// Odometry that freezes for 4 scans and then jumps by the whole missed
// motion (as the MIT CSAIL log does four times), in a corridor whose walls
// repeat every metre. Through the frozen scans the tracking follows the
// scans; composing the 1 m catch-up step onto the last tracked pose would
// predict 0.8 m too far, and the ICP would lock onto the next repeat of the
// walls. Predicting from the last scan with moving odometry does not.
TEST(LaserSlam2D, OdometryDropoutsInARepetitiveCorridor) {
  std::mt19937 rng(3);
  // Corridor 2 m wide along x, open ahead; on both walls a 0.1 m deep,
  // 0.2 m wide pilaster every metre.
  std::vector<test::WallSegment2D> walls = {{{-2, -1}, {40, -1}}, {{-2, 1}, {40, 1}}, {{-2, -1}, {-2, 1}}};
  for (int i = 0; i < 40; ++i)
    for (double side : {-1.0, 1.0}) {
      const double x = i, y = side * 0.9;
      walls.push_back({{x, side}, {x, y}});
      walls.push_back({{x, y}, {x + 0.2, y}});
      walls.push_back({{x + 0.2, y}, {x + 0.2, side}});
    }
  // 0.2 m per scan along the corridor; the odometry holds its pose for the
  // scans in the dropouts and then reports the true pose again.
  const int n = 150;
  const std::vector<int> dropouts = {40, 80, 120};
  std::vector<LaserScan2D> scans;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d truth(0.2 * k, 0.0, 0.0);
    int odom_k = k;
    for (int d : dropouts)
      if (k >= d && k < d + 4) odom_k = d - 1;
    LaserScan2D s;
    s.t_s = 0.2 * k;
    s.T_O_R = Eigen::Vector3d(0.2 * odom_k, 0.0, 0.0);
    s.points_R = test::SimulateScan(walls, truth, &rng, 0.01, 181, -M_PI / 2);
    scans.push_back(s);
  }
  const std::vector<Relation2D> rel = {{scans[0].t_s, scans[n - 1].t_s, Eigen::Vector3d(0.2 * (n - 1), 0, 0)}};
  const LaserSlam2DResult r = RunLaserSlam2D(scans, LaserSlam2DOptions());
  EXPECT_LT(EvaluateRelations(r.t_s, r.T_W_R, rel).trans_mean, 0.1);
  LaserSlam2DOptions off;
  off.tracking_bridge_odometry_dropouts = false;
  const LaserSlam2DResult r0 = RunLaserSlam2D(scans, off);
  EXPECT_GT(EvaluateRelations(r0.t_s, r0.T_W_R, rel).trans_mean, 1.0);  // about 1 m per dropout
}

std::vector<Eigen::Vector2d> Segment(Eigen::Vector2d a, Eigen::Vector2d b, double step) {
  std::vector<Eigen::Vector2d> p;
  const int n = static_cast<int>((b - a).norm() / step);
  for (int i = 0; i <= n; ++i) p.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return p;
}

TEST(TranslationConstraint2D, CorridorRoomAndLShape) {
  // Two parallel walls: every normal is along y, a shift along x is free.
  auto corridor = Segment({-5, -1}, {5, -1}, 0.05);
  const auto other = Segment({-5, 1}, {5, 1}, 0.05);
  corridor.insert(corridor.end(), other.begin(), other.end());
  EXPECT_LT(TranslationConstraint2D(corridor, 0.25), 1e-6);
  // A square room: as many normals along x as along y.
  std::vector<Eigen::Vector2d> room;
  const std::vector<Eigen::Vector2d> c = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  for (int i = 0; i < 4; ++i) {
    const auto s = Segment(c[i], c[(i + 1) % 4], 0.05);
    room.insert(room.end(), s.begin(), s.end());
  }
  EXPECT_GT(TranslationConstraint2D(room, 0.25), 0.95);
  // An L of a 4 m and a 1 m wall: normals in the ratio of the lengths,
  // 1 : 4, up to the few points at the corner whose neighbours turn.
  auto ell = Segment({0, 0}, {4, 0}, 0.05);
  const auto leg = Segment({0, 0.05}, {0, 1}, 0.05);
  ell.insert(ell.end(), leg.begin(), leg.end());
  EXPECT_NEAR(TranslationConstraint2D(ell, 0.25), 0.25, 0.03);
}

// Without the odometry-dropout bridge, the end of the MIT CSAIL log returns
// to its start about 30 m away from where the scan-matching chain puts it:
// only the global search finds that loop (the proximity search looks 4 m
// around). Before it the relation error was 1.72 +- 6.88 m
// (docs/laser2d.md). With the bridge the drift stays within 4 m.
TEST(LaserSlam2DReal, CsailEndToStartClosureFoundByTheGlobalSearch) {
  AVSLAM_REQUIRE_DATA(log_path, "laser2d/radish/mit-csail.clf.bz2");
  AVSLAM_REQUIRE_DATA(rel_path, "laser2d/radish/mit-csail.relations");
  const auto scans = ScansFromCarmen(ReadCarmenLog(log_path));
  LaserSlam2DOptions o;
  o.tracking_bridge_odometry_dropouts = false;
  const LaserSlam2DResult r = RunLaserSlam2D(scans, o);
  EXPECT_GE(r.global_loops_accepted, 3);
  const RelationErrors e = EvaluateRelations(r.t_s, r.T_W_R, ReadRelations(rel_path));
  EXPECT_EQ(e.missing, 0);
  EXPECT_LT(e.trans_mean, 0.06);
  LaserSlam2DOptions off = o;
  off.global_loops = false;
  off.final_loop_passes = 0;  // the final passes cannot reach a loop 30 m off either
  const LaserSlam2DResult r0 = RunLaserSlam2D(scans, off);
  EXPECT_EQ(r0.global_loops_accepted, 0);
  EXPECT_GT(EvaluateRelations(r0.t_s, r0.T_W_R, ReadRelations(rel_path)).trans_mean, 1.0);
}

// The MIT CSAIL log with its odometry dropouts bridged (default options):
// 0.0398 +- 0.0864 m before the bridge, below Cartographer's published
// 0.0319 m with it (docs/laser2d.md).
TEST(LaserSlam2DReal, CsailWithOdometryDropoutsBridged) {
  AVSLAM_REQUIRE_DATA(log_path, "laser2d/radish/mit-csail.clf.bz2");
  AVSLAM_REQUIRE_DATA(rel_path, "laser2d/radish/mit-csail.relations");
  const auto scans = ScansFromCarmen(ReadCarmenLog(log_path));
  const LaserSlam2DResult r = RunLaserSlam2D(scans, LaserSlam2DOptions());
  const RelationErrors e = EvaluateRelations(r.t_s, r.T_W_R, ReadRelations(rel_path));
  EXPECT_EQ(e.missing, 0);
  EXPECT_LT(e.trans_mean, 0.032);
}

// ACES has long self-similar corridors: tight ICP fits 30-48 m away from the
// estimate, some of them agreeing with each other. The degeneracy test must
// turn every one of them down, leaving the result of the proximity loops.
TEST(LaserSlam2DReal, AcesCorridorFitsAreNotTakenForLoops) {
  AVSLAM_REQUIRE_DATA(log_path, "laser2d/radish/aces.clf.bz2");
  AVSLAM_REQUIRE_DATA(rel_path, "laser2d/radish/aces.relations");
  const auto scans = ScansFromCarmen(ReadCarmenLog(log_path));
  const LaserSlam2DResult r = RunLaserSlam2D(scans, LaserSlam2DOptions());
  EXPECT_EQ(r.global_loops_accepted, 0);
  EXPECT_GT(r.global_degenerate, 0);  // the corridor fits were there, and refused
  const RelationErrors e = EvaluateRelations(r.t_s, r.T_W_R, ReadRelations(rel_path));
  EXPECT_LT(e.trans_mean, 0.06);
}

}  // namespace
}  // namespace avslam
