#include "avslam/estimator/laser_slam2d.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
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
  bool global = false;  ///< a loop of the global search: no Huber kernel
};

/// Rotation-invariant place signature: histogram of the ranges of a scan's
/// points (32 bins of 0.5 m), normalised to sum 1.
std::vector<double> RangeHistogram(const std::vector<Eigen::Vector2d>& p) {
  std::vector<double> h(32, 0.0);
  for (const auto& x : p) h[static_cast<std::size_t>(std::min(31.0, x.norm() / 0.5))] += 1.0;
  const double n = std::max<double>(1.0, static_cast<double>(p.size()));
  for (double& v : h) v /= n;
  return h;
}

double HistogramDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d += std::abs(a[i] - b[i]);
  return d;
}

/// Shortest-path length (metres of edge translation, plus 0.05 per edge so
/// that turns on the spot count) from keyframe src to every keyframe, over
/// all edges in both directions (Dijkstra).
std::vector<double> GraphDistances(int src, int n, const std::vector<Edge>& edges) {
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  for (const Edge& e : edges) {
    if (e.a >= n || e.b >= n) continue;
    const double w = e.z.head<2>().norm() + 0.05;
    adj[e.a].push_back({e.b, w});
    adj[e.b].push_back({e.a, w});
  }
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>> q;
  d[src] = 0.0;
  q.push({0.0, src});
  while (!q.empty()) {
    const auto [du, u] = q.top();
    q.pop();
    if (du > d[u]) continue;
    for (const auto& [v, w] : adj[u])
      if (du + w < d[v]) {
        d[v] = du + w;
        q.push({d[v], v});
      }
  }
  return d;
}

}  // namespace

double TranslationConstraint2D(const std::vector<Eigen::Vector2d>& pts, double radius_m) {
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
  const double r2 = radius_m * radius_m;
  for (const Eigen::Vector2d& p : pts) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    int n = 0;
    for (const Eigen::Vector2d& q : pts)  // small sets (a few hundred points)
      if ((q - p).squaredNorm() <= r2) {
        mean += q;
        C += q * q.transpose();
        ++n;
      }
    if (n < 4) continue;
    mean /= n;
    C = C / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const Eigen::Vector2d normal = es.eigenvectors().col(0);
    M += normal * normal.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
  return es.eigenvalues()[1] > 0 ? es.eigenvalues()[0] / es.eigenvalues()[1] : 0.0;
}

namespace {

/// A verified global match waiting for the consistency check: keyframe k
/// seen from keyframe j, z = T_J_K.
struct GlobalMatch {
  int k, j;
  Eigen::Vector3d z;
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
  std::vector<std::vector<double>> kf_hist;  // RangeHistogram per keyframe
  std::vector<GlobalMatch> pending;          // global matches awaiting agreement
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
      if (!e.loop || e.global) {
        g.e2.push_back({e.a, e.b, e.z, e.loop ? loop_info : odom_info});
        ++unrobust;
      }
    for (const Edge& e : edges)
      if (e.loop && !e.global) g.e2.push_back({e.a, e.b, e.z, loop_info});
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

