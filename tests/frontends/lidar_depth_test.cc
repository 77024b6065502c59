#include "avslam/frontends/lidar_depth.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "avslam/core/error.h"
#include "frontends/synthetic_scene.h"

namespace avslam {
namespace {

using test::Hit;
using test::Percentile;
using test::Scene;

struct Truth {
  int patch = -1;
  double depth = 0.0;
  bool edge = false;  // another surface (> 0.5 m away in depth) within the search radius
};

Truth TrueDepth(const Scene& sc, const PinholeCamera& cam, const Eigen::Isometry3d& T_W_C, double u, double v,
                double radius) {
  Truth t;
  const Hit h = sc.Cast(T_W_C.translation(), T_W_C.linear() * cam.Bearing({u, v}), 0);
  t.patch = h.patch;
  if (h.patch >= 0) t.depth = (T_W_C.inverse() * sc.PointOf(h, 0)).z();
  for (int a = 0; a < 16; ++a) {
    for (double rr : {0.5 * radius, radius}) {
      const double du = rr * std::cos(a * M_PI / 8), dv = rr * std::sin(a * M_PI / 8);
      const Hit g = sc.Cast(T_W_C.translation(), T_W_C.linear() * cam.Bearing({u + du, v + dv}), 0);
      if (g.patch != h.patch) {
        const double dg = g.patch < 0 ? 1e9 : (T_W_C.inverse() * sc.PointOf(g, 0)).z();
        if (std::abs(dg - t.depth) > 0.5) t.edge = true;
      }
    }
  }
  return t;
}

struct StreetRig {
  Scene scene = test::StreetScene();
  PinholeCamera cam;  // KITTI
  Eigen::Isometry3d T_C_L = test::KittiLikeT_C_L();
  Eigen::Isometry3d T_W_L = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.73));
  Eigen::Isometry3d T_W_C() const { return T_W_L * T_C_L.inverse(); }
  FeatureFrame Grid(int step) const {
    FeatureFrame f;
    std::uint64_t id = 0;
    for (int v = 12; v < cam.height - 12; v += step)
      for (int u = 12; u < cam.width - 12; u += step) {
        FeatureObservation o;
        o.id = id++;
        o.u = u + 0.37;
        o.v = v + 0.61;
        f.observations.push_back(o);
      }
    return f;
  }
};

TEST(LidarDepthOptions, ValidateNamesTheField) {
  LidarDepthOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.min_points = 2;
  const Status s = o.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("frontend.lidar_depth.min_points = 2"), std::string::npos) << s.message();
  EXPECT_THROW(LidarDepthAssociator(PinholeCamera(), Eigen::Isometry3d::Identity(), o), ConfigError);
  EXPECT_STREQ(DepthFailureName(DepthFailure::kDepthSpread), "depth_spread");
}

// The adaptive RANSAC count stops early on a street scan (most projected
// points are road) and finds the plane that all 200 hypotheses find.
TEST(LidarDepth, AdaptiveGroundRansacStopsEarlyWithTheSamePlane) {
  StreetRig s;
  const LidarScan scan = test::CastLidar(s.scene, s.T_W_L, 0, 1875, 0.02, 7);
  const FeatureFrame frame = s.Grid(9);
  auto plane = [&](double confidence, int* hypotheses) {
    LidarDepthOptions opt;
    opt.ground_ransac_confidence = confidence;
    LidarDepthAssociator assoc(s.cam, s.T_C_L, opt);
    assoc.Associate(frame, scan);
    EXPECT_TRUE(assoc.stats().ground_found);
    *hypotheses = assoc.stats().ground_hypotheses;
    return assoc.stats().ground_plane_C;
  };
  int n_full = 0, n_adaptive = 0;
  const Eigen::Vector4d full = plane(1.0, &n_full);
  const Eigen::Vector4d adaptive = plane(0.999, &n_adaptive);
  std::printf("[street] ground RANSAC: %d hypotheses (confidence 0.999) against %d\n", n_adaptive, n_full);
  EXPECT_EQ(n_full, LidarDepthOptions().ground_ransac_iterations);
  EXPECT_LT(n_adaptive, n_full / 2);
  EXPECT_GT(full.head<3>().dot(adaptive.head<3>()), std::cos(0.1 * M_PI / 180.0));
  EXPECT_NEAR(full(3), adaptive(3), 0.01);
}

