#include "avslam/estimator/laser_slam2d.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "avslam/core/grid_key.h"
#include "avslam/core/lie.h"
#include "avslam/core/log.h"
#include "avslam/core/se2.h"
#include "avslam/estimator/pose_graph.h"

namespace avslam {

std::vector<Eigen::Vector2d> VoxelDownsample2D(const std::vector<Eigen::Vector2d>& points, double cell) {
  std::unordered_map<long long, std::pair<Eigen::Vector2d, int>> cells;
  std::vector<long long> order;
  for (const auto& p : points) {
    const long long ix = static_cast<long long>(std::floor(p.x() / cell));
    const long long iy = static_cast<long long>(std::floor(p.y() / cell));
    const long long key = GridCellKey2D(ix, iy);
    auto it = cells.find(key);
    if (it == cells.end()) {
      cells.emplace(key, std::make_pair(p, 1));
      order.push_back(key);
    } else {
      it->second.first += p;
      ++it->second.second;
    }
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(order.size());
  for (long long k : order) out.push_back(cells[k].first / cells[k].second);
  return out;
}

namespace {

std::vector<Eigen::Vector2d> TransformAll(const Eigen::Vector3d& T, const std::vector<Eigen::Vector2d>& p) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(p.size());
  const Eigen::Matrix2d R = Rot2(T[2]);
  for (const auto& x : p) out.push_back(R * x + T.head<2>());
  return out;
}

Eigen::Matrix3d Information(double sxy, double sth) {
  return Eigen::Vector3d(1 / (sxy * sxy), 1 / (sxy * sxy), 1 / (sth * sth)).asDiagonal();
}

struct Edge {
  int a, b;
  Eigen::Vector3d z;
  bool loop;
};

}  // namespace

LaserSlam2DResult RunLaserSlam2D(const std::vector<LaserScan2D>& scans, const LaserSlam2DOptions& o) {
  LaserSlam2DResult res;
  const int n = static_cast<int>(scans.size());
  if (n == 0) return res;
  std::vector<std::vector<Eigen::Vector2d>> kf_points;  // downsampled, robot frame
  std::vector<Eigen::Vector3d> kf_pose;                 // T_W_K (current estimate)
  std::vector<int> scan_kf(n, 0);
  std::vector<Eigen::Vector3d> scan_rel(n, Eigen::Vector3d::Zero());  // T_K_R
  std::vector<Edge> edges;
  const Eigen::Matrix3d odom_info = Information(o.odom_sigma_xy_m, o.odom_sigma_theta_rad);
  const Eigen::Matrix3d loop_info = Information(o.loop_sigma_xy_m, o.loop_sigma_theta_rad);

  auto local_map = [&](int first, int last) {
    std::vector<Eigen::Vector2d> pts;
    for (int k = std::max(0, first); k <= last && k < static_cast<int>(kf_pose.size()); ++k) {
      const auto w = TransformAll(kf_pose[k], kf_points[k]);
      pts.insert(pts.end(), w.begin(), w.end());
    }
    return VoxelDownsample2D(pts, o.voxel_m);
  };

  auto optimize = [&]() {
    PoseGraph g;
    g.dim = 2;
    const int m = static_cast<int>(kf_pose.size());
    for (int k = 0; k < m; ++k) {
      g.ids.push_back(k);
      g.has_guess.push_back(true);
      g.x2.push_back({kf_pose[k][0], kf_pose[k][1], kf_pose[k][2]});
    }
    int unrobust = 0;
    for (const Edge& e : edges)
      if (!e.loop) {
        g.e2.push_back({e.a, e.b, e.z, odom_info});
        ++unrobust;
      }
    for (const Edge& e : edges)
      if (e.loop) g.e2.push_back({e.a, e.b, e.z, loop_info});
    PoseGraphOptions po;
    po.robust_kernel = "huber";
    po.robust_delta = o.huber_delta;
    po.num_unrobust_edges = unrobust;
    po.max_iterations = 50;
    // The loop-closure gates were tuned with this radius; PoseGraphOptions'
    // 1e10 (Gauss-Newton steps) moves Intel 0.0259 -> 0.0247 m but ACES
    // 0.045 -> 0.058 m (docs/laser2d.md), so the SLAM keeps LM's damping.
    po.initial_trust_region_radius = 1e6;
    po.function_tolerance = o.optimizer_function_tolerance;
    const PoseGraphResult r = OptimizePoseGraph(&g, po);
    for (int k = 0; k < m; ++k) kf_pose[k] = Eigen::Vector3d(g.x2[k][0], g.x2[k][1], WrapAngle(g.x2[k][2]));
    ++res.optimizations;
    res.final_chi2 = r.final_cost;
  };

  // First scan = first keyframe, at the origin of W.
  kf_points.push_back(VoxelDownsample2D(scans[0].points_R, o.voxel_m));
  kf_pose.push_back(Eigen::Vector3d::Zero());
  res.keyframes.push_back(0);
  PointGrid2D map_grid(local_map(0, 0), o.tracking_icp.max_correspondence_distance_m);
  PointGrid2D coarse_grid(local_map(0, 0), o.tracking_icp_coarse.max_correspondence_distance_m);
  Eigen::Vector3d T_W_prev = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_motion = Eigen::Vector3d::Zero();
  for (int s = 1; s < n; ++s) {
    if (o.progress) o.progress(s, n);
    const Eigen::Vector3d odom_delta = BetweenSE2(scans[s - 1].T_O_R, scans[s].T_O_R);
    const Eigen::Vector3d predicted = ComposeSE2(T_W_prev, odom_delta);
    const std::vector<Eigen::Vector2d> src = VoxelDownsample2D(scans[s].points_R, o.voxel_m);
    Eigen::Vector3d T_W_R = predicted;
    // Hypotheses: odometry prediction, and constant velocity (last matched motion).
    std::vector<Eigen::Vector3d> inits = {predicted};
    if (s >= 2) inits.push_back(ComposeSE2(T_W_prev, last_motion));
    bool ok = false;
    double best_score = 1e18;
    double best_rmse = 1e18, best_inliers = 0.0;
    auto try_init = [&](const Eigen::Vector3d& init) {
      const Icp2DResult c = AlignIcp2D(src, coarse_grid, init, o.tracking_icp_coarse);
      const Icp2DResult icp = AlignIcp2D(src, map_grid, c.pairs >= o.tracking_icp_coarse.min_pairs ? c.T_T_S : init,
                                         o.tracking_icp);
      const double jump = (icp.T_T_S.head<2>() - predicted.head<2>()).norm();
      // Near the odometry prediction any decent match is accepted; farther
      // away (up to the wide guard) only a clearly good one.
      const bool near = jump < o.tracking_max_jump_m + o.tracking_max_jump_fraction * odom_delta.head<2>().norm();
      const bool far_ok = jump < o.tracking_wide_jump_m && icp.rmse_m <= o.tracking_wide_max_rmse_m &&
                          icp.inlier_ratio >= o.tracking_wide_min_inlier_ratio;
      if (icp.pairs >= o.tracking_icp.min_pairs && icp.rmse_m <= o.tracking_max_rmse_m &&
          icp.inlier_ratio >= o.tracking_min_inlier_ratio && (near || far_ok) &&
          std::abs(WrapAngle(icp.T_T_S[2] - predicted[2])) < o.tracking_max_jump_rad) {
        const double score = icp.rmse_m / icp.inlier_ratio;
        if (score < best_score) {
          best_score = score;
          best_rmse = icp.rmse_m;
          best_inliers = icp.inlier_ratio;
          T_W_R = icp.T_T_S;
          ok = true;
        }
      }
    };
    for (const Eigen::Vector3d& init : inits) try_init(init);
    // A poor match also tries rotations around the prediction (odometry
    // rotation is the least reliable part on some logs).
    if (best_rmse > o.tracking_good_rmse_m || best_inliers < o.tracking_good_inlier_ratio) {
      for (double d : o.tracking_rotation_hypotheses_rad)
        try_init(Eigen::Vector3d(predicted[0], predicted[1], predicted[2] + d));
    }
    if (ok) ++res.matches_accepted;
    else ++res.matches_rejected;
    last_motion = BetweenSE2(T_W_prev, T_W_R);
    T_W_R[2] = WrapAngle(T_W_R[2]);
    const int k_last = static_cast<int>(kf_pose.size()) - 1;
    const Eigen::Vector3d rel = BetweenSE2(kf_pose[k_last], T_W_R);
    if (rel.head<2>().norm() < o.keyframe_distance_m && std::abs(rel[2]) < o.keyframe_angle_rad) {
      scan_kf[s] = k_last;
      scan_rel[s] = rel;
      T_W_prev = T_W_R;
      continue;
    }
    // New keyframe.
    const int k = k_last + 1;
    kf_points.push_back(src);
    kf_pose.push_back(T_W_R);
    res.keyframes.push_back(s);
    scan_kf[s] = k;
    edges.push_back({k_last, k, rel, false});
    bool closed = false;
    if (k % o.loop_interval_keyframes == 0 && k > o.loop_min_separation_keyframes) {
      std::vector<std::pair<double, int>> cand;
      for (int j = 0; j + o.loop_min_separation_keyframes < k; ++j) {
        const double d = (kf_pose[j].head<2>() - T_W_R.head<2>()).norm();
        if (d < o.loop_search_radius_m) cand.push_back({d, j});
      }
      std::sort(cand.begin(), cand.end());
      std::vector<int> tried;
      for (const auto& [d, j] : cand) {
        (void)d;
        if (static_cast<int>(tried.size()) >= o.loop_max_candidates) break;
        bool near_tried = false;
        for (int t : tried) near_tried |= std::abs(t - j) <= 2 * o.loop_map_half_width;
        if (near_tried) continue;
        tried.push_back(j);
        ++res.loops_tried;
        const std::vector<Eigen::Vector2d> target = local_map(j - o.loop_map_half_width, j + o.loop_map_half_width);
        const PointGrid2D loop_coarse(target, o.loop_icp_coarse.max_correspondence_distance_m);
        const PointGrid2D loop_fine(target, o.loop_icp_fine.max_correspondence_distance_m);
        Icp2DResult f;
        double best = 1e18;
        for (double dth : o.loop_rotation_hypotheses_rad) {
          const Eigen::Vector3d init(T_W_R[0], T_W_R[1], T_W_R[2] + dth);
          const Icp2DResult c = AlignIcp2D(src, loop_coarse, init, o.loop_icp_coarse);
          if (c.pairs < o.loop_icp_coarse.min_pairs) continue;
          const Icp2DResult fi = AlignIcp2D(src, loop_fine, c.T_T_S, o.loop_icp_fine);
          if (fi.pairs < o.loop_icp_fine.min_pairs) continue;
          const double score = fi.rmse_m / std::max(1e-3, fi.inlier_ratio);
          if (score < best) {
            best = score;
            f = fi;
          }
        }
        if (f.pairs < o.loop_icp_fine.min_pairs || f.rmse_m > o.loop_max_rmse_m ||
            f.inlier_ratio < o.loop_min_inlier_ratio)
          continue;
        edges.push_back({j, k, BetweenSE2(kf_pose[j], f.T_T_S), true});
        res.loops.push_back({j, k});
        ++res.loops_accepted;
        closed = true;
      }
    }
    if (closed) optimize();
    T_W_prev = kf_pose[k];
    {
      const std::vector<Eigen::Vector2d> pts = local_map(k - o.local_map_keyframes + 1, k);
      map_grid = PointGrid2D(pts, o.tracking_icp.max_correspondence_distance_m);
      coarse_grid = PointGrid2D(pts, o.tracking_icp_coarse.max_correspondence_distance_m);
    }
  }
  optimize();

  // Outputs per scan.
  res.t_s.resize(n);
  res.T_W_R.resize(n);
  res.T_W_R_scan_matching.resize(n);
  res.T_W_R_odometry.resize(n);
  std::vector<Eigen::Vector3d> kf_chain(kf_pose.size(), Eigen::Vector3d::Zero());
  for (const Edge& e : edges)
    if (!e.loop) kf_chain[e.b] = ComposeSE2(kf_chain[e.a], e.z);
  for (int s = 0; s < n; ++s) {
    res.t_s[s] = scans[s].t_s;
    const bool is_kf = res.keyframes[scan_kf[s]] == s;
    const Eigen::Vector3d rel = is_kf ? Eigen::Vector3d::Zero() : scan_rel[s];
    res.T_W_R[s] = ComposeSE2(kf_pose[scan_kf[s]], rel);
    res.T_W_R_scan_matching[s] = ComposeSE2(kf_chain[scan_kf[s]], rel);
    res.T_W_R_odometry[s] = BetweenSE2(scans[0].T_O_R, scans[s].T_O_R);
  }
  return res;
}

}  // namespace avslam