  // Proximity loop search at keyframe k (candidates within
  // loop_search_radius_m in the current estimate); true when a loop was
  // added. skip_linked: leave out candidates next to a keyframe that already
  // has a loop edge with k (the final pass).
  auto local_loops = [&](int k, bool skip_linked) {
    const Eigen::Vector3d T_W_K = kf_pose[k];
    const std::vector<Eigen::Vector2d>& src = kf_points[k];
    std::vector<std::pair<double, int>> cand;
    for (int j = 0; j + o.loop_min_separation_keyframes < k; ++j) {
      const double d = (kf_pose[j].head<2>() - T_W_K.head<2>()).norm();
      if (d < o.loop_search_radius_m) cand.push_back({d, j});
    }
    std::sort(cand.begin(), cand.end());
    std::vector<int> tried;
    if (skip_linked)
      for (const Edge& e : edges)
        if (e.loop && e.b == k) tried.push_back(e.a);
    const std::size_t already = tried.size();
    bool closed = false;
    for (const auto& [d, j] : cand) {
      (void)d;
      if (static_cast<int>(tried.size() - already) >= o.loop_max_candidates) break;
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
        const Eigen::Vector3d init(T_W_K[0], T_W_K[1], T_W_K[2] + dth);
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
    return closed;
  };

  // Global loop search at keyframe k (LaserSlam2DOptions::global_loops); true
  // when agreeing matches were added as loop edges.
  auto global_search = [&](int k) {
    const int m = static_cast<int>(kf_pose.size());
    const std::vector<double> gd = GraphDistances(k, m, edges);
    std::vector<std::pair<double, int>> cand;
    for (int j = 0; j < k; ++j) {
      if (!(gd[j] >= o.global_min_graph_distance_m)) continue;
      const double d = (kf_pose[j].head<2>() - kf_pose[k].head<2>()).norm();
      if (d > std::min(o.global_max_radius_m, o.global_drift_fraction * gd[j])) continue;
      cand.push_back({HistogramDistance(kf_hist[k], kf_hist[j]), j});
    }
    if (cand.empty()) return false;
    std::sort(cand.begin(), cand.end());
    // Query: the last few keyframes, in k's frame.
    const std::vector<Eigen::Vector2d> query =
        TransformAll(InverseSE2(kf_pose[k]), local_map(k - o.global_query_keyframes + 1, k));
    // The heading search runs on a sparser copy (a quarter of the points).
    const std::vector<Eigen::Vector2d> query_coarse = VoxelDownsample2D(query, o.global_coarse_voxel_m);
    std::vector<int> tried;
    bool matched = false;
    double query_constraint = -1.0;
    for (const auto& [h, j] : cand) {
      (void)h;
      if (static_cast<int>(tried.size()) >= o.global_max_candidates) break;
      bool near_tried = false;
      for (int t : tried) near_tried |= std::abs(t - j) <= 2 * o.loop_map_half_width;
      if (near_tried) continue;
      tried.push_back(j);
      const std::vector<Eigen::Vector2d> target = local_map(j - o.loop_map_half_width, j + o.loop_map_half_width);
      const PointGrid2D coarse(target, o.global_icp_coarse.max_correspondence_distance_m);
      const PointGrid2D fine(target, o.loop_icp_fine.max_correspondence_distance_m);
      Icp2DResult best;
      double best_score = 1e18;
      for (int hh = 0; hh < o.global_heading_hypotheses; ++hh) {
        const Eigen::Vector3d init(kf_pose[j][0], kf_pose[j][1], 2.0 * M_PI * hh / o.global_heading_hypotheses);
        const Icp2DResult c = AlignIcp2D(query_coarse, coarse, init, o.global_icp_coarse);
        if (c.pairs < o.global_icp_coarse.min_pairs) continue;
        const double score = c.rmse_m / std::max(1e-3, c.inlier_ratio);
        if (score < best_score) {
          best_score = score;
          best = c;
        }
      }
      if (best.pairs < o.global_icp_coarse.min_pairs) continue;
      const Icp2DResult f = AlignIcp2D(query, fine, best.T_T_S, o.loop_icp_fine);
      if (f.pairs < o.loop_icp_fine.min_pairs || f.rmse_m > o.global_max_rmse_m ||
          f.inlier_ratio < o.global_min_inlier_ratio)
        continue;
      // A corridor fits anywhere along itself; only a query whose walls face
      // several ways can place the robot (computed once, for the first fit).
      if (query_constraint < 0) query_constraint = TranslationConstraint2D(query, o.global_normal_radius_m);
      if (query_constraint < o.global_min_translation_constraint) {
        ++res.global_degenerate;
        break;  // the same query against any candidate
      }
      ++res.global_matches;
      pending.push_back({k, j, BetweenSE2(kf_pose[j], f.T_T_S)});
      matched = true;
      break;
    }
    if (!matched) return false;
    // Consistency: earlier matches (other keyframes, recent) whose relative
    // pose to this one in the matched map equals that in the estimate.
    pending.erase(std::remove_if(pending.begin(), pending.end(),
                                 [&](const GlobalMatch& g) { return g.k < k - o.global_consistency_window_keyframes; }),
                  pending.end());
    const GlobalMatch& now = pending.back();
    const Eigen::Vector3d T_now = ComposeSE2(kf_pose[now.j], now.z);
    std::vector<GlobalMatch> agree = {now};
    for (std::size_t i = 0; i + 1 < pending.size(); ++i) {
      const GlobalMatch& g = pending[i];
      if (g.k == now.k || std::any_of(agree.begin(), agree.end(), [&](const GlobalMatch& a) { return a.k == g.k; }))
        continue;
      const Eigen::Vector3d rel_map = BetweenSE2(ComposeSE2(kf_pose[g.j], g.z), T_now);
      const Eigen::Vector3d rel_est = BetweenSE2(kf_pose[g.k], kf_pose[now.k]);
      if ((rel_map.head<2>() - rel_est.head<2>()).norm() <= o.global_consistency_xy_m &&
          std::abs(WrapAngle(rel_map[2] - rel_est[2])) <= o.global_consistency_theta_rad)
        agree.push_back(g);
    }
    if (static_cast<int>(agree.size()) < o.global_consistent_matches) return false;
    for (const GlobalMatch& g : agree) {
      edges.push_back({g.j, g.k, g.z, true, true});
      res.loops.push_back({g.j, g.k});
      ++res.loops_accepted;
      ++res.global_loops_accepted;
    }
    AVSLAM_LOG(kInfo) << "laser2d: global loop closure at keyframe " << k << ": " << agree.size()
                      << " agreeing matches, keyframe " << now.k << " -> " << now.j << ", correction "
                      << (T_now.head<2>() - kf_pose[now.k].head<2>()).norm() << " m";
    pending.clear();
    return true;
  };

  // First scan = first keyframe, at the origin of W.
  kf_points.push_back(VoxelDownsample2D(scans[0].points_R, o.voxel_m));
  kf_hist.push_back(RangeHistogram(kf_points.back()));
  kf_pose.push_back(Eigen::Vector3d::Zero());
  res.keyframes.push_back(0);
  PointGrid2D map_grid(local_map(0, 0), o.tracking_icp.max_correspondence_distance_m);
  PointGrid2D coarse_grid(local_map(0, 0), o.tracking_icp_coarse.max_correspondence_distance_m);
  Eigen::Vector3d T_W_prev = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_motion = Eigen::Vector3d::Zero();
  // Odometry anchors (LaserSlam2DOptions::tracking_bridge_odometry_dropouts):
  // the last scan whose odometry position advanced by at least
  // tracking_dropout_min_step_m (At), and the last whose odometry heading
  // changed (Ar), each held as its tracked pose in the previous scan's frame
  // (T_P_At, T_P_Ar: they follow the optimisations) and its odometry pose.
  Eigen::Vector3d T_P_At = Eigen::Vector3d::Zero(), T_P_Ar = Eigen::Vector3d::Zero();
  Eigen::Vector3d T_O_At = scans[0].T_O_R, T_O_Ar = scans[0].T_O_R;
  for (int s = 1; s < n; ++s) {
    if (o.progress) o.progress(s, n);
    const Eigen::Vector3d odom_delta = BetweenSE2(scans[s - 1].T_O_R, scans[s].T_O_R);
    Eigen::Vector3d predicted = ComposeSE2(T_W_prev, odom_delta);
    // Odometry that freezes for a few scans and then jumps by all the motion
    // it missed: while frozen, the tracking follows the scans (the
    // constant-velocity hypothesis), so composing the catch-up step onto the
    // last tracked pose would count that motion twice. At the first fresh
    // step, if the scans have moved the robot by at least
    // tracking_dropout_min_tracked_m (rad) since the anchor and the step
    // makes up for that motion (is at least as long, or turns at least as
    // far the same way), the prediction is taken from the anchor instead,
    // T_W_A * (T_O_A^-1 T_O_R) (position from At, heading from Ar), which
    // counts it once. A stop (odometry and scans both still), slow motion
    // the odometry under-reports without catching up, and fresh odometry at
    // every scan keep the previous-scan prediction.
    const double step_xy = odom_delta.head<2>().norm();
    const double tracked_xy = T_P_At.head<2>().norm();  // motion since At
    const double tracked_th = -T_P_Ar[2];               // turn since Ar
    const bool fresh_xy = step_xy >= o.tracking_dropout_min_step_m;
    const bool fresh_th = odom_delta[2] != 0.0;
    if (o.tracking_bridge_odometry_dropouts && fresh_xy && tracked_xy >= o.tracking_dropout_min_tracked_m &&
        step_xy >= tracked_xy)
      predicted.head<2>() =
          ComposeSE2(ComposeSE2(T_W_prev, T_P_At), BetweenSE2(T_O_At, scans[s].T_O_R)).head<2>();
    if (o.tracking_bridge_odometry_dropouts && fresh_th && std::abs(tracked_th) >= o.tracking_dropout_min_tracked_rad &&
        odom_delta[2] * tracked_th > 0.0 && std::abs(odom_delta[2]) >= std::abs(tracked_th))
      predicted[2] = T_W_prev[2] + T_P_Ar[2] + WrapAngle(scans[s].T_O_R[2] - T_O_Ar[2]);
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
    auto move_anchor = [&](bool fresh, Eigen::Vector3d* T_P_A, Eigen::Vector3d* T_O_A) {
      if (fresh) {
        T_P_A->setZero();
        *T_O_A = scans[s].T_O_R;
      } else {
        *T_P_A = BetweenSE2(T_W_R, ComposeSE2(T_W_prev, *T_P_A));
      }
    };
    move_anchor(fresh_xy, &T_P_At, &T_O_At);
    move_anchor(fresh_th, &T_P_Ar, &T_O_Ar);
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
    kf_hist.push_back(RangeHistogram(src));
    kf_pose.push_back(T_W_R);
    res.keyframes.push_back(s);
    scan_kf[s] = k;
    edges.push_back({k_last, k, rel, false});
    bool closed = false;
    if (k % o.loop_interval_keyframes == 0 && k > o.loop_min_separation_keyframes) closed = local_loops(k, false);
    if (o.global_loops && !closed && k % o.global_interval_keyframes == 0 && global_search(k)) closed = true;
    if (closed) optimize();
    T_W_prev = kf_pose[k];
    {
      const std::vector<Eigen::Vector2d> pts = local_map(k - o.local_map_keyframes + 1, k);
      map_grid = PointGrid2D(pts, o.tracking_icp.max_correspondence_distance_m);
      coarse_grid = PointGrid2D(pts, o.tracking_icp_coarse.max_correspondence_distance_m);
    }
  }
  // Loops the proximity search missed while the map was still wrong (a
  // global closure corrects it by metres; every closure by centimetres):
  // search every keyframe again in the final map until a pass adds nothing.
  for (int pass = 0; pass < o.final_loop_passes; ++pass) {
    bool added = false;
    for (int k = o.loop_min_separation_keyframes + 1; k < static_cast<int>(kf_pose.size()); ++k)
      added |= local_loops(k, true);
    if (!added) break;
    optimize();
    ++res.final_loop_passes;
  }
  if (res.final_loop_passes == 0) optimize();  // a pass that added loops has just optimised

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