TEST(LidarDepth, PlanarStreetDepthErrorsEdgesAndEmptySky) {
  StreetRig s;
  const LidarScan scan = test::CastLidar(s.scene, s.T_W_L, 0, 1875, 0.02, 7);
  std::printf("[street] scan of %zu points\n", scan.points.size());
  ASSERT_GT(scan.points.size(), 80000u);
  LidarDepthOptions opt;
  LidarDepthAssociator assoc(s.cam, s.T_C_L, opt);
  const FeatureFrame frame = s.Grid(9);
  const std::vector<DepthAssociation> res = assoc.Associate(frame, scan);
  ASSERT_EQ(res.size(), frame.observations.size());
  const DepthAssociationStats& st = assoc.stats();
  ASSERT_TRUE(st.ground_found);
  // The ground plane in C: normal = up of the Lidar, 1.73 + 0.08 m below the camera... (camera 8 cm below Lidar).
  const Eigen::Vector3d up_C = s.T_C_L.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(st.ground_plane_C.head<3>().dot(up_C), 0.9999);
  EXPECT_NEAR(st.ground_plane_C(3), 1.73 - 0.08, 0.02);

  std::vector<double> err, rel, err_ground, err_local, err_edge, z_score;
  int edge_given = 0, edge_bad = 0, edge_total = 0, sky = 0, sky_given = 0, unsupported_given = 0;
  int covered = 0, covered_given = 0;
  std::vector<int> reasons(16, 0);
  for (std::size_t i = 0; i < res.size(); ++i) {
    const FeatureObservation& o = frame.observations[i];
    const DepthAssociation& r = res[i];
    EXPECT_EQ(r.id, o.id);
    ++reasons[static_cast<std::size_t>(r.failure)];
    const Truth t = TrueDepth(s.scene, s.cam, s.T_W_C(), o.u, o.v, opt.search_radius_px);
    if (t.patch < 0) {
      ++sky;
      if (r.ok()) ++sky_given;
      continue;
    }
    // Above the Lidar's top beam (+2 deg) there are no points on the wall.
    const Eigen::Vector3d p_L = s.T_W_L.inverse() * (s.T_W_C() * (t.depth * s.cam.Bearing({o.u, o.v}) /
                                                                   s.cam.Bearing({o.u, o.v}).z()));
    const double elev = std::atan2(p_L.z(), p_L.head<2>().norm()) * 180.0 / M_PI;
    if (elev > 2.5) {
      if (r.ok()) ++unsupported_given;
      continue;
    }
    if (t.edge) {
      ++edge_total;
      if (r.ok()) {
        ++edge_given;
        err_edge.push_back(std::abs(r.depth_m - t.depth));
        if (std::abs(r.depth_m - t.depth) > 0.5) ++edge_bad;
      }
      continue;
    }
    if (elev > 1.5 || elev < -24) continue;  // rim of the beam pattern
    ++covered;
    if (!r.ok()) continue;
    ++covered_given;
    const double e = r.depth_m - t.depth;
    err.push_back(std::abs(e));
    rel.push_back(std::abs(e) / t.depth);
    (r.from_ground ? err_ground : err_local).push_back(std::abs(e));
    z_score.push_back(std::abs(e) / r.sigma_m);
  }
  std::printf("[street] %zu features; reasons:", res.size());
  for (int k = 0; k <= static_cast<int>(DepthFailure::kTimeGap); ++k)
    std::printf(" %s %d", DepthFailureName(static_cast<DepthFailure>(k)), reasons[static_cast<std::size_t>(k)]);
  std::printf("\n[street] covered %d, given %d; |err| m median %.4f p90 %.4f p99 %.4f max %.4f; rel median %.5f\n",
              covered, covered_given, Percentile(err, 0.5), Percentile(err, 0.9), Percentile(err, 0.99),
              Percentile(err, 1.0), Percentile(rel, 0.5));
  std::printf("[street] ground %zu median %.4f p90 %.4f; local plane %zu median %.4f p90 %.4f\n", err_ground.size(),
              Percentile(err_ground, 0.5), Percentile(err_ground, 0.9), err_local.size(),
              Percentile(err_local, 0.5), Percentile(err_local, 0.9));
  std::printf("[street] |err|/sigma median %.2f p90 %.2f p99 %.2f\n", Percentile(z_score, 0.5),
              Percentile(z_score, 0.9), Percentile(z_score, 0.99));
  std::printf("[street] edges: %d features, %d given depth, %d of them off by > 0.5 m; sky %d (given %d); "
              "above the top beam given %d\n",
              edge_total, edge_given, edge_bad, sky, sky_given, unsupported_given);
  ASSERT_GT(covered, 500);
  EXPECT_GT(covered_given, covered * 6 / 10);
  EXPECT_LT(Percentile(err, 0.5), 0.03);
  EXPECT_LT(Percentile(rel, 0.9), 0.02);
  EXPECT_GT(err_ground.size(), 100u);
  EXPECT_GT(err_local.size(), 100u);
  // Sigma means something: most errors inside 3 sigma, and not all inside 0.3 sigma.
  EXPECT_GT(std::count_if(z_score.begin(), z_score.end(), [](double z) { return z < 3.0; }),
            static_cast<long>(z_score.size() * 9 / 10));
  EXPECT_GT(Percentile(z_score, 0.5), 0.1);
  // Depth edges: mostly rejected, and what is given is right.
  ASSERT_GT(edge_total, 50);
  EXPECT_LT(edge_bad, edge_total / 50 + 1);
  EXPECT_GT(reasons[static_cast<std::size_t>(DepthFailure::kDepthSpread)], 10);
  // No points, no depth.
  ASSERT_GT(sky, 100);
  EXPECT_EQ(sky_given, 0);
  EXPECT_EQ(unsupported_given, 0);
  EXPECT_GT(reasons[static_cast<std::size_t>(DepthFailure::kNoPoints)], sky / 2);
  // The FeatureDepth list is the successful subset.
  const auto fd = LidarDepthAssociator::ToFeatureDepths(res);
  EXPECT_EQ(static_cast<int>(fd.size()), st.with_depth);
}

TEST(LidarDepth, GroundPlaneOffKeepsWorkingWithLocalPlanes) {
  StreetRig s;
  const LidarScan scan = test::CastLidar(s.scene, s.T_W_L, 0, 1875, 0.02, 8);
  LidarDepthOptions opt;
  opt.use_ground_plane = false;
  LidarDepthAssociator assoc(s.cam, s.T_C_L, opt);
  const FeatureFrame frame = s.Grid(15);
  const auto res = assoc.Associate(frame, scan);
  EXPECT_FALSE(assoc.stats().ground_found);
  EXPECT_EQ(assoc.stats().ground_depths, 0);
  std::vector<double> err;
  for (std::size_t i = 0; i < res.size(); ++i) {
    if (!res[i].ok()) continue;
    const Truth t = TrueDepth(s.scene, s.cam, s.T_W_C(), frame.observations[i].u, frame.observations[i].v, 8.0);
    if (t.patch < 0 || t.edge) continue;
    err.push_back(std::abs(res[i].depth_m - t.depth));
  }
  std::printf("[street, no ground plane] %zu depths, |err| median %.4f p90 %.4f\n", err.size(), Percentile(err, 0.5),
              Percentile(err, 0.9));
  ASSERT_GT(err.size(), 200u);
  EXPECT_LT(Percentile(err, 0.5), 0.03);
}

TEST(LidarDepth, TimeOffsetNeedsTheMotionBetweenScanAndImage) {
  StreetRig s;
  // The scan was taken 50 ms before the image, 0.5 m further back (10 m/s).
  Eigen::Isometry3d T_W_Lscan = s.T_W_L;
  T_W_Lscan.translation().x() -= 0.5;
  LidarScan scan = test::CastLidar(s.scene, T_W_Lscan, 0, 1875, 0.0, 9);
  scan.t_ns = 1000000000;
  FeatureFrame frame = s.Grid(15);
  frame.t_ns = scan.t_ns + 50000000;
  Calibration calib;
  calib.camera = s.cam;
  calib.T_B_L = Eigen::Isometry3d::Identity();
  calib.T_B_C = s.T_C_L.inverse();
  LidarDepthAssociator assoc(calib, LidarDepthOptions());
  auto median_err = [&](const std::vector<DepthAssociation>& res) {
    std::vector<double> err;
    for (std::size_t i = 0; i < res.size(); ++i) {
      // The ground does not change under forward motion: judge the rest.
      if (!res[i].ok() || res[i].from_ground) continue;
      const Truth t = TrueDepth(s.scene, s.cam, s.T_W_C(), frame.observations[i].u, frame.observations[i].v, 8.0);
      if (t.patch < 0 || t.edge) continue;
      err.push_back(std::abs(res[i].depth_m - t.depth));
    }
    return Percentile(err, 0.5);
  };
  const double e_ignored = median_err(assoc.Associate(frame, scan));
  const Eigen::Isometry3d T_Cimg_Cscan = s.T_W_C().inverse() * T_W_Lscan * s.T_C_L.inverse();
  const double e_compensated = median_err(assoc.Associate(frame, scan, T_Cimg_Cscan));
  std::printf("[time offset] median |err| ignoring the motion %.3f m, compensated %.4f m\n", e_ignored, e_compensated);
  EXPECT_GT(e_ignored, 0.3);
  EXPECT_LT(e_compensated, 0.02);
  // 0.2 s apart and no motion given: no depth at all, and the reason says why.
  frame.t_ns = scan.t_ns + 200000000;
  const auto gap = assoc.Associate(frame, scan);
  for (const auto& r : gap) EXPECT_EQ(r.failure, DepthFailure::kTimeGap);
  // The calibration's time offsets enter the comparison: a lidar clock 0.15 s
  // behind brings the two back together.
  calib.time_offset_lidar_s = 0.15;
  LidarDepthAssociator shifted(calib, LidarDepthOptions());
  const auto ok = shifted.Associate(frame, scan);
  EXPECT_GT(shifted.stats().with_depth, 0);
  (void)ok;
}

TEST(LidarDepth, NoScanPointsNoDepth) {
  StreetRig s;
  LidarScan empty;
  LidarDepthAssociator assoc(s.cam, s.T_C_L, LidarDepthOptions());
  const FeatureFrame frame = s.Grid(40);
  EXPECT_THROW(assoc.Associate(frame), InternalError);  // no scan yet
  const auto res = assoc.Associate(frame, empty);
  for (const auto& r : res) EXPECT_EQ(r.failure, DepthFailure::kNoPoints);
  EXPECT_EQ(assoc.stats().with_depth, 0);
}

}  // namespace
}  // namespace avslam
